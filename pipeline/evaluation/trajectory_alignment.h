#pragma once
// Aligning an estimated trajectory to a reference before comparing them (evo's PosePath3D.align).
#include <vector>

#include <Eigen/Geometry>

#include "evaluation/umeyama.h"

namespace metroloc::evaluation {

enum class Alignment {
  kNone,  // compare as given (both already in the same, e.g. georeferenced, frame)
  kSE3,   // best rigid motion of the estimate onto the reference
  kSim3,  // best rigid motion and scale (monocular estimates)
};

// The alignment of the estimate's positions onto the reference's, pose i with pose i (Umeyama on
// all positions). Identity for kNone. Throws std::invalid_argument as umeyamaAlignment does.
Similarity3 estimateAlignment(const std::vector<Eigen::Isometry3d>& T_world_ref,
                              const std::vector<Eigen::Isometry3d>& T_world_est, Alignment alignment);

// The estimate moved by `S`: positions S.apply(p), orientations S.R * R (the scale acts on
// positions only, as in evo).
std::vector<Eigen::Isometry3d> applyAlignment(const Similarity3& S, const std::vector<Eigen::Isometry3d>& T_world_est);

}  // namespace metroloc::evaluation
