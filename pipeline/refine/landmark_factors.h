#pragma once
// The refinement's own residuals as Ceres costs (small value types, autodiff). Pose blocks are
// [p(3), q(4: x y z w)] = T_world_imu, speed-bias blocks [v(3), ba(3), bg(3)], as the odometry's.
// Include only where Ceres is needed (refine_costs.cpp and the tests).
//
// PlaneLandmarkFactor: bundle adjustment of planes in BALM's point-cluster form. A landmark plane
// (n, d) is a parameter, and one keyframe's cluster of points on it (IMU frame: N, mean mu, surface
// covariance C = L L^T) costs exactly the sum of its points' squared distances to the plane,
//   sum_i (n.(R x_i + t) + d)^2 = N ||L^T R^T n||^2 + N (n.(R mu + t) + d)^2,
// a 4-vector residual whatever the number of points. Weighted by sqrt(N_eff)/sigma (N capped: the
// points of one voxel share its surface's shape and are not independent).
//
// LineLandmarkFactor: the same for a line landmark (centre c, unit direction u): with P = I - u u^T
// the projector across the line, sum_i ||P (R x_i + t - c)||^2 = N ||P R L||_F^2 + N ||P (R mu + t - c)||^2.
//
// GnssPositionFactor: an RTK fix of the antenna at time t near keyframe k (lever arm l in the IMU
// frame): p_k + v_k (t - t_k) + R_k l = z, whitened by the fix's covariance.
//
// WheelSpeedFactor: the wheel odometer's speed times an estimated scale s is the IMU's forward
// speed, (R^T v).x = s w, with sigma in m/s.
//
// LinePointPrior: keeps a line landmark's centre from sliding along its own direction (the gauge
// the point-to-line residuals leave free): sqrt(w) u0.(c - c0).
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "lidar/point_cluster.h"

namespace metroloc::refine {

// L with C = L L^T for a cluster's surface covariance (negative eigenvalues from the noise
// correction clipped to zero).
inline Eigen::Matrix3d clusterSquareRoot(const lidar::PointCluster& c) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.surfaceCovariance());
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

// The manifold of a plane [n(3), d] whose normal stays perpendicular to a fixed direction t (the
// track's, for the tunnel lining and walls: an extruded profile's normals are): n turns about t,
// d moves. Tangent [angle about t, delta d].
class PlaneAlongTrackManifold : public ceres::Manifold {
 public:
  explicit PlaneAlongTrackManifold(const Eigen::Vector3d& t) : t_(t.normalized()) {}
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 2; }
  bool Plus(const double* x, const double* delta, double* out) const override {
    const Eigen::Vector3d n = Eigen::AngleAxisd(delta[0], t_) * Eigen::Vector3d(x[0], x[1], x[2]);
    out[0] = n.x(), out[1] = n.y(), out[2] = n.z(), out[3] = x[3] + delta[1];
    return true;
  }
  bool PlusJacobian(const double* x, double* J) const override {
    const Eigen::Vector3d dn = t_.cross(Eigen::Vector3d(x[0], x[1], x[2]));
    // Row-major 4x2.
    J[0] = dn.x(), J[1] = 0, J[2] = dn.y(), J[3] = 0, J[4] = dn.z(), J[5] = 0, J[6] = 0, J[7] = 1;
    return true;
  }
  bool Minus(const double* y, const double* x, double* delta) const override {
    const Eigen::Vector3d nx(x[0], x[1], x[2]), ny(y[0], y[1], y[2]);
    delta[0] = std::atan2(t_.dot(nx.cross(ny)), nx.dot(ny));
    delta[1] = y[3] - x[3];
    return true;
  }
  bool MinusJacobian(const double* x, double* J) const override {
    const Eigen::Vector3d dn = t_.cross(Eigen::Vector3d(x[0], x[1], x[2]));
    // Row-major 2x4: the pseudo-inverse of PlusJacobian (dn is a unit vector).
    J[0] = dn.x(), J[1] = dn.y(), J[2] = dn.z(), J[3] = 0, J[4] = 0, J[5] = 0, J[6] = 0, J[7] = 1;
    return true;
  }

 private:
  Eigen::Vector3d t_;
};

class PlaneLandmarkFactor {
 public:
  PlaneLandmarkFactor(const lidar::PointCluster& cluster_imu, double sigma_m, double max_effective_points,
                      double thickness_weight)
      : mu_(cluster_imu.mean()), L_(clusterSquareRoot(cluster_imu)), wt_(thickness_weight) {
    w_ = std::sqrt(std::min(cluster_imu.n, max_effective_points)) / sigma_m;
  }

