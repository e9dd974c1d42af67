#include "odometry/standstill_detector.h"

#include <algorithm>
#include <cmath>

namespace metroloc::odometry {

StandstillDetector::StandstillDetector(const StandstillConfig& config, const imu::ImuNoise& noise)
    : config_(config), noise_(noise) {}

StandstillDetector::ImuQuietness StandstillDetector::imuQuietness(const std::vector<imu::ImuMeasurement>& imu,
                                                                  double t0_s, double t1_s) const {
  ImuQuietness q;
  auto first = std::lower_bound(imu.begin(), imu.end(), t0_s,
                                [](const imu::ImuMeasurement& m, double t) { return m.t_s < t; });
  auto last = std::upper_bound(first, imu.end(), t1_s, [](double t, const imu::ImuMeasurement& m) { return t < m.t_s; });
  const long n = last - first;
  if (n < std::max(2, config_.min_imu_samples)) return q;
  // Sample period from the readings (the densities are per sqrt(Hz): a sample's variance is
  // density^2 times the rate).
  const double dt = ((last - 1)->t_s - first->t_s) / double(n - 1);
  if (!(dt > 0)) return q;
  Eigen::Vector3d ma = Eigen::Vector3d::Zero(), mg = Eigen::Vector3d::Zero();
  for (auto it = first; it != last; ++it) ma += it->accel_m_s2, mg += it->gyro_rad_s;
  ma /= double(n), mg /= double(n);
  double va = 0.0, vg = 0.0;
  for (auto it = first; it != last; ++it) va += (it->accel_m_s2 - ma).squaredNorm(), vg += (it->gyro_rad_s - mg).squaredNorm();
  const double dof = 3.0 * double(n - 1);
  const double sa2 = noise_.accel_noise_m_s2_sqrt_hz * noise_.accel_noise_m_s2_sqrt_hz / dt;
  const double sg2 = noise_.gyro_noise_rad_s_sqrt_hz * noise_.gyro_noise_rad_s_sqrt_hz / dt;
  q.accel_ratio = va / dof / sa2;
  q.gyro_ratio = vg / dof / sg2;
  return q;
}

bool StandstillDetector::stillOver(const std::vector<WheelSample>& wheel, const std::vector<imu::ImuMeasurement>& imu,
                                   double t0_s, double t1_s) const {
  if (!(t1_s > t0_s)) return false;
  auto first = std::lower_bound(wheel.begin(), wheel.end(), t0_s, [](const WheelSample& w, double t) { return w.t_s < t; });
  int count = 0;
  for (auto it = first; it != wheel.end() && it->t_s <= t1_s; ++it, ++count)
    if (!(std::abs(it->speed_m_s) <= config_.wheel_speed_m_s)) return false;
  if (count < config_.min_wheel_samples) return false;
  const ImuQuietness q = imuQuietness(imu, t0_s, t1_s);
  return q.accel_ratio >= 0 && q.accel_ratio <= config_.imu_variance_ratio && q.gyro_ratio <= config_.imu_variance_ratio;
}

}  // namespace metroloc::odometry
