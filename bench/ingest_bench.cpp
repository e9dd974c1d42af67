// Ingest throughput: decoding PointCloud2 layouts, whole bags (real and simulator-sized) into
// RUN/ingest, and the reader's time lookups. Figures in docs/BENCHMARKS.md.
//   build/bin/ingest_bench [--benchmark_filter=...]
// The real bag is read from ../shared/data/real/ouster-os1-128 beside the source tree; the
// simulator-sized recording is written once into $TMPDIR/metroloc-bench-sim.bag.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <random>

#include "formats/ingest/ingester.h"
#include "formats/ingest/reader.h"
#include "formats/ingest/writer.h"
#include "formats/ros/bag_reader.h"
#include "formats/ros/pointcloud.h"
#include "sim_bag.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

struct Cloud {
  std::vector<std::uint8_t> data;
  CloudView view;
};

// A cloud of `n` points with the given fields (name, datatype, offset), random values.
Cloud makeCloud(std::uint32_t height, std::uint32_t width, std::uint32_t step,
                const std::vector<std::tuple<const char*, std::uint8_t, std::uint32_t>>& fields, double nanShare,
                double timeBase) {
  Cloud c;
  c.view.height = height;
  c.view.width = width;
  c.view.point_step = step;
  c.view.row_step = width * step;
  c.data.assign(std::size_t{height} * width * step, 0);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& [name, type, offset] : fields) c.view.fields.push_back(PointFieldInfo{name, offset, type, 1});
  for (std::size_t i = 0; i < std::size_t{height} * width; ++i) {
    std::uint8_t* p = c.data.data() + i * step;
    const bool nan = u(rng) < nanShare;
    for (const auto& [name, type, offset] : fields) {
      const std::string n = name;
      double v = n == "t" || n == "time" || n == "timestamp" ? timeBase + 0.1 * i / (double(height) * width) : 50 * u(rng);
      if (nan && (n == "x" || n == "y" || n == "z")) v = std::nan("");
      if (type == kFloat32) { float f = float(v); std::memcpy(p + offset, &f, 4); }
      else if (type == kFloat64) std::memcpy(p + offset, &v, 8);
      else if (type == kUint32) { std::uint32_t q = std::uint32_t(n == "t" ? v * 1e9 : v); std::memcpy(p + offset, &q, 4); }
      else if (type == kUint16) { std::uint16_t q = std::uint16_t(v); std::memcpy(p + offset, &q, 2); }
      else if (type == kUint8) { std::uint8_t q = std::uint8_t(v); std::memcpy(p + offset, &q, 1); }
    }
  }
  c.view.data = c.data.data();
  c.view.size = c.data.size();
  return c;
}

void decode(benchmark::State& state, const Cloud& c, const LidarRig& rig, std::int64_t stamp_ns) {
  CloudDecoder d(rig);
  std::vector<LidarPoint> pts;
  for (auto _ : state) {
    d.decode(c.view, stamp_ns, pts);
    benchmark::DoNotOptimize(pts.data());
  }
  state.SetItemsProcessed(state.iterations() * std::int64_t{c.view.width} * c.view.height);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(c.data.size()));
}

LidarRig rigFor(PointTimeEncoding e, const char* time, const char* intensity) {
  LidarRig r;
  r.topic = "/points";
  r.time_encoding = e;
  r.fields.time = time;
  r.fields.intensity = intensity;
  return r;
}

}  // namespace

// The simulator's layout: 100k points, FLOAT32 x y z intensity time (relative_s), point_step 20.
static void BM_DecodeSimulatorCloud(benchmark::State& state) {
  const Cloud c = makeCloud(1, 100000, 20, {{"x", kFloat32, 0}, {"y", kFloat32, 4}, {"z", kFloat32, 8},
                                            {"intensity", kFloat32, 12}, {"time", kFloat32, 16}}, 0.0, 0.0);
  decode(state, c, rigFor(PointTimeEncoding::kRelativeS, "time", "intensity"), 0);
}
BENCHMARK(BM_DecodeSimulatorCloud)->Unit(benchmark::kMillisecond);

// livox_ros_driver2: point_step 26, absolute ns as an unaligned FLOAT64.
static void BM_DecodeLivoxCloud(benchmark::State& state) {
  const Cloud c = makeCloud(1, 100000, 26, {{"x", kFloat32, 0}, {"y", kFloat32, 4}, {"z", kFloat32, 8},
                                            {"intensity", kFloat32, 12}, {"tag", kUint8, 16}, {"line", kUint8, 17},
                                            {"timestamp", kFloat64, 18}}, 0.0, 991587364520.0);
  decode(state, c, rigFor(PointTimeEncoding::kAbsoluteNs, "timestamp", "intensity"), 991587364520);
}
BENCHMARK(BM_DecodeLivoxCloud)->Unit(benchmark::kMillisecond);

