#include "imu/imu_preintegrator.h"

#include "geometry/so3.h"

namespace metroloc::imu {

using geometry::expSO3;
using geometry::hat;
using geometry::rightJacobianSO3;

ImuPreintegrator::ImuPreintegrator(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg, const ImuNoise& noise)
    : ba_(ba), bg_(bg), noise_(noise) {
  reset();
}

void ImuPreintegrator::reset() {
  dt_ = 0;
  dR_.setIdentity();
  dV_.setZero();
  dP_.setZero();
  cov_.setZero();
  dR_dbg_.setZero();
  dV_dba_.setZero();
  dV_dbg_.setZero();
  dP_dba_.setZero();
  dP_dbg_.setZero();
}

void ImuPreintegrator::integrate(const ImuMeasurement& m) {
  if (!measurements_.empty()) step(measurements_.back(), m);
  measurements_.push_back(m);
}

void ImuPreintegrator::repropagate(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) {
  ba_ = ba;
  bg_ = bg;
  reset();
  for (std::size_t k = 1; k < measurements_.size(); ++k) step(measurements_[k - 1], measurements_[k]);
}

void ImuPreintegrator::step(const ImuMeasurement& m0, const ImuMeasurement& m1) {
  const double dt = m1.t_s - m0.t_s;
  if (dt <= 0) return;
  const Eigen::Vector3d w = 0.5 * (m0.gyro_rad_s + m1.gyro_rad_s) - bg_;
  const Eigen::Matrix3d dRk = expSO3(w * dt);
  const Eigen::Matrix3d Jr = rightJacobianSO3(w * dt);
  // Midpoint acceleration in the frame of the interval's start.
  const Eigen::Vector3d a0 = m0.accel_m_s2 - ba_, a1 = m1.accel_m_s2 - ba_;
  const Eigen::Vector3d aStart = dR_ * a0, aEnd = dR_ * dRk * a1;
  const Eigen::Vector3d aMean = 0.5 * (aStart + aEnd);
  const Eigen::Vector3d aBody = 0.5 * (a0 + dRk * a1);  // the same, in the frame at the step start
  const Eigen::Matrix3d Ahat = hat(aBody);

  // Covariance of [theta, v, p]: x' = A x + B n, n = [gyro noise, accel noise].
  Eigen::Matrix<double, 9, 9> A = Eigen::Matrix<double, 9, 9>::Identity();
  Eigen::Matrix<double, 9, 6> B = Eigen::Matrix<double, 9, 6>::Zero();
  A.block<3, 3>(0, 0) = dRk.transpose();
  A.block<3, 3>(3, 0) = -dR_ * Ahat * dt;
  A.block<3, 3>(6, 0) = -0.5 * dR_ * Ahat * dt * dt;
  A.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt;
  B.block<3, 3>(0, 0) = Jr * dt;
  B.block<3, 3>(3, 3) = dR_ * dt;
  B.block<3, 3>(6, 3) = 0.5 * dR_ * dt * dt;
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  const double sg = noise_.gyro_noise_rad_s_sqrt_hz, sa = noise_.accel_noise_m_s2_sqrt_hz;
  Q.block<3, 3>(0, 0) = Eigen::Matrix3d::Identity() * sg * sg / dt;  // discrete white noise
  Q.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() * sa * sa / dt;
  cov_ = A * cov_ * A.transpose() + B * Q * B.transpose();

  // Bias Jacobians (with the values before this step on the right-hand side).
  dP_dba_ += dV_dba_ * dt - 0.5 * dR_ * dt * dt;
  dP_dbg_ += dV_dbg_ * dt - 0.5 * dR_ * Ahat * dR_dbg_ * dt * dt;
  dV_dba_ -= dR_ * dt;
  dV_dbg_ -= dR_ * Ahat * dR_dbg_ * dt;
  dR_dbg_ = dRk.transpose() * dR_dbg_ - Jr * dt;

  dP_ += dV_ * dt + 0.5 * aMean * dt * dt;
  dV_ += aMean * dt;
  dR_ = dR_ * dRk;
  dt_ += dt;
}

Eigen::Matrix3d ImuPreintegrator::correctedDeltaR(const Eigen::Vector3d& bg) const {
  return dR_ * expSO3(dR_dbg_ * (bg - bg_));
}
Eigen::Vector3d ImuPreintegrator::correctedDeltaV(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const {
  return dV_ + dV_dba_ * (ba - ba_) + dV_dbg_ * (bg - bg_);
}
Eigen::Vector3d ImuPreintegrator::correctedDeltaP(const Eigen::Vector3d& ba, const Eigen::Vector3d& bg) const {
  return dP_ + dP_dba_ * (ba - ba_) + dP_dbg_ * (bg - bg_);
}

void ImuPreintegrator::predict(const Eigen::Matrix3d& Ri, const Eigen::Vector3d& pi, const Eigen::Vector3d& vi,
                               const Eigen::Vector3d& g, Eigen::Matrix3d& Rj, Eigen::Vector3d& pj,
                               Eigen::Vector3d& vj) const {
  Rj = Ri * dR_;
  vj = vi + g * dt_ + Ri * dV_;
  pj = pi + vi * dt_ + 0.5 * g * dt_ * dt_ + Ri * dP_;
}

}  // namespace metroloc::imu
