#pragma once
// The VIO's line factors (the paper's e^{VIO li->li} of equation 9, after PL-VINS's
// lineProjectionFactor) and the manifold of the orthonormal line parameters (line_landmark.h), as
// Ceres autodiff functors. Include only where the costs are built (vio_costs.cpp); elsewhere use
// the factory functions of vio_costs.h.
//
// A line feature is anchored in the camera frame of the first window frame that saw it (as the
// point features), its parameter block the orthonormal representation there. Seen in frame j as
// a segment with endpoints s_j, e_j (undistorted normalised coordinates), its residual is the
// distance of the two endpoints to the projected line,
//   n_j = moment of the line moved from camera a to camera j (T_cam_imu T_imu_world(j)
//         T_world_imu(a) T_imu_cam, applied to Plücker coordinates),
//   r = [dist(s_j, n_j), dist(e_j, n_j)] * f / sigma_px,
// whitened with the pixel sigma at focal length f as the point residual; in the anchor frame
// itself (AnchorLineFactor) the transform is the identity and the poses do not enter.
#include <ceres/autodiff_manifold.h>
#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "odometry/line_landmark.h"

namespace metroloc::odometry {

// [q, phi] + [dtheta, dphi] = [q Exp(dtheta), phi + dphi]; y - x = [Log(q_x^-1 q_y), phi_y - phi_x].
struct LineOrthonormalPlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    T dq[4];  // w x y z
    ceres::AngleAxisToQuaternion(delta, dq);
    const Eigen::Map<const Eigen::Quaternion<T>> q(x);
    Eigen::Map<Eigen::Quaternion<T>> out(x_plus_delta);
    out = q * Eigen::Quaternion<T>(dq[0], dq[1], dq[2], dq[3]);
    x_plus_delta[4] = x[4] + delta[3];
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qy(y), qx(x);
    const Eigen::Quaternion<T> dq = qx.conjugate() * qy;
    const T wxyz[4] = {dq.w(), dq.x(), dq.y(), dq.z()};
    ceres::QuaternionToAngleAxis(wxyz, y_minus_x);  // the shorter rotation whatever dq's sign
    y_minus_x[3] = y[4] - x[4];
    return true;
  }
};

inline ceres::Manifold* makeLineManifoldRaw() {
  return new ceres::AutoDiffManifold<LineOrthonormalPlus, kLineParameters, kLineTangent>;
}

class LineReprojectionFactor {
 public:
  LineReprojectionFactor(const Eigen::Vector2d& start_j, const Eigen::Vector2d& end_j,
                         const Eigen::Isometry3d& T_imu_camera, double sqrt_information)
      : s_(start_j), e_(end_j), R_ic_(T_imu_camera.linear()), t_ic_(T_imu_camera.translation()),
        w_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_j, const T* line, T* out) const {
    using M3 = Eigen::Matrix<T, 3, 3>;
    const Eigen::Map<const Vec3<T>> p_a(pose_a), p_j(pose_j);
    const Eigen::Map<const Eigen::Quaternion<T>> q_a(pose_a + 3), q_j(pose_j + 3);
    Vec3<T> n, d, n1, d1, n2, d2, n3, d3;
    plueckerOfLine(line, n, d);
    const M3 R_ic = R_ic_.cast<T>();
    const Vec3<T> t_ic = t_ic_.cast<T>();
    // camera a -> imu a -> imu j (relative pose first: no large world coordinates) -> camera j.
    transformPluecker<T>(R_ic, t_ic, n, d, n1, d1);
    const Eigen::Quaternion<T> q_ja = q_j.conjugate() * q_a;
    const Vec3<T> t_ja = q_j.conjugate() * (p_a - p_j);
    transformPluecker<T>(q_ja.toRotationMatrix(), t_ja, n1, d1, n2, d2);
    const M3 R_ci = R_ic.transpose();
    transformPluecker<T>(R_ci, Vec3<T>(-(R_ci * t_ic)), n2, d2, n3, d3);
    out[0] = T(w_) * imageLineDistance(n3, s_);
    out[1] = T(w_) * imageLineDistance(n3, e_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& start_j, const Eigen::Vector2d& end_j,
                                     const Eigen::Isometry3d& T_imu_camera, double sqrt_information) {
    return new ceres::AutoDiffCostFunction<LineReprojectionFactor, 2, 7, 7, kLineParameters>(
        new LineReprojectionFactor(start_j, end_j, T_imu_camera, sqrt_information));
  }

 private:
  Eigen::Vector2d s_, e_;
  Eigen::Matrix3d R_ic_;
  Eigen::Vector3d t_ic_;
  double w_;
};

class AnchorLineFactor {
 public:
  AnchorLineFactor(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a, double sqrt_information)
      : s_(start_a), e_(end_a), w_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* line, T* out) const {
    Vec3<T> n, d;
    plueckerOfLine(line, n, d);
    out[0] = T(w_) * imageLineDistance(n, s_);
    out[1] = T(w_) * imageLineDistance(n, e_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a,
                                     double sqrt_information) {
    return new ceres::AutoDiffCostFunction<AnchorLineFactor, 2, kLineParameters>(
        new AnchorLineFactor(start_a, end_a, sqrt_information));
  }

 private:
  Eigen::Vector2d s_, e_;
  double w_;
};

// A LiDAR depth prior on a line anchored with one: the inverse depths at which the anchor's two
// endpoint rays meet the line, against the LiDAR's (as InverseDepthPriorFactor for the points;
// sqrt information per endpoint, 1 / sigma of the inverse depth).
class LineDepthPriorFactor {
 public:
  LineDepthPriorFactor(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a, const Eigen::Vector2d& inverse_depth,
                       const Eigen::Vector2d& sqrt_information)
      : s_(start_a), e_(end_a), lambda_(inverse_depth), w_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* line, T* out) const {
    Vec3<T> n, d;
    plueckerOfLine(line, n, d);
    out[0] = T(w_[0]) * (inverseDepthOnLine(n, d, s_) - T(lambda_[0]));
    out[1] = T(w_[1]) * (inverseDepthOnLine(n, d, e_) - T(lambda_[1]));
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a,
                                     const Eigen::Vector2d& inverse_depth, const Eigen::Vector2d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<LineDepthPriorFactor, 2, kLineParameters>(
        new LineDepthPriorFactor(start_a, end_a, inverse_depth, sqrt_information));
  }

 private:
  Eigen::Vector2d s_, e_, lambda_, w_;
};

}  // namespace metroloc::odometry
