#include "odometry/frame_features.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_map>

namespace metroloc::odometry {

bool isPlanar(const lidar::ClusterShape& s, const FeatureConfig& c) {
  return s.eigenvalues[0] < c.max_plane_thickness_m * c.max_plane_thickness_m &&
         s.eigenvalues[1] > c.min_plane_extent_m * c.min_plane_extent_m;
}

bool isStraight(const lidar::ClusterShape& s, const FeatureConfig& c) {
  return s.eigenvalues[1] < c.max_line_spread_m * c.max_line_spread_m &&
         s.eigenvalues[2] > c.min_line_extent_m * c.min_line_extent_m;
}

FrameFeatures buildFrameFeatures(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint8_t>& kind,
                                 const Eigen::Isometry3d& T_world_imu, const Eigen::Vector3d& origin,
                                 const FeatureConfig& config, const std::vector<float>& age) {
  FrameFeatures out;
  std::unordered_map<VoxelKey, lidar::PointCluster, VoxelKeyHash> planes;
  std::unordered_map<LineKey, lidar::PointCluster, LineKeyHash> lines;
  planes.reserve(points.size() / 8);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p = points[i].cast<double>();
    const Eigen::Vector3d w = T_world_imu * p;
    const Eigen::Vector3d ray = (p - origin).normalized();
    const double a = age.empty() ? 0.0 : age[i];
    if (kind.empty() || kind[i] == 0) {
      planes[voxelOf(w, config.plane_voxel_m)].add(p, ray, config.range_noise_m, a);
    } else {
      lines[{voxelOf(w, config.line_voxel_m), static_cast<LineKind>(kind[i])}].add(p, ray, config.range_noise_m, a);
    }
  }

  std::vector<PlaneObservation> flat;
  out.map_clusters.reserve(planes.size());
  for (const auto& [key, cluster] : planes) {
    if (cluster.n >= 2) out.map_clusters.push_back({key, cluster});
    if (cluster.n < config.min_plane_points) continue;
    ++out.plane_voxels;
    if (isPlanar(lidar::shapeOf(cluster), config)) flat.push_back({key, cluster});
  }
  // Keep the best-supported planes when there are too many (their information grows with the count).
  if (static_cast<int>(flat.size()) > config.max_planes) {
    std::nth_element(flat.begin(), flat.begin() + config.max_planes, flat.end(),
                     [](const PlaneObservation& a, const PlaneObservation& b) { return a.cluster_imu.n > b.cluster_imu.n; });
    flat.resize(config.max_planes);
  }
  // Deterministic order (hash-map order is not).
  std::sort(flat.begin(), flat.end(), [](const PlaneObservation& a, const PlaneObservation& b) {
    return std::tie(a.key.x, a.key.y, a.key.z) < std::tie(b.key.x, b.key.y, b.key.z);
  });
  out.planes = std::move(flat);

  for (const auto& [key, cluster] : lines) {
    if (cluster.n < config.min_line_points) continue;
    if (isStraight(lidar::shapeOf(cluster), config))
      out.lines.push_back({key.key, key.kind, cluster});
  }
  std::sort(out.lines.begin(), out.lines.end(), [](const LineObservation& a, const LineObservation& b) {
    return std::tie(a.kind, a.key.x, a.key.y, a.key.z) < std::tie(b.kind, b.key.x, b.key.y, b.key.z);
  });
  return out;
}

}  // namespace metroloc::odometry