// ouster-ros: 128 x 1024 organized, 48-byte points, UINT32 t, UINT16 reflectivity, 18 % NaN.
static void BM_DecodeOusterCloud(benchmark::State& state) {
  const Cloud c = makeCloud(128, 1024, 48, {{"x", kFloat32, 0}, {"y", kFloat32, 4}, {"z", kFloat32, 8},
                                            {"intensity", kFloat32, 16}, {"t", kUint32, 20},
                                            {"reflectivity", kUint16, 24}, {"ring", kUint16, 26}}, 0.18, 0.0);
  decode(state, c, rigFor(PointTimeEncoding::kRelativeNs, "t", "reflectivity"), 0);
}
BENCHMARK(BM_DecodeOusterCloud)->Unit(benchmark::kMillisecond);

// A whole bag into RUN/ingest (no digests, no manifest: the stage adds those, see stagekit_bench).
static void ingestBag(benchmark::State& state, const std::vector<fs::path>& bags, const Rig& rig, double recording_s) {
  const fs::path out = fs::temp_directory_path() / "metroloc-bench-ingest";
  std::uint64_t bytes = 0;
  for (const auto& b : bags) bytes += fs::file_size(b);
  for (auto _ : state) {
    fs::remove_all(out);
    fs::create_directories(out);
    RosbagRecording recording(bags, rig);
    Ingester ingester(out, rig, IngestConfig{});
    recording.read(ingester);
    ingester.finish(recording.files(), out);
  }
  fs::remove_all(out);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes));
  state.counters["x_realtime"] = benchmark::Counter(recording_s * state.iterations(), benchmark::Counter::kIsRate);
}

static void BM_IngestRealOusterBag(benchmark::State& state) {
  const fs::path data = fs::path(METROLOC_SOURCE_DIR) / ".." / "shared" / "data" / "real" / "ouster-os1-128";
  if (!fs::exists(data / "ouster_ros.bag")) {
    state.SkipWithError("../shared/data/real/ouster-os1-128 is missing");
    return;
  }
  const Rig rig = readRigFile(fs::path(METROLOC_SOURCE_DIR) / "config" / "rigs" / "ouster_ros.yaml");
  ingestBag(state, {data / "ouster_ros.bag"}, rig, 0.3);  // 3 scans, 30 IMU packets: 0.3 s
}
BENCHMARK(BM_IngestRealOusterBag)->Unit(benchmark::kMillisecond)->UseRealTime();

// Simulator defaults: 100k points a frame at 10 Hz, IMU 200 Hz, 960 x 540 JPEG at 20 Hz, GNSS
// 10 Hz, wheel 50 Hz; 10 s of it.
static void BM_IngestSimulatorSizedBag(benchmark::State& state) {
  const fs::path bag = fs::temp_directory_path() / "metroloc-bench-sim.bag";
  test::SimBagOptions o;
  o.duration_s = 10.0;
  o.points_per_frame = 100000;
  o.image_width = 960;
  o.image_height = 540;
  if (!fs::exists(bag)) test::writeSimBag(bag, o);
  ingestBag(state, {bag}, parseRig(test::simRigYaml(o), "sim"), o.duration_s);
}
BENCHMARK(BM_IngestSimulatorSizedBag)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// IMU samples of a 0.1 s window out of one hour at 200 Hz, at random times.
static void BM_ReaderImuBetween(benchmark::State& state) {
  const fs::path dir = fs::temp_directory_path() / "metroloc-bench-reader";
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    IngestWriter w(dir, false, false, false);
    for (int i = 0; i < 3600 * 200; ++i) w.addImu(ImuSample{1000.0 + i * 0.005, {0, 0, 0}, {0, 0, 9.8}, 0, 0});
    w.close();
    test::writeText(dir / "manifest.json", "{}\n");
  }
  const IngestReader r(dir);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(1000.0, 4600.0);
  std::size_t n = 0;
  for (auto _ : state) {
    const double t = u(rng);
    n += r.imuBetween(t, t + 0.1).size();
  }
  benchmark::DoNotOptimize(n);
  fs::remove_all(dir);
}
BENCHMARK(BM_ReaderImuBetween);

BENCHMARK_MAIN();
