#pragma once
// The relative-pose factor of the IMU odometry (equation 3's e_LIO and e_VIO): the motion between
// two states' poses [p(3), q(4: x y z w)] = T_world_imu against a measured T_i_j = T_world_i^-1 T_world_j,
//   e = [R_i^T (p_j - p_i) - p_ij  (metres, in frame i),  2 vec(q_ij^-1 q_i^-1 q_j)  (radians, in frame j)],
// whitened with a 6x6 square-root information in the same order. Include only where Ceres is needed.
// RelativePoseCost is the same residual with analytic Jacobians (the fused mode's window has about
// 55 of them a solve); RelativePoseFactor, the autodiff functor, is kept as its reference (tests).
#include <ceres/ceres.h>

#include <Eigen/Geometry>

#include "geometry/so3.h"

namespace metroloc::odometry {

class RelativePoseFactor {
 public:
  RelativePoseFactor(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& sqrt_information)
      : p_ij_(T_i_j.translation()), q_ij_(Eigen::Quaterniond(T_i_j.linear()).normalized()), S_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const V3> p_i(pose_i), p_j(pose_j);
    const Eigen::Map<const Eigen::Quaternion<T>> q_i(pose_i + 3), q_j(pose_j + 3);
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = q_i.conjugate() * (p_j - p_i) - p_ij_.cast<T>();
    Eigen::Quaternion<T> dq = q_ij_.cast<T>().conjugate() * q_i.conjugate() * q_j;
    if (dq.w() < T(0)) dq.coeffs() = -dq.coeffs();
    e.template tail<3>() = T(2.0) * dq.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> out(r);
    out = S_.cast<T>() * e;
    return true;
  }

  static ceres::CostFunction* CreateAutoDiff(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePoseFactor, 6, 7, 7>(new RelativePoseFactor(T_i_j, sqrt_information));
  }

 private:
  Eigen::Vector3d p_ij_;
  Eigen::Quaterniond q_ij_;
  Eigen::Matrix<double, 6, 6> S_;
};

// The residual of RelativePoseFactor with analytic Jacobians. They are derived for a rotation
// vector phi perturbing a pose on the left (world frame: R <- Exp(phi) R):
//   d e_p / d p_i = -R_i^T, d e_p / d p_j = R_i^T, d e_p / d phi_i = R_i^T [p_j - p_i]x,
//   d e_r / d phi_j = (w I - [v]x) R_A = -d e_r / d phi_i, with (w, v) = q_ij^-1 q_i^-1 q_j (sign as
//   in the residual) and R_A the rotation of q_ij^-1 q_i^-1,
// and lifted to the quaternion's four coefficients as J_q = 2 J_phi P^T, with P = [w I - [v]x; -v^T]
// (x, y, z, w rows; orthonormal columns) the Jacobian of Ceres's EigenQuaternionManifold at the
// pose's quaternion (tangent phi / 2): J_q P is then Ceres's tangent Jacobian, and J_q (P / 2)
// (poseTangentJacobian, state_prior.h) the rotation-vector one, as with the autodiff Jacobian.
class RelativePoseCost final : public ceres::SizedCostFunction<6, 7, 7> {
 public:
  RelativePoseCost(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& sqrt_information)
      : p_ij_(T_i_j.translation()), q_ij_(Eigen::Quaterniond(T_i_j.linear()).normalized()), S_(sqrt_information) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    using Eigen::Matrix3d;
    using Eigen::Vector3d;
    const Eigen::Map<const Vector3d> p_i(parameters[0]), p_j(parameters[1]);
    const Eigen::Map<const Eigen::Quaterniond> q_i(parameters[0] + 3), q_j(parameters[1] + 3);
    const Matrix3d Rt_i = q_i.toRotationMatrix().transpose();
    const Vector3d d = p_j - p_i;
    const Eigen::Quaterniond A = q_ij_.conjugate() * q_i.conjugate();
    Eigen::Quaterniond r = A * q_j;
    if (r.w() < 0.0) r.coeffs() = -r.coeffs();
    Eigen::Matrix<double, 6, 1> e;
    e.head<3>() = Rt_i * d - p_ij_;
    e.tail<3>() = 2.0 * r.vec();
    Eigen::Map<Eigen::Matrix<double, 6, 1>> out(residuals);
    out = S_ * e;
    if (!jacobians) return true;
    const Matrix3d Dr = (r.w() * Matrix3d::Identity() - geometry::hat(r.vec())) * A.toRotationMatrix();  // d e_r / d phi_j
    using RowJ = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;
    for (int b = 0; b < 2; ++b) {
      if (!jacobians[b]) continue;
      Eigen::Matrix<double, 6, 3> Jp = Eigen::Matrix<double, 6, 3>::Zero(), Jphi = Eigen::Matrix<double, 6, 3>::Zero();
      if (b == 0) {
        Jp.topRows<3>() = -Rt_i;
        Jphi.topRows<3>() = Rt_i * geometry::hat(d);
        Jphi.bottomRows<3>() = -Dr;
      } else {
        Jp.topRows<3>() = Rt_i;
        Jphi.bottomRows<3>() = Dr;
      }
      const Eigen::Matrix<double, 4, 3> P = geometry::quaternionPlusJacobian(parameters[b] + 3);
      Eigen::Map<RowJ> J(jacobians[b]);
      J.leftCols<3>() = S_ * Jp;
      J.rightCols<4>() = S_ * (2.0 * Jphi * P.transpose());
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& sqrt_information) {
    return new RelativePoseCost(T_i_j, sqrt_information);
  }

 private:
  Eigen::Vector3d p_ij_;
  Eigen::Quaterniond q_ij_;
  Eigen::Matrix<double, 6, 6> S_;
};

}  // namespace metroloc::odometry
