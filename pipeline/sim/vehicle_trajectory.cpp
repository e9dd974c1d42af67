#include "sim/vehicle_trajectory.h"

#include <cmath>

#include "geometry/so3.h"
#include "sim/random.h"

namespace metroloc::sim {

using geometry::expSO3;
using geometry::hat;
using geometry::rightJacobianSO3;

VehicleTrajectory::VehicleTrajectory(const LineGeometry& line, const MotionProfile& motion, const VehicleSpec& spec)
    : line_(line), motion_(motion), spec_(spec) {
  const auto& vs = spec_.vibration;
  const double rms[5] = {vs.lateral_accel_mps2, vs.vertical_accel_mps2, vs.roll_rate_rad_s, vs.pitch_rate_rad_s,
                         vs.yaw_rate_rad_s};
  const int order[5] = {2, 2, 1, 1, 1};  // accelerations: amplitude a / w^2; rates: amplitude r / w
  for (int k = 0; k < 5; ++k) {
    const CounterRng rng(spec_.seed, 0x7a11 + k);
    const int n = std::max(1, vs.components);
    for (int i = 0; i < n; ++i) {
      const double f = vs.min_frequency_hz * std::pow(vs.max_frequency_hz / vs.min_frequency_hz, rng.uniform(2 * i));
      // Equal variance per component; total RMS as specified (n sinusoids of amplitude a: variance n a^2 / 2).
      const double w = 2 * M_PI * f;
      waves_[k].push_back({rms[k] * std::sqrt(2.0 / n) / std::pow(w, order[k]), w, 2 * M_PI * rng.uniform(2 * i + 1)});
    }
  }
}

void VehicleTrajectory::waveSum(const std::vector<Wave>& ws, double t, double& v, double& dv, double& d2v) {
  v = dv = d2v = 0;
  for (const auto& w : ws) {
    const double a = w.omega * t + w.phase;
    v += w.amplitude * std::sin(a);
    dv += w.amplitude * w.omega * std::cos(a);
    d2v -= w.amplitude * w.omega * w.omega * std::sin(a);
  }
}

BodyState VehicleTrajectory::at(double t) const {
  const MotionState m = motion_.at(t);
  const TrackKinematics k = line_.kinematicsAt(m.s_m);
  const double sd = m.v_mps, sdd = m.a_mps2;

  // Vibration, scaled by speed: c(t) = v / v_ref, so x(t) = c(t) q(t).
  const double vref = spec_.vibration.reference_speed_mps;
  const double c = sd / vref, dc = sdd / vref, d2c = m.jerk_mps3 / vref;
  double q[5], dq[5], d2q[5];
  for (int i = 0; i < 5; ++i) waveSum(waves_[i], t, q[i], dq[i], d2q[i]);
  auto scaled = [&](int i, double& x, double& dx, double& d2x) {
    x = c * q[i];
    dx = dc * q[i] + c * dq[i];
    d2x = d2c * q[i] + 2 * dc * dq[i] + c * d2q[i];
  };
  Eigen::Vector3d dp, ddp, d2dp, eps, deps, d2eps;
  dp.x() = ddp.x() = d2dp.x() = 0;
  scaled(0, dp.y(), ddp.y(), d2dp.y());
  scaled(1, dp.z(), ddp.z(), d2dp.z());
  scaled(2, eps.x(), deps.x(), d2eps.x());
  scaled(3, eps.y(), deps.y(), d2eps.y());
  scaled(4, eps.z(), deps.z(), d2eps.z());

  // Position of the IMU: p = p_track(s) + R_track(s) x, with x = mount + vibration offset.
  const Eigen::Matrix3d& R = k.frame.R_world_track;
  const Eigen::Vector3d x = spec_.imu_in_track_m + dp;
  const Eigen::Matrix3d W = hat(k.w), dW = hat(k.dw_ds);
  BodyState b;
  b.t_s = t;
  b.chainage_m = m.s_m;
  b.speed_mps = sd;
  b.p_world_imu = k.frame.p_world_track + R * x;
  b.v_world = k.dp_ds * sd + R * (W * x * sd + ddp);
  b.a_world = k.d2p_ds2 * sd * sd + k.dp_ds * sdd +
              R * (W * W * x * sd * sd + dW * x * sd * sd + W * x * sdd + 2.0 * W * ddp * sd + d2dp);

  // Orientation: R_body = R_track Exp(eps); body rate = Exp(eps)^T w sd + Jr(eps) deps.
  const Eigen::Matrix3d E = expSO3(eps);
  b.R_world_imu = R * E;
  b.omega_imu = E.transpose() * (k.w * sd) + rightJacobianSO3(eps) * deps;
  return b;
}

}  // namespace metroloc::sim
