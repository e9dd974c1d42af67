#pragma once
// The IMU preintegration residual of the paper's equation (2) as a Ceres cost (a small value type,
// autodiff). Parameter blocks: pose_i [p(3), q(4: x y z w, Eigen order)], speed_bias_i [v(3),
// ba(3), bg(3)], pose_j, speed_bias_j. Residual (15): position, velocity, rotation, accelerometer
// and gyroscope bias change, whitened by the square-root information of the preintegration and
// the bias random walks. Include only where Ceres is needed (estimators, tests).
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "imu/imu_preintegrator.h"

namespace metroloc::imu {

class ImuFactor {
 public:
  // `pre` must outlive the cost function. g_world: gravity, e.g. (0, 0, -9.80665).
  ImuFactor(const ImuPreintegrator* pre, const Eigen::Vector3d& g_world) : pre_(pre), g_(g_world) {
    Eigen::Matrix<double, 15, 15> cov = Eigen::Matrix<double, 15, 15>::Zero();
    const auto& c = pre->covariance();  // [theta, v, p]
    const int from[3] = {6, 3, 0};      // residual order [p, v, theta] <- covariance order
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) cov.block<3, 3>(3 * a, 3 * b) = c.block<3, 3>(from[a], from[b]);
    const double T = std::max(pre->dt_s(), 1e-6);
    const auto& n = pre->noise();
    cov.block<3, 3>(9, 9) = Eigen::Matrix3d::Identity() * n.accel_bias_random_walk_m_s3_sqrt_hz *
                            n.accel_bias_random_walk_m_s3_sqrt_hz * T;
    cov.block<3, 3>(12, 12) = Eigen::Matrix3d::Identity() * n.gyro_bias_random_walk_rad_s2_sqrt_hz *
                              n.gyro_bias_random_walk_rad_s2_sqrt_hz * T;
    cov += Eigen::Matrix<double, 15, 15>::Identity() * 1e-18;  // keeps the Cholesky defined for tiny dt
    sqrtInfo_ = Eigen::LLT<Eigen::Matrix<double, 15, 15>>(cov.inverse()).matrixL().transpose();
  }

  template <typename T>
  bool operator()(const T* pose_i, const T* sb_i, const T* pose_j, const T* sb_j, T* out) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using Q = Eigen::Quaternion<T>;
    const Eigen::Map<const V3> pi(pose_i), pj(pose_j), vi(sb_i), vj(sb_j), bai(sb_i + 3), bgi(sb_i + 6),
        baj(sb_j + 3), bgj(sb_j + 6);
    const Eigen::Map<const Q> qi(pose_i + 3), qj(pose_j + 3);
    const V3 dba = bai - pre_->accelBias().cast<T>(), dbg = bgi - pre_->gyroBias().cast<T>();

    // First-order bias correction of the preintegrated motion.
    const V3 corr = pre_->dR_dbg().cast<T>() * dbg;
    T cq[4];
    const T aa[3] = {corr.x(), corr.y(), corr.z()};
    ceres::AngleAxisToQuaternion(aa, cq);  // w x y z
    const Q gamma = Q(pre_->deltaR().cast<T>()) * Q(cq[0], cq[1], cq[2], cq[3]);
    const V3 beta = pre_->deltaV().cast<T>() + pre_->dV_dba().cast<T>() * dba + pre_->dV_dbg().cast<T>() * dbg;
    const V3 alpha = pre_->deltaP().cast<T>() + pre_->dP_dba().cast<T>() * dba + pre_->dP_dbg().cast<T>() * dbg;

    const T dt = T(pre_->dt_s());
    const V3 g = g_.cast<T>();
    const Eigen::Matrix<T, 3, 3> RiT = qi.toRotationMatrix().transpose();
    Eigen::Matrix<T, 15, 1> r;
    r.template segment<3>(0) = RiT * (pj - pi - vi * dt - T(0.5) * g * dt * dt) - alpha;
    r.template segment<3>(3) = RiT * (vj - vi - g * dt) - beta;
    const Q dq = gamma.conjugate() * qi.conjugate() * qj;
    V3 dtheta = T(2.0) * dq.vec();
    if (dq.w() < T(0)) dtheta = -dtheta;  // the shorter way round
    r.template segment<3>(6) = dtheta;
    r.template segment<3>(9) = baj - bai;
    r.template segment<3>(12) = bgj - bgi;
    Eigen::Map<Eigen::Matrix<T, 15, 1>> whitened(out);
    whitened = sqrtInfo_.cast<T>() * r;
    return true;
  }

  static ceres::CostFunction* Create(const ImuPreintegrator* pre, const Eigen::Vector3d& g_world) {
    return new ceres::AutoDiffCostFunction<ImuFactor, 15, 7, 9, 7, 9>(new ImuFactor(pre, g_world));
  }

  const Eigen::Matrix<double, 15, 15>& sqrtInformation() const { return sqrtInfo_; }

 private:
  const ImuPreintegrator* pre_;
  Eigen::Vector3d g_;
  Eigen::Matrix<double, 15, 15> sqrtInfo_;
};

// The manifold of a pose block [p, q(x y z w)].
inline ceres::Manifold* makePoseManifold() {
  return new ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::EigenQuaternionManifold>{};
}

}  // namespace metroloc::imu
