// Throughput of the manifest digest (every stage digests what it reads and writes).
#include <benchmark/benchmark.h>

#include <string>

#include "stagekit/digest.h"

static void BM_Sha256(benchmark::State& state) {
  const std::string data(static_cast<std::size_t>(state.range(0)), 'm');
  for (auto _ : state) benchmark::DoNotOptimize(metroloc::sha256Hex(data));
  state.SetBytesProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_Sha256)->Arg(1 << 20)->Arg(64 << 20);

BENCHMARK_MAIN();
