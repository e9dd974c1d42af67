// A test double for any stage: built with the real stage kit, so it has the real command line,
// config, atomic folder and manifest, but its "work" is only to read its upstream manifests and
// write one small file. Its name (argv[0], metroloc-<stage>) says which stage it plays.
//
// Environment (tests only):
//   METROLOC_FAKE_LOG=FILE     append "<stage>" to FILE each time the stage runs
//   METROLOC_FAKE_HANG_S=N     after writing half its output, sleep N s (to be killed)
//   METROLOC_FAKE_FAIL=STAGE   that stage throws after writing half its output
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <thread>

#include "stagekit/stage.h"

namespace fs = std::filesystem;
using namespace metroloc;

int main(int argc, char** argv) {
  std::string stage = fs::path(argv[0]).filename().string();
  if (stage.rfind("metroloc-", 0) == 0) stage = stage.substr(9);
  static const std::map<std::string, std::vector<std::string>> upstream = {
      {"ingest", {}},
      {"odometry", {"ingest"}},
      {"refine", {"odometry", "ingest"}},
      {"export", {"refine", "ingest"}},
      {"evaluate", {"odometry", "refine", "export"}},
      {"report", {"evaluate", "ingest", "refine", "export"}}};
  if (!upstream.count(stage)) {
    std::fprintf(stderr, "fake_stage: run me as metroloc-<stage>, not %s\n", argv[0]);
    return 1;
  }
  StageSpec spec{stage, "Test double of the " + stage + " stage", "upstream manifests", stage + "/output.txt"};
  return runStage(argc, argv, spec, [&](StageContext& ctx) {
    if (stage == "ingest") ctx.readInput("input");
    for (const auto& up : upstream.at(stage)) ctx.requireStage(up);
    std::ofstream out(ctx.out() / "output.txt");
    out << "stage: " << stage << "\n" << ctx.stageConfig().toYaml();
    out.flush();
    std::ofstream(ctx.out() / "part1.bin") << std::string(1000, 'x');
    if (const char* f = std::getenv("METROLOC_FAKE_FAIL"); f && stage == f) throw std::runtime_error("told to fail");
    if (const char* h = std::getenv("METROLOC_FAKE_HANG_S"))
      std::this_thread::sleep_for(std::chrono::duration<double>(std::atof(h)));
    std::ofstream(ctx.out() / "part2.bin") << std::string(1000, 'y');
    if (const char* log = std::getenv("METROLOC_FAKE_LOG")) std::ofstream(log, std::ios::app) << stage << "\n";
    ctx.count("files", 3);
  });
}
