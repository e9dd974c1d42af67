// MetroVIO front end speed on synthetic 960 x 540 images (the simulator's camera size): point
// tracking per image (CLAHE, forward-backward KLT, RANSAC, detection to 150 points) and LiDAR
// depth for 150 points from a 100k-point frame. The whole per-image VIO time on a real run comes
// from odometry/vio_diagnostics.json (bench/vio_speed.sh).
#include <benchmark/benchmark.h>

#include <memory>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <malloc.h>

#include <cstdlib>

#include <opencv2/imgcodecs.hpp>

#include "formats/ingest/reader.h"
#include "vision/lidar_depth.h"
#include "vision/point_tracker.h"

using namespace metroloc::vision;

namespace {

PinholeCamera camera() {
  PinholeCamera c;
  c.width_px = 960, c.height_px = 540;
  c.fx = c.fy = 480.0, c.cx = 479.5, c.cy = 269.5;
  return c;
}

cv::Mat texture() {
  cv::Mat noise(1080, 1920, CV_32F), fine, coarse, out;
  cv::RNG rng(1);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, fine, cv::Size(0, 0), 1.5);
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 8.0);
  cv::Mat sum = fine + 3.0 * coarse;
  cv::normalize(sum, sum, 0, 255, cv::NORM_MINMAX);
  sum.convertTo(out, CV_8U);
  return out;
}

void BM_PointTracker(benchmark::State& state) {
  cv::setNumThreads(static_cast<int>(state.range(0)));
  const cv::Mat big = texture();
  // 40 images of a slow forward motion (a zoom about the centre), cycled.
  std::vector<cv::Mat> frames;
  for (int k = 0; k < 40; ++k) {
    const cv::Mat M = cv::getRotationMatrix2D(cv::Point2f(959.5f, 539.5f), 0.0, 1.0 + 0.004 * k);
    cv::Mat z;
    cv::warpAffine(big, z, M, big.size());
    frames.push_back(z(cv::Rect(480, 270, 960, 540)).clone());
  }
  std::unique_ptr<PointTracker> tracker;
  std::size_t k = 0;
  double t = 0.0, eq = 0, flow = 0, ransac = 0, detect = 0;
  for (auto _ : state) {
    const cv::Mat& f = frames[k % frames.size()];
    if (k % frames.size() == 0) tracker = std::make_unique<PointTracker>(PointTrackerConfig{}, camera());
    auto out = tracker->track({f.cols, f.rows, static_cast<int>(f.step), f.data}, t);
    benchmark::DoNotOptimize(out.points.data());
    eq += out.stats.time_equalize_ms, flow += out.stats.time_flow_ms, ransac += out.stats.time_ransac_ms,
        detect += out.stats.time_detect_ms;
    ++k, t += 0.05;
  }
  const double n = static_cast<double>(k);
  state.counters["equalize_pyramid_ms"] = eq / n;
  state.counters["flow_ms"] = flow / n;
  state.counters["ransac_ms"] = ransac / n;
  state.counters["detect_ms"] = detect / n;
}
BENCHMARK(BM_PointTracker)->Arg(1)->Unit(benchmark::kMillisecond);

// The same on a run's own images: METROLOC_VIO_BENCH_RUN=RUN (an ingested run with a camera).
void BM_PointTrackerOnRun(benchmark::State& state) {
  const char* run = std::getenv("METROLOC_VIO_BENCH_RUN");
  if (!run) {
    state.SkipWithError("set METROLOC_VIO_BENCH_RUN to an ingested run");
    return;
  }
  cv::setNumThreads(1);
  // As the odometry stage in vio mode (stages/odometry/vio_run.cpp); MALLOC_DEFAULT=1 to compare.
  if (!std::getenv("MALLOC_DEFAULT")) {
    mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
    mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  }
  metroloc::IngestReader in(std::string(run) + "/ingest");
  const auto images = in.cameraImages();
  std::vector<cv::Mat> frames;
  for (std::size_t i = images.size() / 3; i < images.size() / 3 + 200 && i < images.size(); ++i) {
    const auto b = in.cameraImageBytes(i);
    const cv::Mat raw(1, static_cast<int>(b.size()), CV_8UC1, const_cast<std::uint8_t*>(b.data()));
    frames.push_back(cv::imdecode(raw, cv::IMREAD_GRAYSCALE));
  }
  PinholeCamera cam = camera();
  cam.fx = cam.fy = frames.front().cols / 2.0;
  std::unique_ptr<PointTracker> tracker;
  std::size_t k = 0;
  double eq = 0, flow = 0, ransac = 0, detect = 0, cpu = 0;
  for (auto _ : state) {
    if (k % frames.size() == 0) {
      PointTrackerConfig c;
      c.quality_level = state.range(0) / 1000.0;
      tracker = std::make_unique<PointTracker>(c, cam);
    }
    const cv::Mat& f = frames[k % frames.size()];
    auto out = tracker->track({f.cols, f.rows, static_cast<int>(f.step), f.data}, 0.05 * k);
    eq += out.stats.time_equalize_ms, flow += out.stats.time_flow_ms, ransac += out.stats.time_ransac_ms,
        detect += out.stats.time_detect_ms, cpu += out.stats.cpu_ms;
    ++k;
  }
  const double n = static_cast<double>(k);
  state.counters["equalize_pyramid_ms"] = eq / n;
  state.counters["flow_ms"] = flow / n;
  state.counters["ransac_ms"] = ransac / n;
  state.counters["detect_ms"] = detect / n;
  state.counters["cpu_ms"] = cpu / n;
}
// Argument: goodFeaturesToTrack's quality level in thousandths.
BENCHMARK(BM_PointTrackerOnRun)->Arg(10)->MinTime(3.0)->Unit(benchmark::kMillisecond);

void BM_LidarDepth(benchmark::State& state) {
  std::vector<Eigen::Vector3f> pts;
  for (double az = -32.5; az <= 32.5; az += 0.16)
    for (double el = -20; el <= 20; el += 0.16) {
      const Eigen::Vector3d r(std::tan(az * M_PI / 180), std::tan(el * M_PI / 180), 1.0);
      pts.push_back((r * (6.0 + 2.0 * std::sin(az * 0.1))).cast<float>());
    }
  LidarDepthImage depth({}, camera());
  cv::RNG rng(2);
  std::vector<Eigen::Vector2d> uv(150);
  for (auto& p : uv) p = Eigen::Vector2d(rng.uniform(200.0, 760.0), rng.uniform(100.0, 440.0));
  for (auto _ : state) {
    depth.setPoints(pts);
    int n = 0;
    for (const auto& p : uv) n += depth.depthAt(p, camera().normalised(p)).valid();
    benchmark::DoNotOptimize(n);
  }
}
BENCHMARK(BM_LidarDepth)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
