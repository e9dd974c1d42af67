#include "evaluation/trajectory_alignment.h"

#include <stdexcept>

namespace metroloc::evaluation {

Similarity3 estimateAlignment(const std::vector<Eigen::Isometry3d>& T_world_ref,
                              const std::vector<Eigen::Isometry3d>& T_world_est, Alignment alignment) {
  if (T_world_ref.size() != T_world_est.size()) throw std::invalid_argument("alignment: trajectories differ in length");
  if (alignment == Alignment::kNone) return Similarity3{};
  const Eigen::Index n = static_cast<Eigen::Index>(T_world_ref.size());
  Eigen::Matrix3Xd ref(3, n), est(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    ref.col(i) = T_world_ref[static_cast<std::size_t>(i)].translation();
    est.col(i) = T_world_est[static_cast<std::size_t>(i)].translation();
  }
  return umeyamaAlignment(est, ref, alignment == Alignment::kSim3);
}

std::vector<Eigen::Isometry3d> applyAlignment(const Similarity3& S, const std::vector<Eigen::Isometry3d>& T_world_est) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(T_world_est.size());
  for (const auto& T : T_world_est) {
    Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
    A.linear() = S.R * T.linear();
    A.translation() = S.apply(T.translation());
    out.push_back(A);
  }
  return out;
}

}  // namespace metroloc::evaluation
