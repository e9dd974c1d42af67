#pragma once
// The LiDAR features of one de-skewed frame, as the LIO matches them against the map and the
// refinement ties them into landmarks: the frame's points, binned in a world-frame voxel grid
// through the IMU-predicted pose, summarised per voxel as point clusters (lidar/point_cluster.h)
// in the IMU frame at the frame's end.
//  - planes: every voxel of the plane grid whose points are flat (P = [n, d] by the cluster's
//    eigen-decomposition; the residuals use the whole cluster, the point-cluster form of BALM);
//  - lines: the points of each line feature (the two rails, depth-continuous edges), binned in
//    the line grid, kept where they are straight: a line through the cluster's mean along its
//    main eigenvector.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "lidar/point_cluster.h"
#include "odometry/voxel_key.h"

namespace metroloc::odometry {

enum class LineKind : std::uint8_t { kRailLeft = 1, kRailRight = 2, kEdge = 3 };

// A line-grid voxel of one kind of line (the rails share voxels where they run close).
struct LineKey {
  VoxelKey key;
  LineKind kind;
  bool operator==(const LineKey& o) const { return key == o.key && kind == o.kind; }
};
struct LineKeyHash {
  std::size_t operator()(const LineKey& k) const { return VoxelKeyHash()(k.key) * 31u + static_cast<std::size_t>(k.kind); }
};

struct FeatureConfig {
  double plane_voxel_m = 0.5;
  int min_plane_points = 12;
  double max_plane_thickness_m = 0.035;  // sqrt of the smallest eigenvalue (surface covariance)
  double range_noise_m = 0.02;           // LiDAR range noise, 1 sigma along the ray
  double min_plane_extent_m = 0.08;      // sqrt of the middle eigenvalue: not a line
  int max_planes = 1200;                 // per frame, spread over the frame by point count
  double line_voxel_m = 2.0;
  int min_line_points = 8;
  double max_line_spread_m = 0.03;       // sqrt of the middle eigenvalue
  double min_line_extent_m = 0.25;       // sqrt of the largest eigenvalue
  // The map stops adding to a voxel once it holds this many points: a full voxel is an anchor
  // that no longer follows the current estimate (without it, a standing or slowly drifting
  // vehicle floods the map with its own recent pose and the map is dragged along).
  double map_voxel_max_points = 400.0;
};

struct PlaneObservation {
  VoxelKey key;                     // plane grid, world frame (through the predicted pose)
  lidar::PointCluster cluster_imu;  // the voxel's points, IMU frame at the frame end
};

struct LineObservation {
  VoxelKey key;  // line grid, world frame
  LineKind kind;
  lidar::PointCluster cluster_imu;
};

// A depth-continuous edge (lidar/edge_extractor.h), IMU frame, as points sampled along it (so
// that it is a point cluster like the rest: its mean and main direction are the line).
struct EdgeObservation {
  lidar::PointCluster cluster_imu;
  double length_m = 0.0;
};

// The motion the frame's points were de-skewed with, to first order over the sweep: the velocity
// at the frame's end in the IMU frame and the gyro bias (the rate error a later estimate corrects).
// A later, better estimate of both re-de-skews the clusters (refine/deskew_correction.h).
struct DeskewMotion {
  Eigen::Vector3d v_imu_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
};

struct FrameFeatures {
  DeskewMotion deskew;
  std::vector<PlaneObservation> planes;
  std::vector<LineObservation> lines;
  std::vector<EdgeObservation> edges;
  // Every plane-grid voxel with at least two points, flat or not: what the frame adds to the map.
  std::vector<PlaneObservation> map_clusters;
  std::size_t plane_voxels = 0;  // voxels with enough points (planar or not)
};

// `points_imu`: the de-skewed frame in the IMU frame; `line_kind[i]` (0: none) marks the points of
// line features; T_world_imu: the predicted pose that places the points in the world grids;
// lidar_origin_imu: where the rays start (the direction of each point's range noise); age_s[i]
// (empty: all 0): how long before the frame's end point i was measured.
FrameFeatures buildFrameFeatures(const std::vector<Eigen::Vector3f>& points_imu,
                                 const std::vector<std::uint8_t>& line_kind, const Eigen::Isometry3d& T_world_imu,
                                 const Eigen::Vector3d& lidar_origin_imu, const FeatureConfig& config,
                                 const std::vector<float>& age_s = {});

// Whether a cluster is flat / straight enough by the config.
bool isPlanar(const lidar::ClusterShape& shape, const FeatureConfig& config);
bool isStraight(const lidar::ClusterShape& shape, const FeatureConfig& config);

}  // namespace metroloc::odometry
