#include "evaluation/umeyama.h"

#include <limits>
#include <stdexcept>

#include <Eigen/LU>
#include <Eigen/SVD>

namespace metroloc::evaluation {

Similarity3 umeyamaAlignment(const Eigen::Matrix3Xd& source, const Eigen::Matrix3Xd& target, bool with_scale) {
  if (source.cols() != target.cols()) throw std::invalid_argument("Umeyama alignment: point sets differ in size");
  const Eigen::Index n = source.cols();
  if (n < 2) throw std::invalid_argument("Umeyama alignment: needs at least two point pairs");

  // Means (eqs. 34, 35), variance of the source (eq. 36), cross-covariance (eq. 38).
  const Eigen::Vector3d mean_source = source.rowwise().mean();
  const Eigen::Vector3d mean_target = target.rowwise().mean();
  const Eigen::Matrix3Xd centred_source = source.colwise() - mean_source;
  const Eigen::Matrix3Xd centred_target = target.colwise() - mean_target;
  const double variance_source = centred_source.squaredNorm() / static_cast<double>(n);
  const Eigen::Matrix3d covariance = centred_target * centred_source.transpose() / static_cast<double>(n);

  // covariance = U D V^T; R = U S V^T with S = diag(1, 1, -1) when U and V differ in handedness (eqs. 39-43).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  if (!(d(1) > std::numeric_limits<double>::epsilon() * d(0))) {
    throw std::invalid_argument("Umeyama alignment: the points are degenerate (coincident or collinear)");
  }
  Eigen::Vector3d s = Eigen::Vector3d::Ones();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2) = -1.0;

  Similarity3 result;
  result.R = svd.matrixU() * s.asDiagonal() * svd.matrixV().transpose();
  result.scale = with_scale ? d.dot(s) / variance_source : 1.0;
  result.t = mean_target - result.scale * (result.R * mean_source);
  return result;
}

}  // namespace metroloc::evaluation
