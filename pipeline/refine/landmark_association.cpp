#include "refine/landmark_association.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "odometry/voxel_key.h"

namespace metroloc::refine {

namespace {

using odometry::VoxelKey;
using odometry::VoxelKeyHash;
using odometry::voxelOf;

struct SideKeyHash {
  std::size_t operator()(const std::pair<int, VoxelKey>& k) const { return VoxelKeyHash{}(k.second) * 3 + k.first; }
};
struct SideKeyEq {
  bool operator()(const std::pair<int, VoxelKey>& a, const std::pair<int, VoxelKey>& b) const {
    return a.first == b.first && a.second == b.second;
  }
};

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

LandmarkAssociation associateLandmarks(const std::vector<Eigen::Isometry3d>& T, const std::vector<FrameFeatures>& f,
                                       const RefineConfig& cfg, const Eigen::Vector3d& lidarOrigin) {
  LandmarkAssociation out;
  const double cosMax = std::cos(cfg.outlier_angle_deg * M_PI / 180.0);
  const std::size_t minObs = static_cast<std::size_t>(std::max(1, cfg.min_observations));

  // Planes.
  std::unordered_map<VoxelKey, std::vector<ObservationRef>, VoxelKeyHash> planeGroups;
  for (std::uint32_t k = 0; k < f.size(); ++k)
    for (std::uint32_t i = 0; i < f[k].planes.size(); ++i) {
      if (cfg.max_plane_range_m > 0 && (f[k].planes[i].mean() - lidarOrigin).norm() > cfg.max_plane_range_m) {
        ++out.far_observations;
        continue;
      }
      planeGroups[voxelOf(T[k] * f[k].planes[i].mean(), cfg.plane_voxel_m)].push_back({k, i});
    }
  std::size_t trimmed = 0;
  for (auto& [key, obs] : planeGroups) {
    limitSpan(obs, cfg.max_landmark_span_keyframes, trimmed);
    if (keyframesOf(obs) < minObs) continue;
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
        out.planes.push_back({n, d, thick, shape.mean, std::move(obs)});
        break;
      }
      std::vector<ObservationRef> kept;
      for (const auto& o : obs) {
        const auto& c = f[o.keyframe].planes[o.index];
        const Eigen::Vector3d mu = T[o.keyframe] * c.mean();
        const Eigen::Vector3d no = T[o.keyframe].linear() * lidar::shapeOf(c).normal();
        if (std::abs(n.dot(mu) + d) > cfg.outlier_distance_m || std::abs(no.dot(n)) < cosMax)
          ++out.rejected_observations;
        else
          kept.push_back(o);
      }
      obs = std::move(kept);
      if (obs.empty()) break;
    }
  }

  // Rails.
  std::unordered_map<std::pair<int, VoxelKey>, std::vector<ObservationRef>, SideKeyHash, SideKeyEq> railGroups;
  for (std::uint32_t k = 0; k < f.size(); ++k)
    for (int s = 0; s < 2; ++s)
      for (std::uint32_t i = 0; i < f[k].rails[s].size(); ++i)
        railGroups[{s, voxelOf(T[k] * f[k].rails[s][i].mean(), cfg.rail_voxel_m)}].push_back({k, i});
  for (auto& [key, obs] : railGroups) {
    const int side = key.first;
    limitSpan(obs, cfg.max_landmark_span_keyframes, trimmed);
    if (keyframesOf(obs) < minObs) continue;
    for (int pass = 0; pass < 2; ++pass) {
      const auto shape = lidar::shapeOf(mergedWorld(T, obs, f, true, side));
      const Eigen::Vector3d u = shape.direction();
      if (pass == 1) {
        if (keyframesOf(obs) < minObs) break;
        const double spread = std::sqrt(std::max(0.0, shape.eigenvalues[1]));
        if (spread > cfg.max_rail_spread_m) break;
        out.rails.push_back({side, shape.mean, u, spread, std::move(obs)});
        break;
      }
      std::vector<ObservationRef> kept;
      for (const auto& o : obs) {
        const auto& c = lineCluster(f, side, o);
        const Eigen::Vector3d mu = T[o.keyframe] * c.mean();
        const Eigen::Vector3d uo = T[o.keyframe].linear() * lidar::shapeOf(c).direction();
        const Eigen::Vector3d off = (mu - shape.mean) - u * u.dot(mu - shape.mean);
        if (off.norm() > cfg.outlier_distance_m || std::abs(uo.dot(u)) < cosMax)
          ++out.rejected_observations;
        else
          kept.push_back(o);
      }
      obs = std::move(kept);
      if (obs.empty()) break;
    }
  }
  if (cfg.use_edges) out.edges = associateEdges(T, f, cfg);
  // A deterministic order (the hash maps' is not): by first observation.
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
  std::vector<double> t;
  t.reserve(planes.size());
  for (const auto& p : planes)
    t.push_back(std::sqrt(std::max(0.0, lidar::shapeOf(mergedWorld(T, p.observations, f, false, 0)).eigenvalues[0])));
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
