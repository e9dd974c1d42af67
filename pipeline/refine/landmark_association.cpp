#include "refine/landmark_association.h"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <optional>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "odometry/voxel_key.h"

namespace metroloc::refine {

namespace {

using odometry::VoxelKey;
using odometry::VoxelKeyHash;
using odometry::voxelOf;

// Distinct keyframes among the observations.
std::size_t keyframesOf(const std::vector<ObservationRef>& obs) {
  std::size_t n = 0;
  std::uint32_t last = UINT32_MAX;
  for (const auto& o : obs) {  // observations are appended in keyframe order
    if (o.keyframe != last) ++n;
    last = o.keyframe;
  }
  return n;
}

// Keeps the observations within `span` keyframes around their median keyframe (they are in keyframe order).
void limitSpan(std::vector<ObservationRef>& obs, int span, std::size_t& rejected) {
  if (span <= 0 || obs.empty() || static_cast<int>(obs.back().keyframe - obs.front().keyframe) < span) return;
  const std::int64_t mid = obs[obs.size() / 2].keyframe;
  const std::int64_t lo = mid - span / 2, hi = lo + span - 1;
  std::vector<ObservationRef> kept;
  for (const auto& o : obs)
    if (o.keyframe >= lo && o.keyframe <= hi) kept.push_back(o);
  rejected += obs.size() - kept.size();
  obs = std::move(kept);
}

lidar::PointCluster mergedWorld(const std::vector<Eigen::Isometry3d>& T, const std::vector<ObservationRef>& obs,
                                const std::vector<FrameFeatures>& f, bool lines, int side) {
  lidar::PointCluster m;
  for (const auto& o : obs) {
    const auto& c = lines ? lineCluster(f, side, o) : f[o.keyframe].planes[o.index];
    m.add(c.transformed(T[o.keyframe]));
  }
  return m;
}

// Edges by proximity: each observation (in keyframe order) joins the landmark whose line it lies
// on, else starts one. Landmarks are found through a hash of the cells (1 m) their centres started in.
std::vector<LineLandmark> associateEdges(const std::vector<Eigen::Isometry3d>& T, const std::vector<FrameFeatures>& f,
                                         const RefineConfig& cfg) {
  struct Growing {
    lidar::PointCluster merged;
    Eigen::Vector3d c, u;
    double half_length;
    std::vector<ObservationRef> obs;
  };
  std::vector<Growing> g;
  std::unordered_map<VoxelKey, std::vector<std::uint32_t>, VoxelKeyHash> cells;
  const double cell = 1.0, cosMax = std::cos(cfg.edge_match_angle_deg * M_PI / 180.0);
  for (std::uint32_t k = 0; k < f.size(); ++k)
    for (std::uint32_t i = 0; i < f[k].edges.size(); ++i) {
      const lidar::PointCluster w = f[k].edges[i].transformed(T[k]);
      const auto shape = lidar::shapeOf(w);
      const Eigen::Vector3d mu = shape.mean, u = shape.direction();
      const double half = std::sqrt(3.0 * std::max(0.0, shape.eigenvalues[2]));  // uniform segment
      const VoxelKey key = voxelOf(mu, cell);
      std::uint32_t best = UINT32_MAX;
      double bestD = cfg.edge_match_distance_m;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = cells.find({key.x + dx, key.y + dy, key.z + dz});
            if (it == cells.end()) continue;
            for (auto j : it->second) {
              const auto& L = g[j];
              if (L.obs.back().keyframe == k || std::abs(L.u.dot(u)) < cosMax) continue;
              const Eigen::Vector3d d = mu - L.c;
              const double along = L.u.dot(d);
              const double across = (d - L.u * along).norm();
              if (std::abs(along) > L.half_length + half + 0.1 || across >= bestD) continue;
              best = j, bestD = across;
            }
          }
      if (best == UINT32_MAX) {
        cells[key].push_back(static_cast<std::uint32_t>(g.size()));
        g.push_back({w, mu, u, half, {{k, i}}});
      } else {
        auto& L = g[best];
        L.merged.add(w);
        const auto s = lidar::shapeOf(L.merged);
        L.c = s.mean, L.u = s.direction();
        L.half_length = std::sqrt(3.0 * std::max(0.0, s.eigenvalues[2]));
        L.obs.push_back({k, i});
      }
    }
  std::vector<LineLandmark> out;
  std::size_t trimmed = 0;
  for (auto& L : g) {
    limitSpan(L.obs, cfg.max_landmark_span_keyframes, trimmed);
    if (keyframesOf(L.obs) < static_cast<std::size_t>(std::max(1, cfg.min_observations))) continue;
    const double spread = std::sqrt(std::max(0.0, lidar::shapeOf(L.merged).eigenvalues[1]));
    if (spread > cfg.max_edge_spread_m) continue;
    out.push_back({kEdge, L.c, L.u, spread, std::move(L.obs)});
  }
  return out;
}

}  // namespace

