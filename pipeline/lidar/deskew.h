#pragma once
// Removes the motion distortion of a LiDAR frame: every point, taken at its own time over the
// sweep, is expressed in the LiDAR frame at one reference time (the frame's end by convention),
// with the poses the IMU propagation gives. Poses are sampled every `step_s` over the sweep and
// interpolated per point (the motion within a millisecond is far below the range noise).
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/imu_propagator.h"

namespace metroloc::lidar {

struct DeskewOptions {
  double step_s = 0.001;  // pose sampling over the sweep
};

// `xyz[i]` is in the LiDAR frame at time frame_t0_s + t_rel_s[i]; on return it is in the LiDAR
// frame at t_ref_s. T_imu_lidar: the LiDAR's pose in the IMU frame.
void deskewPoints(const imu::ImuPropagator& propagator, const Eigen::Isometry3d& T_imu_lidar, double frame_t0_s,
                  double t_ref_s, const std::vector<float>& t_rel_s, std::vector<Eigen::Vector3f>& xyz,
                  const DeskewOptions& options = {});

}  // namespace metroloc::lidar
