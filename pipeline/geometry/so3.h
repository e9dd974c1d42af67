#pragma once
// SO(3) helpers on Eigen: exponential and logarithm maps, hat, and the right Jacobian.
// Conventions (Forster et al. 2017): Exp(phi) = exp([phi]x); for R(t) = R0 Exp(phi(t)),
// the body angular velocity is Jr(phi) dphi/dt.
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace metroloc::geometry {

inline Eigen::Matrix3d hat(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

inline Eigen::Matrix3d expSO3(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity() + hat(phi);
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

inline Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

// Right Jacobian of SO(3): Jr(phi) = I - (1-cos a)/a^2 [phi]x + (a - sin a)/a^3 [phi]x^2.
inline Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& phi) {
  const double a2 = phi.squaredNorm();
  const Eigen::Matrix3d H = hat(phi);
  if (a2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * H + (1.0 / 6.0) * H * H;
  const double a = std::sqrt(a2);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(a)) / a2 * H + (a - std::sin(a)) / (a2 * a) * H * H;
}

// The 4x3 derivative, at delta = 0, of the coefficients (x, y, z, w: Eigen's order) of
// [cos|delta|, sin|delta| delta / |delta|] * q: Ceres's EigenQuaternionManifold's PlusJacobian at q,
// [w I - [v]x; -v^T], orthonormal columns for a unit q. Its tangent delta is half the rotation
// vector of a left (world-frame) perturbation, so the rotation-vector Jacobian is half of it.
inline Eigen::Matrix<double, 4, 3> quaternionPlusJacobian(const double* q_xyzw) {
  const Eigen::Vector3d v(q_xyzw[0], q_xyzw[1], q_xyzw[2]);
  Eigen::Matrix<double, 4, 3> P;
  P.topRows<3>() = q_xyzw[3] * Eigen::Matrix3d::Identity() - hat(v);
  P.row(3) = -v.transpose();
  return P;
}

// Rotations about one axis, angle in radians.
inline Eigen::Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix(); }
inline Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
inline Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

}  // namespace metroloc::geometry
