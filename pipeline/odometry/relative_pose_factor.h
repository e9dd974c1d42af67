#pragma once
// The relative-pose factor of the IMU odometry (equation 3's e_LIO and e_VIO): the motion between
// two states' poses [p(3), q(4: x y z w)] = T_world_imu against a measured T_i_j = T_world_i^-1 T_world_j,
//   e = [R_i^T (p_j - p_i) - p_ij  (metres, in frame i),  2 vec(q_ij^-1 q_i^-1 q_j)  (radians, in frame j)],
// whitened with a 6x6 square-root information in the same order. Include only where Ceres is needed.
#include <ceres/ceres.h>

#include <Eigen/Geometry>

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

  static ceres::CostFunction* Create(const Eigen::Isometry3d& T_i_j, const Eigen::Matrix<double, 6, 6>& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePoseFactor, 6, 7, 7>(new RelativePoseFactor(T_i_j, sqrt_information));
  }

 private:
  Eigen::Vector3d p_ij_;
  Eigen::Quaterniond q_ij_;
  Eigen::Matrix<double, 6, 6> S_;
};

}  // namespace metroloc::odometry
