#include "evaluation/map_accuracy.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <tbb/combinable.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "evaluation/point_voxel_index.h"
#include "evaluation/track_chainage.h"
#include "sim/scene/surface_sampling.h"

namespace metroloc::evaluation {

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();

void validate(const MapAccuracyConfig& c) {
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0)) throw std::invalid_argument(std::string("map accuracy: ") + name + " must be positive");
  };
  positive(c.search_radius_m, "search_radius_m");
  positive(c.histogram_bin_m, "histogram_bin_m");
  positive(c.completeness_radius_m, "completeness_radius_m");
  positive(c.sample_density_per_m2, "sample_density_per_m2");
  positive(c.reach_m, "reach_m");
  positive(c.view_spacing_m, "view_spacing_m");
  positive(c.window_m, "window_m");
  if (!(c.max_incidence_deg > 0.0 && c.max_incidence_deg <= 90.0))
    throw std::invalid_argument("map accuracy: max_incidence_deg must be in (0, 90]");
  if (!(c.occlusion_tolerance_m >= 0.0)) throw std::invalid_argument("map accuracy: occlusion_tolerance_m must not be negative");
}

// The track centre line every metre, for the chainage of points and poses.
TrackChainage centreLine(const sim::TrackGeometry& track) {
  std::vector<double> s;
  std::vector<Eigen::Vector3d> p;
  for (double c = 0.0; c < track.length_m(); c += 1.0) s.push_back(c), p.push_back(track.frameAt(c).p_world_track);
  s.push_back(track.length_m());
  p.push_back(track.frameAt(track.length_m()).p_world_track);
  return TrackChainage(std::move(s), std::move(p));
}

// numpy's default percentile (linear between order statistics) of sorted values; unset where it
// depends on an infinite value.
std::optional<double> percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::nullopt;
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos)), hi = std::min(lo + 1, sorted.size() - 1);
  const double f = pos - static_cast<double>(lo);
  if (!std::isfinite(sorted[lo]) || (f > 0.0 && !std::isfinite(sorted[hi]))) return std::nullopt;
  return f > 0.0 ? sorted[lo] + f * (sorted[hi] - sorted[lo]) : sorted[lo];
}

struct View {
  Eigen::Isometry3d T_world_lidar;
  Eigen::Matrix3d R_lidar_world;
  double chainage_m;
};

struct Counts {
  std::array<std::size_t, sim::kSurfaceLabelCount> visible{}, covered{};
};

}  // namespace

