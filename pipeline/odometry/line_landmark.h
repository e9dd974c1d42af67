#pragma once
// Infinite 3-D lines for the VIO's line features (PL-VINS, after Bartoli and Sturm 2005,
// "Structure-from-motion using lines: representation, triangulation and bundle adjustment").
//
// Plücker coordinates (n, d): d the direction, n = p x d the moment (p any point of the line);
// n is the normal of the plane through the origin and the line, |n| / |d| the line's distance from
// the origin. They are homogeneous (any common scale) with n . d = 0: 4 degrees of freedom.
// Under a rigid transform x' = R x + t: n' = R n + t x (R d), d' = R d.
//
// The orthonormal representation (the minimal one of the estimator): U = [n/|n|, d/|d|,
// (n x d)/|n x d|] in SO(3) and W = [[cos phi, -sin phi], [sin phi, cos phi]] in SO(2) with
// (cos phi, sin phi) = (|n|, |d|) / |(n, d)|; so n = cos(phi) U e1 and d = sin(phi) U e2, and the
// distance from the origin is cot(phi). Stored as the parameter block [qx, qy, qz, qw, phi] (U as a
// unit quaternion, Eigen's order) and updated as U <- U Exp(dtheta), phi <- phi + dphi (the
// 4-vector [dtheta, dphi]; PL-VINS's update of W is the same rotation by dphi).
//
// A line seen in normalised image coordinates is the image line l = n (in the camera frame):
// l . [x, y, 1] = 0 for its points; the distance of an image point to it is
// (l . [x, y, 1]) / |(l0, l1)|.
#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace metroloc::odometry {

constexpr int kLineParameters = 5;  // [qx, qy, qz, qw, phi]
constexpr int kLineTangent = 4;     // [dtheta (3), dphi]

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;

// Plücker coordinates of the parameter block (scaled so that |(n, d)| = 1).
template <typename T>
void plueckerOfLine(const T* line, Vec3<T>& n, Vec3<T>& d) {
  const Eigen::Map<const Eigen::Quaternion<T>> q(line);
  const Eigen::Matrix<T, 3, 3> U = q.toRotationMatrix();
  using std::cos;
  using std::sin;
  n = cos(line[4]) * U.col(0);
  d = sin(line[4]) * U.col(1);
}

// The parameter block of Plücker coordinates (n . d = 0 is enforced by re-orthogonalising d).
inline void lineOfPluecker(const Eigen::Vector3d& n, const Eigen::Vector3d& d, double* line) {
  const Eigen::Vector3d u1 = n.normalized();
  const Eigen::Vector3d u3 = n.cross(d).normalized();
  const Eigen::Vector3d u2 = u3.cross(u1);
  Eigen::Matrix3d U;
  U << u1, u2, u3;
  const Eigen::Quaterniond q(U);
  line[0] = q.x(), line[1] = q.y(), line[2] = q.z(), line[3] = q.w();
  line[4] = std::atan2(d.norm(), n.norm());
}

// Plücker coordinates in the frame x' = R x + t.
template <typename T>
void transformPluecker(const Eigen::Matrix<T, 3, 3>& R, const Vec3<T>& t, const Vec3<T>& n, const Vec3<T>& d,
                       Vec3<T>& n_out, Vec3<T>& d_out) {
  d_out = R * d;
  n_out = R * n + t.cross(d_out);
}

// Plücker coordinates of the line through two points.
inline void plueckerOfPoints(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d& n,
                             Eigen::Vector3d& d) {
  d = b - a;
  n = a.cross(d);
}

// Signed distance (normalised plane) of xy to the image line of moment n (camera frame).
template <typename T>
T imageLineDistance(const Vec3<T>& n, const Eigen::Vector2d& xy) {
  using std::sqrt;
  return (n.x() * T(xy.x()) + n.y() * T(xy.y()) + n.z()) / sqrt(n.x() * n.x() + n.y() * n.y() + T(1e-30));
}

// The line of two views of a segment (endpoints in normalised coordinates): view a is the frame of
// the result, view b is at R_a_b, t_a_b (its camera frame in a's). Returns the angle between the
// two viewing planes (radians; near 0 the line is not determined, as for a line along the motion).
inline double triangulateLine(const Eigen::Vector2d& start_a, const Eigen::Vector2d& end_a,
                              const Eigen::Vector2d& start_b, const Eigen::Vector2d& end_b,
                              const Eigen::Matrix3d& R_a_b, const Eigen::Vector3d& t_a_b, Eigen::Vector3d& n,
                              Eigen::Vector3d& d) {
  const Eigen::Vector3d pa = Eigen::Vector3d(start_a.x(), start_a.y(), 1.0).cross(Eigen::Vector3d(end_a.x(), end_a.y(), 1.0));
  const Eigen::Vector3d pb =
      R_a_b * Eigen::Vector3d(start_b.x(), start_b.y(), 1.0).cross(Eigen::Vector3d(end_b.x(), end_b.y(), 1.0));
  // Planes pa . x = 0 and pb . x - pb . t_a_b = 0; their intersection.
  d = pa.cross(pb);
  n = pb.dot(t_a_b) * pa;
  const double s = d.norm() / (pa.norm() * pb.norm());
  return std::asin(std::min(1.0, s));
}

// Depth (camera z) at which the ray [xy, 1] meets the line (n, d) of the same frame, when the ray
// lies in the line's plane through the origin (the view's own endpoints): least squares of
// lambda (xy1 x d) = n.
inline double depthOnLine(const Eigen::Vector3d& n, const Eigen::Vector3d& d, const Eigen::Vector2d& xy) {
  const Eigen::Vector3d c = Eigen::Vector3d(xy.x(), xy.y(), 1.0).cross(d);
  return c.dot(n) / c.squaredNorm();
}

// Inverse depth (1 / camera z) at which the ray [xy, 1] meets the line (n, d): 1 / depthOnLine.
template <typename T>
T inverseDepthOnLine(const Vec3<T>& n, const Vec3<T>& d, const Eigen::Vector2d& xy) {
  const Vec3<T> c = Vec3<T>(T(xy.x()), T(xy.y()), T(1.0)).cross(d);
  return c.squaredNorm() / c.dot(n);
}

}  // namespace metroloc::odometry