  template <typename T>
  bool operator()(const T* pose, const T* plane, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const V3> t(pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const Eigen::Map<const V3> n(plane);
    const V3 nb = q.conjugate() * n;  // the normal in the IMU frame
    const V3 thick = L_.transpose().cast<T>() * nb;
    for (int i = 0; i < 3; ++i) r[i] = T(w_ * wt_) * thick[i];
    r[3] = T(w_) * (n.dot(q * mu_.cast<T>() + t) + plane[3]);
    return true;
  }

  static ceres::CostFunction* Create(const lidar::PointCluster& c, double sigma_m, double max_effective_points,
                                     double thickness_weight) {
    return new ceres::AutoDiffCostFunction<PlaneLandmarkFactor, 4, 7, 4>(
        new PlaneLandmarkFactor(c, sigma_m, max_effective_points, thickness_weight));
  }

 private:
  Eigen::Vector3d mu_;
  Eigen::Matrix3d L_;
  double w_, wt_;
};

class LineLandmarkFactor {
 public:
  LineLandmarkFactor(const lidar::PointCluster& cluster_imu, double sigma_m, double max_effective_points,
                     double thickness_weight)
      : mu_(cluster_imu.mean()), L_(clusterSquareRoot(cluster_imu)), wt_(thickness_weight) {
    w_ = std::sqrt(std::min(cluster_imu.n, max_effective_points)) / sigma_m;
  }

  // line = [c(3), u(3)], u a unit vector.
  template <typename T>
  bool operator()(const T* pose, const T* line, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    using M3 = Eigen::Matrix<T, 3, 3>;
    const Eigen::Map<const V3> t(pose), c(line), u(line + 3);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const M3 P = M3::Identity() - u * u.transpose();
    const V3 off = P * (q * mu_.cast<T>() + t - c);
    const M3 thick = P * (q.toRotationMatrix() * L_.cast<T>());
    for (int i = 0; i < 3; ++i) r[i] = T(w_) * off[i];
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) r[3 + 3 * j + i] = T(w_ * wt_) * thick(i, j);
    return true;
  }

  static ceres::CostFunction* Create(const lidar::PointCluster& c, double sigma_m, double max_effective_points,
                                     double thickness_weight) {
    return new ceres::AutoDiffCostFunction<LineLandmarkFactor, 12, 7, 6>(
        new LineLandmarkFactor(c, sigma_m, max_effective_points, thickness_weight));
  }

 private:
  Eigen::Vector3d mu_;
  Eigen::Matrix3d L_;
  double w_, wt_;
};

class LinePointPrior {
 public:
  LinePointPrior(const Eigen::Vector3d& c0, const Eigen::Vector3d& u0, double sigma_m)
      : c0_(c0), u0_(u0.normalized()), w_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* line, T* r) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> c(line);
    r[0] = T(w_) * u0_.cast<T>().dot(c - c0_.cast<T>());
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& c0, const Eigen::Vector3d& u0, double sigma_m) {
    return new ceres::AutoDiffCostFunction<LinePointPrior, 1, 6>(new LinePointPrior(c0, u0, sigma_m));
  }

 private:
  Eigen::Vector3d c0_, u0_;
  double w_;
};

class GnssPositionFactor {
 public:
  GnssPositionFactor(const Eigen::Vector3d& z_world, const Eigen::Matrix3d& covariance_m2,
                     const Eigen::Vector3d& lever_arm_imu_m, double dt_s)
      : z_(z_world), l_(lever_arm_imu_m), dt_(dt_s) {
    S_ = Eigen::LLT<Eigen::Matrix3d>(covariance_m2.inverse()).matrixL().transpose();
  }
  template <typename T>
  bool operator()(const T* pose, const T* speed_bias, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const V3> p(pose), v(speed_bias);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const V3 e = p + v * T(dt_) + q * l_.cast<T>() - z_.cast<T>();
    Eigen::Map<V3> out(r);
    out = S_.cast<T>() * e;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& z_world, const Eigen::Matrix3d& covariance_m2,
                                     const Eigen::Vector3d& lever_arm_imu_m, double dt_s) {
    return new ceres::AutoDiffCostFunction<GnssPositionFactor, 3, 7, 9>(
        new GnssPositionFactor(z_world, covariance_m2, lever_arm_imu_m, dt_s));
  }

 protected:
  Eigen::Vector3d z_, l_;
  double dt_;
  Eigen::Matrix3d S_;  // whitening: S^T S = covariance^-1
};

