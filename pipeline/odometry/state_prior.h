#pragma once
// A Gaussian prior on one navigation state [pose(7), speed_bias(9)] in the tangent coordinates
//   dx = [p - p0, Log(q q0^-1), v - v0, ba - ba0, bg - bg0]   (rotation: left perturbation)
// as r = r0 + J0 dx. It is both the start's prior (r0 = 0, J0 = diag(1/sigma)) and what the
// marginalization of the oldest window state leaves on the next one (the paper's e_m of eq. 8).
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "geometry/so3.h"

namespace metroloc::odometry {

using Vector15d = Eigen::Matrix<double, 15, 1>;
using Matrix15d = Eigen::Matrix<double, 15, 15>;

struct StatePrior {
  double pose0[7];  // p, q (x y z w)
  double sb0[9];    // v, ba, bg
  Matrix15d J0 = Matrix15d::Zero();
  Vector15d r0 = Vector15d::Zero();
};

class StatePriorFactor {
 public:
  explicit StatePriorFactor(const StatePrior& prior) : prior_(prior) {}

  template <typename T>
  bool operator()(const T* pose, const T* sb, T* out) const {
    Eigen::Matrix<T, 15, 1> dx;
    for (int i = 0; i < 3; ++i) dx[i] = pose[i] - T(prior_.pose0[i]);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const Eigen::Quaternion<T> q0(T(prior_.pose0[6]), T(prior_.pose0[3]), T(prior_.pose0[4]), T(prior_.pose0[5]));
    Eigen::Quaternion<T> dq = q * q0.conjugate();
    if (dq.w() < T(0)) dq.coeffs() = -dq.coeffs();
    dx.template segment<3>(3) = T(2.0) * dq.vec();
    for (int i = 0; i < 9; ++i) dx[6 + i] = sb[i] - T(prior_.sb0[i]);
    Eigen::Map<Eigen::Matrix<T, 15, 1>> r(out);
    r = prior_.r0.cast<T>() + prior_.J0.cast<T>() * dx;
    return true;
  }

  static ceres::CostFunction* Create(const StatePrior& prior) {
    return new ceres::AutoDiffCostFunction<StatePriorFactor, 15, 7, 9>(new StatePriorFactor(prior));
  }

 private:
  StatePrior prior_;
};

// d(ambient pose [p, q])/d(tangent [dp, dtheta]) at q for the left perturbation q = exp(dtheta) q0.
inline Eigen::Matrix<double, 7, 6> poseTangentJacobian(const double* pose) {
  Eigen::Matrix<double, 7, 6> P = Eigen::Matrix<double, 7, 6>::Zero();
  P.block<3, 3>(0, 0).setIdentity();
  P.block<4, 3>(3, 3) = 0.5 * geometry::quaternionPlusJacobian(pose + 3);
  return P;
}

// A square root S (S^T S = information) of a symmetric positive semi-definite 6x6 information.
inline Eigen::Matrix<double, 6, 6> sqrtInformation(const Eigen::Matrix<double, 6, 6>& info) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(0.5 * (info + info.transpose()));
  const Eigen::Matrix<double, 6, 1> s = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return s.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace metroloc::odometry
