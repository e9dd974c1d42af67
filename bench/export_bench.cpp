// The export's voxelization and outlier filters (pipeline/mapping) on a synthetic 100 m tile of
// tunnel: a 2.75 m radius lining scanned in rings as the LiDAR sweeps it (scan order, as the
// points come), Gaussian range noise of 2 cm, 0.2 % of returns scattered up to 1 m off the wall.
// Figures: input points per second of voxelize + filter, and the voxel table's memory
// (docs/BENCHMARKS.md). BM_PclStatistical: PCL's StatisticalOutlierRemoval on the same voxels,
// for the comparison in docs/EXPORT.md. METROLOC_BENCH_PAGE_CACHE_MB sets the page cache's limit.
#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include "mapping/huge_page_array.h"
#include "mapping/outlier_filter.h"
#include "mapping/voxel_grid.h"

using namespace metroloc::mapping;

namespace {

using Point = PointSample;

const std::vector<Point>& tunnelPoints(std::size_t n) {
  static std::vector<Point> pts;
  if (pts.size() == n) return pts;
  pts.clear();
  pts.reserve(n);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double radius = 2.75, length = 100.0;
  // The sensor moves along x; each "frame" sweeps rings around it out to 40 m.
  const std::size_t per_frame = 100000;
  const std::size_t frames = (n + per_frame - 1) / per_frame;
  for (std::size_t f = 0; f < frames && pts.size() < n; ++f) {
    const double x0 = length * f / frames;
    for (std::size_t k = 0; k < per_frame && pts.size() < n; ++k) {
      const double ahead = 40.0 * std::pow(u(rng), 2.0);  // denser near the sensor, as a LiDAR
      const double phi = 2 * M_PI * (k % 1000) / 1000.0 + 0.001 * u(rng);
      double r = radius + noise(rng);
      if (u(rng) < 0.002) r -= u(rng);
      const double x = std::fmod(x0 + ahead, length);
      pts.push_back({Eigen::Vector3d(x, r * std::cos(phi), r * std::sin(phi)), 1000.0 + 0.1 * f, float(100 * u(rng)), 0.0f, false});
    }
  }
  return pts;
}

// Args: points, filter radius (mm), threads. Items: input points.
void BM_VoxelizeAndFilter(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(2));
  const auto& pts = tunnelPoints(state.range(0));
  OutlierFilterConfig cfg;
  cfg.radius_m = state.range(1) / 1000.0;
  std::size_t voxels = 0, mem = 0, removed = 0;
  for (auto _ : state) {
    VoxelGrid grid(0.02);
    grid.add(pts.data(), pts.size());
    mem = grid.memoryBytes();
    auto v = grid.take();
    voxels = v.size();
    const auto r = filterOutliers(v, cfg);
    removed = r.removed_radius + r.removed_statistical;
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations() * pts.size());
  state.counters["voxels"] = double(voxels);
  state.counters["removed"] = double(removed);
  state.counters["table_MB"] = mem / 1e6;
}

void BM_VoxelizeOnly(benchmark::State& state) {
  const auto& pts = tunnelPoints(state.range(0));
  for (auto _ : state) {
    VoxelGrid grid(0.02);
    grid.add(pts.data(), pts.size());
    auto v = grid.take();
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations() * pts.size());
}

// Args: points, filter radius (mm), threads. Items: voxels.
void BM_FilterOnly(benchmark::State& state) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(2));
  const auto& pts = tunnelPoints(state.range(0));
  VoxelGrid grid(0.02);
  grid.add(pts.data(), pts.size());
  const auto voxels = grid.take();
  OutlierFilterConfig cfg;
  cfg.radius_m = state.range(1) / 1000.0;
  for (auto _ : state) {
    state.PauseTiming();
    auto v = voxels;
    state.ResumeTiming();
    filterOutliers(v, cfg);
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations() * voxels.size());
  state.counters["voxels"] = double(voxels.size());
}

// PCL on the same voxels: StatisticalOutlierRemoval (k = 8, 3 sigma) and RadiusOutlierRemoval.
void BM_PclFilters(benchmark::State& state) {
  const auto& pts = tunnelPoints(state.range(0));
  VoxelGrid grid(0.02);
  grid.add(pts.data(), pts.size());
  const auto voxels = grid.take();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& v : voxels) cloud->push_back(pcl::PointXYZ(float(v.p.x()), float(v.p.y()), float(v.p.z())));
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ> a, b;
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(cloud);
    sor.setMeanK(8);
    sor.setStddevMulThresh(3.0);
    sor.filter(a);
    pcl::RadiusOutlierRemoval<pcl::PointXYZ> ror;
    ror.setInputCloud(cloud);
    ror.setRadiusSearch(state.range(1) / 1000.0);
    ror.setMinNeighborsInRadius(3);
    ror.filter(b);
    benchmark::DoNotOptimize(a.size() + b.size());
  }
  state.SetItemsProcessed(state.iterations() * voxels.size());
  state.counters["voxels"] = double(voxels.size());
}

// pcl::VoxelGrid at 2 cm over the synthetic tile (a straight tube: 100 m x 5.5 m x 5.5 m, 3.8e8
// voxels of bounding box, under its int32 limit; a real 100 m tile of a curved line, 90 m x 61 m
// x 7 m in demo, is 4.8e9 and it refuses it, returning the cloud unfiltered).
void BM_PclVoxelGrid(benchmark::State& state) {
  const auto& pts = tunnelPoints(state.range(0));
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& q : pts) cloud->push_back(pcl::PointXYZ(float(q.p.x()), float(q.p.y()), float(q.p.z())));
  std::size_t out = 0;
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ> a;
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setInputCloud(cloud);
    vg.setLeafSize(0.02f, 0.02f, 0.02f);
    vg.filter(a);
    out = a.size();
  }
  state.SetItemsProcessed(state.iterations() * pts.size());
  state.counters["output_points"] = double(out);
}

}  // namespace

// Real time and the CPU time of all threads (the machine is shared: CPU time shows the work).
BENCHMARK(BM_VoxelizeAndFilter)->Args({10000000, 100, 2})->Args({10000000, 100, 1})->Args({10000000, 50, 2})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);
BENCHMARK(BM_VoxelizeOnly)->Args({10000000})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);
BENCHMARK(BM_FilterOnly)->Args({10000000, 100, 2})->Args({10000000, 100, 1})->Args({10000000, 50, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);
BENCHMARK(BM_PclFilters)->Args({10000000, 100})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(1);
BENCHMARK(BM_PclVoxelGrid)->Args({10000000})->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->Iterations(1);
// METROLOC_BENCH_PAGE_CACHE_MB: the PageCache's limit (export.page_cache_mb; default the stage's).
int main(int argc, char** argv) {
  if (const char* mb = std::getenv("METROLOC_BENCH_PAGE_CACHE_MB")) PageCache::setLimit(std::size_t(std::atol(mb)) << 20);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