MapAccuracy mapAccuracy(const std::vector<Eigen::Vector3d>& p_world_map, sim::SceneWindow& scene, const LidarViews& lidar,
                        const MapAccuracyConfig& config) {
  validate(config);
  if (lidar.T_world_lidar.empty()) throw std::invalid_argument("map accuracy: no LiDAR pose");
  const sim::TrackGeometry& track = scene.track();
  const sim::SceneSpec& spec = scene.spec();
  const TrackChainage line = centreLine(track);
  MapAccuracy out;

  // The LiDAR poses, one per view_spacing_m of path, in chainage order.
  std::vector<View> views;
  Eigen::Vector3d last = lidar.T_world_lidar.front().translation();
  double path_m = 0.0;
  for (std::size_t i = 0; i < lidar.T_world_lidar.size(); ++i) {
    const Eigen::Isometry3d& T = lidar.T_world_lidar[i];
    path_m += (T.translation() - last).norm();
    last = T.translation();
    if (i > 0 && path_m < config.view_spacing_m) continue;
    path_m = 0.0;
    views.push_back({T, T.linear().transpose(), line.locate(T.translation()).chainage_m});
  }
  std::sort(views.begin(), views.end(), [](const View& a, const View& b) { return a.chainage_m < b.chainage_m; });
  std::vector<double> view_chainage(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) view_chainage[i] = views[i].chainage_m;
  out.views = views.size();

  // The surfaces that count: from the first view's chainage minus the reach (a LiDAR looking back)
  // to the last view's plus the reach.
  out.chainage_begin_m = std::max(0.0, view_chainage.front() - config.reach_m);
  out.chainage_end_m = std::min(track.length_m(), view_chainage.back() + config.reach_m);
  const int sample_k0 = sim::chunkIndexAt(spec, track, out.chainage_begin_m);
  const int sample_k1 = sim::chunkIndexAt(spec, track, out.chainage_end_m);

  // Each map point's chunk, by its chainage; the points bucketed by chunk.
  const std::size_t n = p_world_map.size();
  out.points = n;
  std::vector<int> point_chunk(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    point_chunk[i] = sim::chunkIndexAt(spec, track, line.locate(p_world_map[i]).chainage_m);
  });
  const int chunks = sim::chunkCount(spec, track);
  std::vector<std::size_t> chunk_start(static_cast<std::size_t>(chunks) + 1, 0);
  for (int k : point_chunk) ++chunk_start[static_cast<std::size_t>(k) + 1];
  for (int k = 0; k < chunks; ++k) chunk_start[k + 1] += chunk_start[k];
  std::vector<std::size_t> order(n);
  {
    std::vector<std::size_t> fill(chunk_start.begin(), chunk_start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[point_chunk[i]]++] = i;
  }

  const PointVoxelIndex index(p_world_map, config.completeness_radius_m);
  const double cos_max_incidence = std::cos(config.max_incidence_deg * kDeg);
  const double half_h = 0.5 * lidar.horizontal_fov_deg * kDeg, half_v = 0.5 * lidar.vertical_fov_deg * kDeg;

  // Could the LiDAR see q from some view? Views nearest in chainage first.
  auto visible = [&](const Eigen::Vector3d& q) {
    const double s = line.locate(q).chainage_m;
    const std::size_t mid = static_cast<std::size_t>(std::lower_bound(view_chainage.begin(), view_chainage.end(), s) - view_chainage.begin());
    std::size_t left = mid, right = mid;  // candidates: [left - 1] going back, [right] going on
    const double window = config.reach_m + 2.0;  // chainage and distance differ a little in curves
    while (true) {
      const bool can_left = left > 0 && s - view_chainage[left - 1] <= window;
      const bool can_right = right < views.size() && view_chainage[right] - s <= window;
      if (!can_left && !can_right) return false;
      const View& v = (can_left && (!can_right || s - view_chainage[left - 1] <= view_chainage[right] - s))
                          ? views[--left]
                          : views[right++];
      const Eigen::Vector3d o = v.T_world_lidar.translation();
      const Eigen::Vector3d d = q - o;
      const double r = d.norm();
      if (r > config.reach_m || r < lidar.min_range_m) continue;
      const Eigen::Vector3d u = v.R_lidar_world * (d / r);
      if (std::abs(std::atan2(u.y(), u.x())) > half_h || std::abs(std::asin(std::clamp(u.z(), -1.0, 1.0))) > half_v) continue;
      const Eigen::Vector3f dir = (d / r).cast<float>();
      const sim::RayHit hit = scene.castRay(o, dir, static_cast<float>(r + 0.1));
      if (!hit.hit() || hit.distance_m < r - config.occlusion_tolerance_m) continue;
      if (std::abs(hit.normal_world.dot(dir)) < cos_max_incidence) continue;
      return true;
    }
  };

  std::vector<double> distance_m(n, kInf);
  const int batch = std::max(1, static_cast<int>(std::lround(config.window_m / spec.chunk_length_m)));
  const int k_lo = std::min(sample_k0, n ? *std::min_element(point_chunk.begin(), point_chunk.end()) : sample_k0);
  const int k_hi = std::max(sample_k1, n ? *std::max_element(point_chunk.begin(), point_chunk.end()) : sample_k1);
  const double margin_m = std::max(config.reach_m, config.search_radius_m) + sim::SceneWindow::kChunkOverhang_m;
  tbb::combinable<Counts> counts;
  std::atomic<std::size_t> samples{0};
  for (int ka = k_lo; ka <= k_hi; ka += batch) {
    const int kb = std::min(k_hi, ka + batch - 1);
    const bool has_points = chunk_start[kb + 1] > chunk_start[ka];
    const bool has_samples = kb >= sample_k0 && ka <= sample_k1;
    if (!has_points && !has_samples) continue;
    scene.prepare(ka * spec.chunk_length_m - margin_m, (kb + 1) * spec.chunk_length_m + margin_m);

    // Accuracy: the points of these chunks.
    tbb::parallel_for(chunk_start[ka], chunk_start[kb + 1], [&](std::size_t j) {
      const std::size_t i = order[j];
      distance_m[i] = scene.distanceToSurface(p_world_map[i], config.search_radius_m);
    });

    // Completeness: the surface samples of these chunks.
    for (int k = std::max(ka, sample_k0); k <= std::min(kb, sample_k1); ++k) {
      const sim::SceneChunk* chunk = scene.chunk(k);
      if (!chunk) continue;
      const std::vector<sim::SurfaceSample> ss =
          sim::sampleSurfaces(*chunk, config.sample_density_per_m2, config.seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(k));
      samples += ss.size();
      tbb::parallel_for(std::size_t(0), ss.size(), [&](std::size_t i) {
        const Eigen::Vector3d& q = ss[i].point_world;
        if (!visible(q)) return;
        const auto label = static_cast<std::size_t>(ss[i].tag.label);
        Counts& c = counts.local();
        ++c.visible[label];
        if (index.anyWithin(q, config.completeness_radius_m)) ++c.covered[label];
      });
    }
  }

  // Accuracy statistics.
  double sum = 0.0;
  const auto bins = static_cast<std::size_t>(std::ceil(config.search_radius_m / config.histogram_bin_m - 1e-9));
  out.histogram.assign(std::max<std::size_t>(1, bins), 0);
  for (double d : distance_m) {
    if (std::isfinite(d)) {
      sum += d;
      ++out.histogram[std::min(out.histogram.size() - 1, static_cast<std::size_t>(d / config.histogram_bin_m))];
    } else {
      ++out.points_beyond_search;
    }
    if (d <= config.completeness_radius_m) ++out.points_within_radius;
  }
  const std::size_t near = n - out.points_beyond_search;
  out.mean_m = near ? sum / static_cast<double>(near) : 0.0;
  tbb::parallel_sort(distance_m.begin(), distance_m.end());
  out.median_m = percentile(distance_m, 0.5);
  out.p95_m = percentile(distance_m, 0.95);
  out.p99_m = percentile(distance_m, 0.99);
  out.max_m = percentile(distance_m, 1.0);

  // Completeness.
  counts.combine_each([&](const Counts& c) {
    for (int l = 0; l < sim::kSurfaceLabelCount; ++l) out.visible_by_label[l] += c.visible[l], out.covered_by_label[l] += c.covered[l];
  });
  out.samples = samples;
  for (int l = 0; l < sim::kSurfaceLabelCount; ++l) out.visible_samples += out.visible_by_label[l], out.covered_samples += out.covered_by_label[l];
  out.visible_area_m2 = static_cast<double>(out.visible_samples) / config.sample_density_per_m2;
  out.completeness = out.visible_samples ? static_cast<double>(out.covered_samples) / static_cast<double>(out.visible_samples) : 0.0;
  return out;
}

}  // namespace metroloc::evaluation
