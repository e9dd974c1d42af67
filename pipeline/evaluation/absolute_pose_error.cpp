#include "evaluation/absolute_pose_error.h"

#include <cmath>
#include <stdexcept>

#include "evaluation/rotation_angle.h"

namespace metroloc::evaluation {

AbsoluteErrors absolutePoseErrors(const std::vector<Eigen::Isometry3d>& T_world_ref,
                                  const std::vector<Eigen::Isometry3d>& T_world_est, Alignment alignment) {
  if (T_world_ref.size() != T_world_est.size()) throw std::invalid_argument("APE: trajectories differ in length");
  AbsoluteErrors out;
  out.alignment = estimateAlignment(T_world_ref, T_world_est, alignment);
  const std::vector<Eigen::Isometry3d> aligned = applyAlignment(out.alignment, T_world_est);
  out.translation_m.reserve(aligned.size());
  out.rotation_deg.reserve(aligned.size());
  for (std::size_t i = 0; i < aligned.size(); ++i) {
    out.translation_m.push_back((aligned[i].translation() - T_world_ref[i].translation()).norm());
    const Eigen::Matrix3d R_est_ref = aligned[i].linear().transpose() * T_world_ref[i].linear();
    out.rotation_deg.push_back(rotationAngle_rad(R_est_ref) * 180.0 / M_PI);
  }
  return out;
}

}  // namespace metroloc::evaluation
