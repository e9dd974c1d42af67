#pragma once
// Absolute pose error (APE, a.k.a. ATE): how far each pose of the estimate is from the reference
// pose at the same time, after an optional alignment (evo's APE).
#include <vector>

#include <Eigen/Geometry>

#include "evaluation/trajectory_alignment.h"

namespace metroloc::evaluation {

struct AbsoluteErrors {
  Similarity3 alignment;              // what was applied to the estimate
  std::vector<double> translation_m;  // |p_est_i - p_ref_i| (evo: translation part)
  std::vector<double> rotation_deg;   // angle of R_est_i^T R_ref_i (evo: rotation angle in degrees)
};

// Pose i of the estimate against pose i of the reference (associate them first). Throws
// std::invalid_argument if the lengths differ or the alignment is impossible.
AbsoluteErrors absolutePoseErrors(const std::vector<Eigen::Isometry3d>& T_world_ref,
                                  const std::vector<Eigen::Isometry3d>& T_world_est, Alignment alignment);

}  // namespace metroloc::evaluation
