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

#include "geometry/so3.h"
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

// The same residual with analytic Jacobians (the estimators' windows and the refinement evaluate
// thousands a second; autodiff with Jets of 32 was a large share of the fused mode's IMU odometry
// update: 30 % of it, docs/BENCHMARKS.md). ImuFactor stays its reference (tests/imu); the
// estimators and the refinement use this one (makeImuCost). Derived for a rotation vector phi perturbing
// a pose on the left (R <- Exp(phi) R), with d_p = p_j - p_i - v_i dt - g dt^2 / 2, d_v = v_j - v_i
// - g dt, r = gamma^-1 q_i^-1 q_j = A q_j (sign as in the residual), c = dR_dbg dbg:
//   r_p: -R_i^T (p_i), R_i^T [d_p]x (phi_i), R_i^T (p_j), -R_i^T dt (v_i), -dP_dba, -dP_dbg;
//   r_v: R_i^T [d_v]x (phi_i), -R_i^T (v_i), R_i^T (v_j), -dV_dba, -dV_dbg;
//   r_theta: -(w I - [v]x) R_A (phi_i), (w I - [v]x) R_A (phi_j),
//            -(w I - [v]x) Exp(c)^T J_r(-c) dR_dbg (bg_i);
//   r_ba, r_bg: -I (i), I (j);
// each quaternion's four columns are 2 J_phi P^T, P = geometry::quaternionPlusJacobian (Ceres's
// EigenQuaternionManifold's) there (as for odometry::RelativePoseCost).
class ImuCost final : public ceres::SizedCostFunction<15, 7, 9, 7, 9> {
 public:
  ImuCost(const ImuPreintegrator* pre, const Eigen::Vector3d& g_world) : factor_(pre, g_world), pre_(pre), g_(g_world) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    using Eigen::Matrix3d;
    using Eigen::Vector3d;
    const double *pose_i = parameters[0], *sb_i = parameters[1], *pose_j = parameters[2], *sb_j = parameters[3];
    if (!factor_(pose_i, sb_i, pose_j, sb_j, residuals)) return false;
    if (!jacobians) return true;
    const Eigen::Map<const Vector3d> pi(pose_i), pj(pose_j), vi(sb_i), vj(sb_j), bgi(sb_i + 6);
    const Eigen::Map<const Eigen::Quaterniond> qi(pose_i + 3), qj(pose_j + 3);
    const double dt = pre_->dt_s();
    const Vector3d c = pre_->dR_dbg() * (bgi - pre_->gyroBias());
    const Eigen::Quaterniond expc(Eigen::AngleAxisd(c.norm(), c.norm() > 0 ? Vector3d(c / c.norm()) : Vector3d::UnitX()));
    const Eigen::Quaterniond gamma = Eigen::Quaterniond(pre_->deltaR()) * expc;
    const Eigen::Quaterniond A = gamma.conjugate() * qi.conjugate();
    Eigen::Quaterniond r = A * qj;
    if (r.w() < 0.0) r.coeffs() = -r.coeffs();
    const Matrix3d RiT = qi.toRotationMatrix().transpose();
    const Vector3d d_p = pj - pi - vi * dt - 0.5 * g_ * dt * dt, d_v = vj - vi - g_ * dt;
    const Matrix3d W = r.w() * Matrix3d::Identity() - geometry::hat(r.vec());
    const Matrix3d D = W * A.toRotationMatrix();
    const auto& sqrtInfo = factor_.sqrtInformation();
    // A pose block's Jacobian from its position and rotation-vector parts.
    auto poseBlock = [&](int b, const Eigen::Matrix<double, 15, 3>& Jp, const Eigen::Matrix<double, 15, 3>& Jphi) {
      const Eigen::Matrix<double, 4, 3> P = geometry::quaternionPlusJacobian(parameters[b] + 3);
      Eigen::Map<Eigen::Matrix<double, 15, 7, Eigen::RowMajor>> J(jacobians[b]);
      J.leftCols<3>() = sqrtInfo * Jp;
      J.rightCols<4>() = sqrtInfo * (2.0 * Jphi * P.transpose());
    };
    if (jacobians[0]) {
      Eigen::Matrix<double, 15, 3> Jp = Eigen::Matrix<double, 15, 3>::Zero(), Jphi = Eigen::Matrix<double, 15, 3>::Zero();
      Jp.block<3, 3>(0, 0) = -RiT;
      Jphi.block<3, 3>(0, 0) = RiT * geometry::hat(d_p);
      Jphi.block<3, 3>(3, 0) = RiT * geometry::hat(d_v);
      Jphi.block<3, 3>(6, 0) = -D;
      poseBlock(0, Jp, Jphi);
    }
    if (jacobians[2]) {
      Eigen::Matrix<double, 15, 3> Jp = Eigen::Matrix<double, 15, 3>::Zero(), Jphi = Eigen::Matrix<double, 15, 3>::Zero();
      Jp.block<3, 3>(0, 0) = RiT;
      Jphi.block<3, 3>(6, 0) = D;
      poseBlock(2, Jp, Jphi);
    }
    if (jacobians[1]) {
      Eigen::Matrix<double, 15, 9> J = Eigen::Matrix<double, 15, 9>::Zero();
      J.block<3, 3>(0, 0) = -RiT * dt;
      J.block<3, 3>(0, 3) = -pre_->dP_dba();
      J.block<3, 3>(0, 6) = -pre_->dP_dbg();
      J.block<3, 3>(3, 0) = -RiT;
      J.block<3, 3>(3, 3) = -pre_->dV_dba();
      J.block<3, 3>(3, 6) = -pre_->dV_dbg();
      J.block<3, 3>(6, 6) = -W * expc.toRotationMatrix().transpose() * geometry::rightJacobianSO3(-c) * pre_->dR_dbg();
      J.block<3, 3>(9, 3) = -Matrix3d::Identity();
      J.block<3, 3>(12, 6) = -Matrix3d::Identity();
      Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> out(jacobians[1]);
      out = sqrtInfo * J;
    }
    if (jacobians[3]) {
      Eigen::Matrix<double, 15, 9> J = Eigen::Matrix<double, 15, 9>::Zero();
      J.block<3, 3>(3, 0) = RiT;
      J.block<3, 3>(9, 3) = Matrix3d::Identity();
      J.block<3, 3>(12, 6) = Matrix3d::Identity();
      Eigen::Map<Eigen::Matrix<double, 15, 9, Eigen::RowMajor>> out(jacobians[3]);
      out = sqrtInfo * J;
    }
    return true;
  }

  static ceres::CostFunction* Create(const ImuPreintegrator* pre, const Eigen::Vector3d& g_world) { return new ImuCost(pre, g_world); }

 private:
  ImuFactor factor_;
  const ImuPreintegrator* pre_;
  Eigen::Vector3d g_;
};

// The manifold of a pose block [p, q(x y z w)].
inline ceres::Manifold* makePoseManifold() {
  return new ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::EigenQuaternionManifold>{};
}

}  // namespace metroloc::imu
