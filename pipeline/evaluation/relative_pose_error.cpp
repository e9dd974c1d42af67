#include "evaluation/relative_pose_error.h"

#include <cmath>
#include <stdexcept>

#include "evaluation/rotation_angle.h"

namespace metroloc::evaluation {

IndexPairs consecutivePairs(const std::vector<Eigen::Isometry3d>& T_world_ref, double delta, DeltaUnit unit) {
  if (!(delta > 0.0)) throw std::invalid_argument("RPE: delta must be positive");
  std::vector<std::size_t> kept;
  if (unit == DeltaUnit::kFrames) {
    if (delta != std::floor(delta)) throw std::invalid_argument("RPE: a delta in frames must be an integer");
    const auto step = static_cast<std::size_t>(delta);
    for (std::size_t i = 0; i < T_world_ref.size(); i += step) kept.push_back(i);
  } else {
    double path_m = 0.0;
    for (std::size_t i = 0; i < T_world_ref.size(); ++i) {
      if (i > 0) path_m += (T_world_ref[i].translation() - T_world_ref[i - 1].translation()).norm();
      if (path_m >= delta) {
        kept.push_back(i);
        path_m = 0.0;
      }
    }
  }
  IndexPairs pairs;
  for (std::size_t k = 1; k < kept.size(); ++k) pairs.emplace_back(kept[k - 1], kept[k]);
  return pairs;
}

RelativeErrors relativePoseErrors(const std::vector<Eigen::Isometry3d>& T_world_ref,
                                  const std::vector<Eigen::Isometry3d>& T_world_est, const IndexPairs& pairs) {
  if (T_world_ref.size() != T_world_est.size()) throw std::invalid_argument("RPE: trajectories differ in length");
  RelativeErrors out;
  out.translation_m.reserve(pairs.size());
  out.rotation_deg.reserve(pairs.size());
  for (const auto& [i, j] : pairs) {
    if (i >= T_world_ref.size() || j >= T_world_ref.size()) throw std::invalid_argument("RPE: pair index out of range");
    // Isometry inverses transpose the rotation, as evo's relative_se3 does.
    const Eigen::Isometry3d Q_ij = T_world_ref[i].inverse() * T_world_ref[j];
    const Eigen::Isometry3d P_ij = T_world_est[i].inverse() * T_world_est[j];
    const Eigen::Isometry3d E_ij = Q_ij.inverse() * P_ij;
    out.translation_m.push_back(E_ij.translation().norm());
    out.rotation_deg.push_back(rotationAngle_rad(E_ij.linear()) * 180.0 / M_PI);
  }
  return out;
}

}  // namespace metroloc::evaluation