namespace {

// An observation keyed by its landmark cell: (side, voxel), then keyframe and index, so that sorting
// puts each cell's observations side by side in keyframe order (what the hash map of cells gave,
// without its serial inserts).
struct KeyedObservation {
  std::int32_t side, x, y, z;
  ObservationRef obs;
  bool sameCell(const KeyedObservation& o) const { return side == o.side && x == o.x && y == o.y && z == o.z; }
  bool operator<(const KeyedObservation& o) const {
    if (side != o.side) return side < o.side;
    if (x != o.x) return x < o.x;
    if (y != o.y) return y < o.y;
    if (z != o.z) return z < o.z;
    return obs.keyframe != o.obs.keyframe ? obs.keyframe < o.obs.keyframe : obs.index < o.obs.index;
  }
};

// The cells' observation lists of a parallel-sorted key array.
std::vector<std::pair<int, std::vector<ObservationRef>>> cellsOf(std::vector<KeyedObservation>& keyed) {
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<std::pair<int, std::vector<ObservationRef>>> cells;
  for (std::size_t a = 0, b; a < keyed.size(); a = b) {
    for (b = a + 1; b < keyed.size() && keyed[b].sameCell(keyed[a]); ++b) {
    }
    std::vector<ObservationRef> obs;
    obs.reserve(b - a);
    for (std::size_t i = a; i < b; ++i) obs.push_back(keyed[i].obs);
    cells.emplace_back(keyed[a].side, std::move(obs));
  }
  return cells;
}

// Keyed observations of every frame, frames in parallel, in frame order.
template <typename PerFrame>
std::vector<KeyedObservation> keyedObservations(std::size_t frames, const PerFrame& perFrame) {
  std::vector<std::vector<KeyedObservation>> byFrame(frames);
  tbb::parallel_for(std::size_t(0), frames, [&](std::size_t k) { perFrame(static_cast<std::uint32_t>(k), byFrame[k]); });
  std::size_t n = 0;
  for (const auto& v : byFrame) n += v.size();
  std::vector<KeyedObservation> all;
  all.reserve(n);
  for (const auto& v : byFrame) all.insert(all.end(), v.begin(), v.end());
  return all;
}

}  // namespace

