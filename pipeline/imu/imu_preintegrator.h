#pragma once
// IMU preintegration on the manifold (Forster, Carlone, Dellaert, Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017), with midpoint integration
// of consecutive samples (as VINS-Mono). Gives the relative motion (dR, dv, dp) between two
// times in the frame of the first, its 9x9 covariance and its Jacobians with respect to the
// biases, for the first-order bias correction of the residual (the paper's equation 2).
#include <vector>

#include <Eigen/Core>

#include "imu/imu_types.h"

namespace metroloc::imu {

class ImuPreintegrator {
 public:
  // Biases are held fixed during integration (the linearisation point).
  ImuPreintegrator(const Eigen::Vector3d& accel_bias, const Eigen::Vector3d& gyro_bias, const ImuNoise& noise);

  // Adds the interval from the previous measurement (or the first one) to `m`.
  void integrate(const ImuMeasurement& m);
  // Integrates again from the stored measurements with new linearisation biases.
  void repropagate(const Eigen::Vector3d& accel_bias, const Eigen::Vector3d& gyro_bias);

  double dt_s() const { return dt_; }
  const Eigen::Matrix3d& deltaR() const { return dR_; }
  const Eigen::Vector3d& deltaV() const { return dV_; }
  const Eigen::Vector3d& deltaP() const { return dP_; }
  // Covariance of [dtheta, dv, dp] (right perturbation of dR).
  const Eigen::Matrix<double, 9, 9>& covariance() const { return cov_; }
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dV_dba() const { return dV_dba_; }
  const Eigen::Matrix3d& dV_dbg() const { return dV_dbg_; }
  const Eigen::Matrix3d& dP_dba() const { return dP_dba_; }
  const Eigen::Matrix3d& dP_dbg() const { return dP_dbg_; }
  const Eigen::Vector3d& accelBias() const { return ba_; }
  const Eigen::Vector3d& gyroBias() const { return bg_; }
  const ImuNoise& noise() const { return noise_; }

  // The motion with first-order corrections for other biases.
  Eigen::Matrix3d correctedDeltaR(const Eigen::Vector3d& gyro_bias) const;
  Eigen::Vector3d correctedDeltaV(const Eigen::Vector3d& accel_bias, const Eigen::Vector3d& gyro_bias) const;
  Eigen::Vector3d correctedDeltaP(const Eigen::Vector3d& accel_bias, const Eigen::Vector3d& gyro_bias) const;

  // Predicts the state at the end from the state at the start (gravity g_world, e.g. (0, 0, -9.81)).
  void predict(const Eigen::Matrix3d& R_i, const Eigen::Vector3d& p_i, const Eigen::Vector3d& v_i,
               const Eigen::Vector3d& g_world, Eigen::Matrix3d& R_j, Eigen::Vector3d& p_j, Eigen::Vector3d& v_j) const;

 private:
  void reset();
  void step(const ImuMeasurement& a, const ImuMeasurement& b);

  Eigen::Vector3d ba_, bg_;
  ImuNoise noise_;
  std::vector<ImuMeasurement> measurements_;
  double dt_ = 0;
  Eigen::Matrix3d dR_;
  Eigen::Vector3d dV_, dP_;
  Eigen::Matrix<double, 9, 9> cov_;
  Eigen::Matrix3d dR_dbg_, dV_dba_, dV_dbg_, dP_dba_, dP_dbg_;
};

}  // namespace metroloc::imu