// The same fix with a time-correlated error e (an error state of its own, ENU): p + v dt + R l + e = z,
// whitened by the fix's white part of the covariance. RTK errors (multipath, the atmosphere left
// after differencing) are correlated over tens of seconds: counted as independent, the ~100 fixes of
// a 50 m outdoor approach would claim its slope 3x better than it is (docs/REFINE.md).
class GnssPositionWithErrorFactor : public GnssPositionFactor {
 public:
  using GnssPositionFactor::GnssPositionFactor;  // covariance: the fix's white part
  template <typename T>
  bool operator()(const T* pose, const T* speed_bias, const T* error, T* r) const {
    GnssPositionFactor::operator()(pose, speed_bias, r);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
    out += S_.cast<T>() * Eigen::Map<const Eigen::Matrix<T, 3, 1>>(error);  // S (p + v dt + R l - z + e)
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& z_world, const Eigen::Matrix3d& white_covariance_m2,
                                     const Eigen::Vector3d& lever_arm_imu_m, double dt_s) {
    return new ceres::AutoDiffCostFunction<GnssPositionWithErrorFactor, 3, 7, 9, 3>(
        new GnssPositionWithErrorFactor(z_world, white_covariance_m2, lever_arm_imu_m, dt_s));
  }
};

// The RTK error as a first-order Gauss-Markov process of time constant tau and stationary
// covariance C: e_j = phi e_i + w, phi = exp(-(t_j - t_i) / tau), w ~ N(0, (1 - phi^2) C). With
// `previous` absent (the first fix) it is the stationary prior e ~ N(0, C).
class GnssErrorProcessFactor {
 public:
  GnssErrorProcessFactor(const Eigen::Matrix3d& stationary_covariance_m2, double phi) : phi_(phi) {
    S_ = Eigen::LLT<Eigen::Matrix3d>(((1.0 - phi * phi) * stationary_covariance_m2).inverse()).matrixL().transpose();
  }
  template <typename T>
  bool operator()(const T* previous, const T* error, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    Eigen::Map<V3> out(r);
    out = S_.cast<T>() * (Eigen::Map<const V3>(error) - T(phi_) * Eigen::Map<const V3>(previous));
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Matrix3d& stationary_covariance_m2, double dt_s, double tau_s) {
    return new ceres::AutoDiffCostFunction<GnssErrorProcessFactor, 3, 3, 3>(
        new GnssErrorProcessFactor(stationary_covariance_m2, std::exp(-dt_s / tau_s)));
  }
  // The first fix's error: N(0, C).
  struct Stationary {
    Eigen::Matrix3d S;
    template <typename T>
    bool operator()(const T* error, T* r) const {
      Eigen::Map<Eigen::Matrix<T, 3, 1>> out(r);
      out = S.cast<T>() * Eigen::Map<const Eigen::Matrix<T, 3, 1>>(error);
      return true;
    }
  };
  static ceres::CostFunction* CreateStationary(const Eigen::Matrix3d& stationary_covariance_m2) {
    return new ceres::AutoDiffCostFunction<Stationary, 3, 3>(
        new Stationary{Eigen::LLT<Eigen::Matrix3d>(stationary_covariance_m2.inverse()).matrixL().transpose()});
  }

 private:
  double phi_;
  Eigen::Matrix3d S_;
};

class WheelSpeedFactor {
 public:
  WheelSpeedFactor(double speed_m_s, double sigma_m_s) : w_(speed_m_s), inv_sigma_(1.0 / sigma_m_s) {}
  template <typename T>
  bool operator()(const T* pose, const T* speed_bias, const T* scale, T* r) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> v(speed_bias);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    r[0] = T(inv_sigma_) * ((q.conjugate() * v).x() - scale[0] * T(w_));
    return true;
  }
  static ceres::CostFunction* Create(double speed_m_s, double sigma_m_s) {
    return new ceres::AutoDiffCostFunction<WheelSpeedFactor, 1, 7, 9, 1>(new WheelSpeedFactor(speed_m_s, sigma_m_s));
  }

 private:
  double w_, inv_sigma_;
};

// A Gaussian prior on a speed-bias block's biases (the first keyframe's: keeps them defined).
class BiasPrior {
 public:
  BiasPrior(const Eigen::Vector3d& ba0, const Eigen::Vector3d& bg0, double sigma_ba, double sigma_bg)
      : ba0_(ba0), bg0_(bg0), wa_(1.0 / sigma_ba), wg_(1.0 / sigma_bg) {}
  template <typename T>
  bool operator()(const T* sb, T* r) const {
    for (int i = 0; i < 3; ++i) {
      r[i] = T(wa_) * (sb[3 + i] - T(ba0_[i]));
      r[3 + i] = T(wg_) * (sb[6 + i] - T(bg0_[i]));
    }
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& ba0, const Eigen::Vector3d& bg0, double sigma_ba,
                                     double sigma_bg) {
    return new ceres::AutoDiffCostFunction<BiasPrior, 6, 9>(new BiasPrior(ba0, bg0, sigma_ba, sigma_bg));
  }

 private:
  Eigen::Vector3d ba0_, bg0_;
  double wa_, wg_;
};

}  // namespace metroloc::refine
