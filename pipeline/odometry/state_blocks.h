#pragma once
// An IMU-centric state (equation 1) as the two parameter blocks the sliding windows solve:
// pose [p(3), q(4: x y z w)] = T_world_imu and speed_bias [v_world(3), accel bias(3), gyro bias(3)].
#include <Eigen/Geometry>

#include "odometry/lio_estimator.h"  // ImuState

namespace metroloc::odometry {

struct StateBlocks {
  double t_s = 0.0;
  double pose[7] = {0, 0, 0, 0, 0, 0, 1};
  double sb[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};

  Eigen::Isometry3d T() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(pose[0], pose[1], pose[2]);
    return T;
  }
  void setState(const ImuState& s) {
    const Eigen::Quaterniond q(s.T_world_imu.linear());
    for (int i = 0; i < 3; ++i) pose[i] = s.T_world_imu.translation()[i];
    pose[3] = q.x(), pose[4] = q.y(), pose[5] = q.z(), pose[6] = q.w();
    for (int i = 0; i < 3; ++i) sb[i] = s.v_world[i], sb[3 + i] = s.accel_bias[i], sb[6 + i] = s.gyro_bias[i];
    t_s = s.t_s;
  }
  ImuState state() const {
    ImuState s;
    s.t_s = t_s;
    s.T_world_imu = T();
    s.v_world = Eigen::Vector3d(sb[0], sb[1], sb[2]);
    s.accel_bias = Eigen::Vector3d(sb[3], sb[4], sb[5]);
    s.gyro_bias = Eigen::Vector3d(sb[6], sb[7], sb[8]);
    return s;
  }
};

}  // namespace metroloc::odometry
