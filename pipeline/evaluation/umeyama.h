#pragma once
// Least-squares similarity between two registered point sets (Umeyama, IEEE PAMI 1991).
#include <Eigen/Core>

namespace metroloc::evaluation {

// x -> scale * R * x + t; scale 1 is a rigid motion.
struct Similarity3 {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double scale = 1.0;

  Eigen::Vector3d apply(const Eigen::Vector3d& x) const { return scale * (R * x) + t; }
};

// The similarity minimising sum_i |target_i - (scale R source_i + t)|^2 over rotations R, t and,
// with `with_scale`, the scale (else scale = 1): Umeyama's closed form (eqs. 34-43), with the sign
// correction that keeps R a proper rotation. Columns of `source` and `target` are matched points.
// Throws std::invalid_argument if the sizes differ, or if the points do not fix a rotation (fewer
// than two non-zero singular values of their cross-covariance: all points equal or on one line).
Similarity3 umeyamaAlignment(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target, bool with_scale);

}  // namespace metroloc::evaluation
