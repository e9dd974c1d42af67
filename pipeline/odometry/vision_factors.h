#pragma once
// The VIO's visual factors (the paper's e^{VIO po->po} of equation 9, after VINS-Mono's
// ProjectionFactor), as Ceres autodiff functors. Include only where the costs are built
// (vio_costs.cpp); elsewhere use the factory functions of vio_costs.h.
//
// A point feature is anchored in the first window frame that saw it, at undistorted normalised
// coordinates xy_i and inverse depth lambda (1 / camera z). Seen again in frame j at xy_j:
//   p_cam_i = [xy_i, 1] / lambda
//   p_cam_j = T_cam_imu T_imu_world(j) T_world_imu(i) T_imu_cam p_cam_i
//   r = (p_cam_j.xy / p_cam_j.z - xy_j) * f / sigma_px
// whitened with the pixel sigma at focal length f. The LiDAR depth, where associated at the anchor,
// is a prior on lambda with sigma_lambda = sigma_depth / depth^2.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace metroloc::odometry {

class ReprojectionFactor {
 public:
  ReprojectionFactor(const Eigen::Vector2d& xy_i, const Eigen::Vector2d& xy_j, const Eigen::Isometry3d& T_imu_camera,
                     double sqrt_information)
      : xy_i_(xy_i), xy_j_(xy_j), R_ic_(T_imu_camera.linear()), t_ic_(T_imu_camera.translation()),
        w_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_i, const T* pose_j, const T* inverse_depth, T* out) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const V3> p_i(pose_i), p_j(pose_j);
    const Eigen::Map<const Eigen::Quaternion<T>> q_i(pose_i + 3), q_j(pose_j + 3);
    const V3 c_i = V3(T(xy_i_.x()), T(xy_i_.y()), T(1.0)) / inverse_depth[0];
    const V3 b_i = R_ic_.cast<T>() * c_i + t_ic_.cast<T>();
    const V3 w = q_i * b_i + p_i;
    const V3 b_j = q_j.conjugate() * (w - p_j);
    const V3 c_j = R_ic_.transpose().cast<T>() * (b_j - t_ic_.cast<T>());
    out[0] = T(w_) * (c_j.x() / c_j.z() - T(xy_j_.x()));
    out[1] = T(w_) * (c_j.y() / c_j.z() - T(xy_j_.y()));
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& xy_i, const Eigen::Vector2d& xy_j,
                                     const Eigen::Isometry3d& T_imu_camera, double sqrt_information) {
    return new ceres::AutoDiffCostFunction<ReprojectionFactor, 2, 7, 7, 1>(
        new ReprojectionFactor(xy_i, xy_j, T_imu_camera, sqrt_information));
  }

 private:
  Eigen::Vector2d xy_i_, xy_j_;
  Eigen::Matrix3d R_ic_;
  Eigen::Vector3d t_ic_;
  double w_;
};

class InverseDepthPriorFactor {
 public:
  InverseDepthPriorFactor(double inverse_depth, double sqrt_information) : lambda_(inverse_depth), w_(sqrt_information) {}
  template <typename T>
  bool operator()(const T* inverse_depth, T* out) const {
    out[0] = T(w_) * (inverse_depth[0] - T(lambda_));
    return true;
  }
  static ceres::CostFunction* Create(double inverse_depth, double sqrt_information) {
    return new ceres::AutoDiffCostFunction<InverseDepthPriorFactor, 1, 1>(
        new InverseDepthPriorFactor(inverse_depth, sqrt_information));
  }

 private:
  double lambda_, w_;
};

}  // namespace metroloc::odometry
