#include "imu/imu_propagator.h"

#include <algorithm>

#include "geometry/so3.h"

namespace metroloc::imu {

ImuPropagator::ImuPropagator(const NavState& start, const Eigen::Vector3d& ba, const Eigen::Vector3d& bg,
                             const Eigen::Vector3d& g)
    : ba_(ba), bg_(bg), g_(g) {
  states_.push_back(start);
}

NavState ImuPropagator::step(const NavState& s, const ImuMeasurement& m0, const ImuMeasurement& m1, double dt) const {
  // Readings at the end of the (possibly partial) step, linearly between m0 and m1.
  const double span = m1.t_s - m0.t_s;
  const double a = span > 0 ? std::clamp((s.t_s + dt - m0.t_s) / span, 0.0, 1.0) : 1.0;
  const double a0 = span > 0 ? std::clamp((s.t_s - m0.t_s) / span, 0.0, 1.0) : 0.0;
  const Eigen::Vector3d w0 = m0.gyro_rad_s + a0 * (m1.gyro_rad_s - m0.gyro_rad_s) - bg_;
  const Eigen::Vector3d w1 = m0.gyro_rad_s + a * (m1.gyro_rad_s - m0.gyro_rad_s) - bg_;
  const Eigen::Vector3d f0 = m0.accel_m_s2 + a0 * (m1.accel_m_s2 - m0.accel_m_s2) - ba_;
  const Eigen::Vector3d f1 = m0.accel_m_s2 + a * (m1.accel_m_s2 - m0.accel_m_s2) - ba_;
  NavState n;
  n.t_s = s.t_s + dt;
  n.R_world_imu = s.R_world_imu * geometry::expSO3(0.5 * (w0 + w1) * dt);
  const Eigen::Vector3d acc = 0.5 * (s.R_world_imu * f0 + n.R_world_imu * f1) + g_;
  n.p_world_imu = s.p_world_imu + s.v_world * dt + 0.5 * acc * dt * dt;
  n.v_world = s.v_world + acc * dt;
  return n;
}

void ImuPropagator::integrate(const ImuMeasurement& m) {
  if (!measurements_.empty() && m.t_s > measurements_.back().t_s) {
    const NavState& s = states_.back();
    states_.push_back(step(s, measurements_.back(), m, m.t_s - s.t_s));
  } else if (measurements_.empty() && m.t_s > states_.back().t_s) {
    // The start lies before the first measurement: hold its rates back to the start.
    states_.push_back(step(states_.back(), m, m, m.t_s - states_.back().t_s));
  } else if (!measurements_.empty()) {
    return;  // a repeated stamp adds nothing
  }
  measurements_.push_back(m);
}

NavState ImuPropagator::stateAt(double t) const {
  if (t <= states_.front().t_s || measurements_.empty()) return states_.front();
  // The last state at or before t, and the measurements around it.
  auto it = std::upper_bound(states_.begin(), states_.end(), t, [](double x, const NavState& s) { return x < s.t_s; });
  const std::size_t k = static_cast<std::size_t>(it - states_.begin()) - 1;
  const NavState& s = states_[k];
  if (t == s.t_s) return s;
  // states_[k] is at measurement k-1's time when the start precedes the first measurement.
  const std::size_t offset = states_.size() - measurements_.size();
  const std::size_t mi = k >= offset ? k - offset : 0;
  const ImuMeasurement& m0 = measurements_[std::min(mi, measurements_.size() - 1)];
  const ImuMeasurement& m1 = measurements_[std::min(mi + 1, measurements_.size() - 1)];
  return step(s, m0, m1, t - s.t_s);
}

}  // namespace metroloc::imu
