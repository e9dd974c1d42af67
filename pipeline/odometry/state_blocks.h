#pragma once
// An IMU-centric state (equation 1) as the two parameter blocks the sliding windows solve:
// pose [p(3), q(4: x y z w)] = T_world_imu and speed_bias [v_world(3), accel bias(3), gyro bias(3)].
#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "imu/imu_preintegrator.h"
#include "odometry/state_prior.h"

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

// A window (a sequence of pointers to states with `pre`, the preintegration from the previous
// state): preintegrates again where the previous state's biases moved away from the linearisation
// point (20 mm/s^2, 0.2 mrad/s).
template <class Window>
void repropagateIfBiasesMoved(Window& window) {
  for (std::size_t k = 1; k < window.size(); ++k) {
    const auto& a = *window[k - 1];
    auto& b = *window[k];
    const Eigen::Vector3d ba(a.sb[3], a.sb[4], a.sb[5]), bg(a.sb[6], a.sb[7], a.sb[8]);
    if ((ba - b.pre->accelBias()).norm() > 0.02 || (bg - b.pre->gyroBias()).norm() > 2e-4) b.pre->repropagate(ba, bg);
  }
}

// Yaw of a state about the world's z axis (the vertical, up to the plumb line's deflection).
inline double yawOf(const StateBlocks& x) {
  const Eigen::Matrix3d R = x.T().linear();
  return std::atan2(R(1, 0), R(0, 0));
}

// Moves a window (pointers to StateBlocks, oldest first) rigidly, by a rotation about the vertical
// through its oldest state and a shift, so that the oldest state has position p_m and yaw
// yaw_rad again. Velocities turn with the window; biases do not change. A window whose factors see
// only relative motion and gravity does not observe these four degrees of freedom (its gauge);
// VINS-Mono re-anchors its window in the same way after each solve (FusedConfig::hold_gauge).
template <class Window>
void restoreOldestPositionAndYaw(Window& window, const Eigen::Vector3d& p_m, double yaw_rad) {
  const StateBlocks& oldest = *window.front();
  const Eigen::Vector3d p_now(oldest.pose[0], oldest.pose[1], oldest.pose[2]);
  const Eigen::Quaterniond qz(Eigen::AngleAxisd(yaw_rad - yawOf(oldest), Eigen::Vector3d::UnitZ()));
  const Eigen::Matrix3d Rz = qz.toRotationMatrix();
  for (auto& x : window) {
    Eigen::Map<Eigen::Vector3d> p(x->pose), v(x->sb);
    p = Rz * (p - p_now) + p_m;
    v = Rz * v;
    const Eigen::Quaterniond q = (qz * Eigen::Quaterniond(x->pose[6], x->pose[3], x->pose[4], x->pose[5])).normalized();
    x->pose[3] = q.x(), x->pose[4] = q.y(), x->pose[5] = q.z(), x->pose[6] = q.w();
  }
}

// The start's prior on a state: at its values, with the sigmas (rotation in the world frame,
// left perturbation: roll and pitch about world x and y, yaw about z).
inline StatePrior startPrior(const StateBlocks& x, const StateSigmas& s) {
  StatePrior sp;
  std::copy(x.pose, x.pose + 7, sp.pose0);
  std::copy(x.sb, x.sb + 9, sp.sb0);
  Vector15d sig;
  sig << s.position_m, s.position_m, s.position_m, s.roll_pitch_rad, s.roll_pitch_rad, s.yaw_rad, s.velocity_m_s,
      s.velocity_m_s, s.velocity_m_s, s.accel_bias_m_s2, s.accel_bias_m_s2, s.accel_bias_m_s2, s.gyro_bias_rad_s,
      s.gyro_bias_rad_s, s.gyro_bias_rad_s;
  sp.J0 = sig.cwiseInverse().asDiagonal();
  sp.r0.setZero();
  return sp;
}

}  // namespace metroloc::odometry
