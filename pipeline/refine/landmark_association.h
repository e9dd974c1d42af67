#pragma once
// Which keyframes saw which landmark: the planes and rail pieces of the whole run, found again
// from the current trajectory at every outer round of the refinement (so that associations made
// with the odometry's drift are corrected as the trajectory improves).
//
// Planes: every plane cluster is moved into the world through its keyframe's pose and keyed by the
// world voxel (plane_voxel_m) its centroid falls in; the clusters of one voxel are one landmark.
// Rails: the same with rail_voxel_m pieces, left and right apart. Edges (short pieces whose
// centres move along the edge as the view changes) are grouped by proximity instead: an
// observation joins the edge landmark whose line it lies on (distance, angle, overlap). A landmark's plane (line) is the
// fit to the merged clusters (BALM's point-cluster sums, exact without the points); observations
// far from it or turned against it are dropped as outliers, and a landmark seen by fewer than
// min_observations keyframes, or not flat (straight) enough once merged, is not used.
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "refine/refine_problem.h"

namespace metroloc::refine {

struct ObservationRef {
  std::uint32_t keyframe;
  std::uint32_t index;  // into FrameFeatures::planes or rails[side]
};

struct PlaneLandmark {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, world
  double d = 0.0;                                      // n.x + d = 0
  double thickness_m = 0.0;                            // of the merged clusters
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // of the merged clusters, world
  std::vector<ObservationRef> observations;
};

// A rail piece or an edge.
struct LineLandmark {
  int side = 0;                                        // rails: 0 left, 1 right; edges: kEdge
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // world
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double spread_m = 0.0;
  std::vector<ObservationRef> observations;
};

constexpr int kEdge = 2;

// The cluster an observation refers to.
inline const lidar::PointCluster& lineCluster(const std::vector<FrameFeatures>& f, int side, const ObservationRef& o) {
  return side == kEdge ? f[o.keyframe].edges[o.index] : f[o.keyframe].rails[side][o.index];
}

struct LandmarkAssociation {
  std::vector<PlaneLandmark> planes;
  std::vector<LineLandmark> rails;
  std::vector<LineLandmark> edges;
  std::size_t rejected_observations = 0;
  std::size_t far_observations = 0;  // plane observations beyond max_plane_range_m, not used
};

// `lidar_origin_imu_m`: where the LiDAR's rays start in the IMU frame (for max_plane_range_m).
LandmarkAssociation associateLandmarks(const std::vector<Eigen::Isometry3d>& T_world_imu,
                                       const std::vector<FrameFeatures>& features, const RefineConfig& config,
                                       const Eigen::Vector3d& lidar_origin_imu_m = Eigen::Vector3d::Zero());

// The thickness of each plane landmark's merged clusters seen through the poses `T_world_imu`
// (sqrt of the smallest eigenvalue of the surface covariance), and their median.
double medianPlaneThickness(const std::vector<Eigen::Isometry3d>& T_world_imu, const std::vector<FrameFeatures>& features,
                            const std::vector<PlaneLandmark>& planes);

// Keyframes among a run's LiDAR frame states: a frame is one when the vehicle moved at least
// min_distance_m or max_interval_s passed since the last keyframe (at speed every frame is one; at
// rest one a max_interval_s). Returns indices into `states`.
std::vector<std::size_t> selectKeyframes(const std::vector<ImuState>& states, double min_distance_m,
                                         double max_interval_s);

}  // namespace metroloc::refine
