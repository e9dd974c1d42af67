// The simulator's scene: time per LiDAR frame (100k rays), per camera frame (960 x 540), per
// chunk built, in a curved shield tunnel and a station, on 1 and 2 threads.
// Run: build-*/bin/sim_scene_bench   (figures in docs/BENCHMARKS.md)
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>

#include "../tests/sim_scene/test_tracks.h"
#include "sim/scene/camera_model.h"
#include "sim/scene/lidar_model.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {
namespace {

const testing::CircularTrack& track() {
  static const testing::CircularTrack t(5200, 300, 0.03);
  return t;
}

SceneSpec lineSpec() {
  SceneSpec spec;
  spec.sections = {{SectionKind::kShieldTunnel, 0, 2000}, {SectionKind::kStation, 2000, 2140},
                   {SectionKind::kShieldTunnel, 2140, 5200}};
  return spec;
}

Eigen::Isometry3d lidarAt(double s) {
  Eigen::Isometry3d T = trackPose(track(), s);
  T.translate(Eigen::Vector3d(0, 0, 2.0));
  T.rotate(Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitY()));
  return T;
}

Eigen::Isometry3d cameraAt(double s) {
  Eigen::Isometry3d T = trackPose(track(), s);
  T.translate(Eigen::Vector3d(0.3, 0, 2.2));
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  T.rotate(R);
  return T;
}

// Arg 0: threads; arg 1: chainage of the sensor (1000: shield tunnel, 2050: station).
void BM_LidarFrame100k(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, state.range(0));
  const double s0 = static_cast<double>(state.range(1));
  SceneWindow scene(lineSpec(), track(), 1);
  scene.prepare(s0 - 5, s0 + 250);
  const LidarModel lidar(LidarConfig{});
  const SensorPoseAt pose = [s0](double t) { return lidarAt(s0 + 12.0 * t); };
  std::uint64_t frame = 0;
  std::size_t points = 0;
  for (auto _ : state) {
    const std::vector<LidarPoint> p = lidar.scan(scene, pose, 0.1 * (frame % 10), frame, 1);
    points = p.size();
    ++frame;
    benchmark::DoNotOptimize(p.data());
  }
  state.counters["rays"] = lidar.rays();
  state.counters["returns"] = static_cast<double>(points);
  state.counters["triangles"] = static_cast<double>(scene.triangleCount());
}
BENCHMARK(BM_LidarFrame100k)->ArgsProduct({{1, 2}, {1000, 2050}})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CameraFrame960x540(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, state.range(0));
  const double s0 = static_cast<double>(state.range(1));
  SceneWindow scene(lineSpec(), track(), 1);
  scene.prepare(s0 - 5, s0 + 250);
  const CameraRenderer camera(CameraConfig{});
  Eigen::Isometry3d T_light = trackPose(track(), s0);
  T_light.translate(Eigen::Vector3d(0.5, 0, 1.2));
  const std::vector<SpotLight> lights = {headLight(T_light, HeadLightSpec{})};
  std::uint64_t frame = 0;
  for (auto _ : state) {
    const std::vector<std::uint8_t> image = camera.render(scene, cameraAt(s0), lights, frame++, 1);
    benchmark::DoNotOptimize(image.data());
  }
}
BENCHMARK(BM_CameraFrame960x540)->ArgsProduct({{1, 2}, {1000, 2050}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Building one 50 m chunk's geometry (no Embree), shield tunnel or station.
void BM_BuildChunk(benchmark::State& state) {
  const SceneSpec spec = lineSpec();
  const int index = static_cast<int>(state.range(0));
  std::size_t triangles = 0;
  for (auto _ : state) {
    const SceneChunk chunk = buildSceneChunk(spec, track(), 1, index);
    triangles = chunk.triangles.size();
    benchmark::DoNotOptimize(chunk.vertices.data());
  }
  state.counters["triangles"] = static_cast<double>(triangles);
}
BENCHMARK(BM_BuildChunk)->Arg(20)->Arg(41)->Unit(benchmark::kMillisecond);

// Moving a 255 m window on by one chunk: one chunk built and its BVH committed, one dropped.
void BM_WindowAdvance50m(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, state.range(0));
  SceneWindow scene(lineSpec(), track(), 1);
  double s = 100;
  scene.prepare(s, s + 250);
  for (auto _ : state) {
    s += 50;
    if (s > 4800) {
      state.PauseTiming();
      s = 100;
      scene.prepare(s, s + 250);
      state.ResumeTiming();
    }
    scene.prepare(s, s + 250);
  }
}
BENCHMARK(BM_WindowAdvance50m)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace metroloc::sim

BENCHMARK_MAIN();