LandmarkAssociation associateLandmarks(const std::vector<Eigen::Isometry3d>& T, const std::vector<FrameFeatures>& f,
                                       const RefineConfig& cfg, const Eigen::Vector3d& lidarOrigin) {
  LandmarkAssociation out;
  const double cosMax = std::cos(cfg.outlier_angle_deg * M_PI / 180.0);
  const std::size_t minObs = static_cast<std::size_t>(std::max(1, cfg.min_observations));

  // Planes: observations grouped by the voxel of their world centre; each group (in parallel) is
  // fitted, cleaned of outliers and fitted again.
  std::atomic<std::size_t> far{0};
  auto planeKeyed = keyedObservations(f.size(), [&](std::uint32_t k, std::vector<KeyedObservation>& v) {
    for (std::uint32_t i = 0; i < f[k].planes.size(); ++i) {
      if (cfg.max_plane_range_m > 0 && (f[k].planes[i].mean() - lidarOrigin).norm() > cfg.max_plane_range_m) {
        far.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      const VoxelKey c = voxelOf(T[k] * f[k].planes[i].mean(), cfg.plane_voxel_m);
      v.push_back({0, c.x, c.y, c.z, {k, i}});
    }
  });
  out.far_observations = far.load();
  auto planeGroups = cellsOf(planeKeyed);
  planeKeyed = {};
  std::vector<std::optional<PlaneLandmark>> planes(planeGroups.size());
  std::vector<std::size_t> planeRejected(planeGroups.size(), 0);
  tbb::parallel_for(std::size_t(0), planeGroups.size(), [&](std::size_t g) {
    auto& obs = planeGroups[g].second;
    std::size_t trimmed = 0;
    limitSpan(obs, cfg.max_landmark_span_keyframes, trimmed);
    if (keyframesOf(obs) < minObs) return;
    for (int pass = 0; pass < 2; ++pass) {
      const auto shape = lidar::shapeOf(mergedWorld(T, obs, f, false, 0));
      const Eigen::Vector3d n = shape.normal();
      const double d = -n.dot(shape.mean);
      if (pass == 1) {
        if (keyframesOf(obs) < minObs) break;
        const double thick = std::sqrt(std::max(0.0, shape.eigenvalues[0]));
        if (thick > cfg.max_plane_thickness_m) break;
        // A strip is not a plane: its normal could turn about the strip's direction unseen.
        if (std::sqrt(std::max(0.0, shape.eigenvalues[1])) < cfg.min_plane_extent_m) break;
        planes[g] = PlaneLandmark{n, d, thick, shape.mean, std::move(obs)};
        break;
      }
      std::vector<ObservationRef> kept;
      for (const auto& o : obs) {
        const auto& c = f[o.keyframe].planes[o.index];
        const Eigen::Vector3d mu = T[o.keyframe] * c.mean();
        const Eigen::Vector3d no = T[o.keyframe].linear() * lidar::shapeOf(c).normal();
        if (std::abs(n.dot(mu) + d) > cfg.outlier_distance_m || std::abs(no.dot(n)) < cosMax)
          ++planeRejected[g];
        else
          kept.push_back(o);
      }
      obs = std::move(kept);
      if (obs.empty()) break;
    }
  });
  for (std::size_t g = 0; g < planes.size(); ++g) {
    out.rejected_observations += planeRejected[g];
    if (planes[g]) out.planes.push_back(std::move(*planes[g]));
  }

  // Rails: the same per side, as lines.
  auto railKeyed = keyedObservations(f.size(), [&](std::uint32_t k, std::vector<KeyedObservation>& v) {
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i = 0; i < f[k].rails[s].size(); ++i) {
        const VoxelKey c = voxelOf(T[k] * f[k].rails[s][i].mean(), cfg.rail_voxel_m);
        v.push_back({s, c.x, c.y, c.z, {k, i}});
      }
  });
  auto railGroups = cellsOf(railKeyed);
  std::vector<std::optional<LineLandmark>> rails(railGroups.size());
  std::vector<std::size_t> railRejected(railGroups.size(), 0);
  tbb::parallel_for(std::size_t(0), railGroups.size(), [&](std::size_t g) {
    const int side = railGroups[g].first;
    auto& obs = railGroups[g].second;
    std::size_t trimmed = 0;
    limitSpan(obs, cfg.max_landmark_span_keyframes, trimmed);
    if (keyframesOf(obs) < minObs) return;
    for (int pass = 0; pass < 2; ++pass) {
      const auto shape = lidar::shapeOf(mergedWorld(T, obs, f, true, side));
      const Eigen::Vector3d u = shape.direction();
      if (pass == 1) {
        if (keyframesOf(obs) < minObs) break;
        const double spread = std::sqrt(std::max(0.0, shape.eigenvalues[1]));
        if (spread > cfg.max_rail_spread_m) break;
        rails[g] = LineLandmark{side, shape.mean, u, spread, std::move(obs)};
        break;
      }
      std::vector<ObservationRef> kept;
      for (const auto& o : obs) {
        const auto& c = lineCluster(f, side, o);
        const Eigen::Vector3d mu = T[o.keyframe] * c.mean();
        const Eigen::Vector3d uo = T[o.keyframe].linear() * lidar::shapeOf(c).direction();
        const Eigen::Vector3d off = (mu - shape.mean) - u * u.dot(mu - shape.mean);
        if (off.norm() > cfg.outlier_distance_m || std::abs(uo.dot(u)) < cosMax)
          ++railRejected[g];
        else
          kept.push_back(o);
      }
      obs = std::move(kept);
      if (obs.empty()) break;
    }
  });
  for (std::size_t g = 0; g < rails.size(); ++g) {
    out.rejected_observations += railRejected[g];
    if (rails[g]) out.rails.push_back(std::move(*rails[g]));
  }
  if (cfg.use_edges) out.edges = associateEdges(T, f, cfg);
  // A deterministic order: by first observation.
  auto byFirst = [](const auto& a, const auto& b) {
    const auto &x = a.observations.front(), &y = b.observations.front();
    return x.keyframe != y.keyframe ? x.keyframe < y.keyframe : x.index < y.index;
  };
  std::sort(out.planes.begin(), out.planes.end(), byFirst);
  std::sort(out.rails.begin(), out.rails.end(), [&](const LineLandmark& a, const LineLandmark& b) {
    return a.side != b.side ? a.side < b.side : byFirst(a, b);
  });
  return out;
}

double medianPlaneThickness(const std::vector<Eigen::Isometry3d>& T, const std::vector<FrameFeatures>& f,
                            const std::vector<PlaneLandmark>& planes) {
  if (planes.empty()) return 0.0;
  std::vector<double> t(planes.size());
  tbb::parallel_for(std::size_t(0), planes.size(), [&](std::size_t j) {
    t[j] = std::sqrt(std::max(0.0, lidar::shapeOf(mergedWorld(T, planes[j].observations, f, false, 0)).eigenvalues[0]));
  });
  std::nth_element(t.begin(), t.begin() + t.size() / 2, t.end());
  return t[t.size() / 2];
}

std::vector<std::size_t> selectKeyframes(const std::vector<ImuState>& s, double min_distance_m, double max_interval_s) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!out.empty()) {
      const auto& last = s[out.back()];
      const bool moved = (s[i].T_world_imu.translation() - last.T_world_imu.translation()).norm() >= min_distance_m;
      const bool waited = s[i].t_s - last.t_s >= max_interval_s - 1e-9;
      if (!moved && !waited && i + 1 < s.size()) continue;
    }
    out.push_back(i);
  }
  return out;
}

}  // namespace metroloc::refine
