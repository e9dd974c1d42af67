#pragma once
// LiDAR depth for tracked image points (the paper's Fig. 6(b), after LVI-SAM and the depth
// association of DEMO/VINS with LiDAR): the de-skewed LiDAR points, already expressed in the
// camera's optical frame at the image time (the caller applies the camera-IMU-LiDAR extrinsics,
// the camera time offset and the motion between the LiDAR frame and the image), are projected
// into the image and bucketed. A tracked point's depth comes from the projected points within
// `search_radius_px`: the nearest surface among them (points more than `max_depth_spread` deeper
// than the nearest are background, and a pixel that mixes two surfaces is refused), a plane
// fitted to that surface's points, and the point's viewing ray intersected with the plane. A
// corner on a depth edge, a sparse neighbourhood or a poor plane gives no depth rather than a
// wrong one.
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "vision/pinhole_camera.h"

namespace metroloc::vision {

struct LidarDepthConfig {
  double search_radius_px = 4.0;    // the LiDAR's 0.16 deg raster is about 1.4 px of this camera
  int min_points = 4;               // on the nearest surface
  double max_depth_spread = 0.05;   // relative: deeper than (1 + this) x the nearest is background
  double max_background_share = 0.3;  // more background than this near the point: a depth edge
  double max_plane_rms_m = 0.03;
  double min_depth_m = 0.5, max_depth_m = 80.0;
};

struct PointDepth {
  double depth_m = std::numeric_limits<double>::quiet_NaN();  // camera z; NaN: none
  int support = 0;                                             // LiDAR points on the fitted plane
  bool valid() const { return depth_m == depth_m; }
};

class LidarDepthImage {
 public:
  LidarDepthImage(const LidarDepthConfig& config, const PinholeCamera& camera);
  // Replaces the points (camera optical frame, metres).
  void setPoints(const std::vector<Eigen::Vector3f>& points_camera);
  std::size_t projectedPoints() const { return uv_.size(); }
  // Depth of the point seen at normalised (undistorted) coordinates xy, detected at pixel uv_px.
  PointDepth depthAt(const Eigen::Vector2d& uv_px, const Eigen::Vector2d& xy_normalised) const;

 private:
  LidarDepthConfig config_;
  PinholeCamera camera_;
  int cellsX_ = 0, cellsY_ = 0;
  std::vector<std::uint32_t> cellStart_;   // CSR over cells
  std::vector<Eigen::Vector2f> uv_;        // sorted by cell
  std::vector<Eigen::Vector3f> xyz_;
};

}  // namespace metroloc::vision
