#pragma once
// Relative pose error (RPE): the error of the estimated motion between two poses, against the
// reference's motion between the same two poses, over consecutive non-overlapping pairs (evo's RPE
// with consecutive pairs). Insensitive to where the estimate starts, so it is not aligned.
#include <cstddef>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

namespace metroloc::evaluation {

enum class DeltaUnit {
  kFrames,  // pairs (0, d), (d, 2d), ...
  kMeters,  // pairs about d metres of path apart, measured on the reference
};

using IndexPairs = std::vector<std::pair<std::size_t, std::size_t>>;

// evo's consecutive pairs. Frames: `delta` must be a positive integer; the start indices are
// 0, d, 2d, ... below the count, and each pair is two neighbours of that list. Metres: walking
// along the reference, a pose is kept whenever the path length since the last kept pose (at first:
// since the first pose) reaches `delta`, and each pair is two neighbours of the kept list; the first
// pose itself is not kept (evo's convention). Throws std::invalid_argument if delta is not positive
// (or, for frames, not an integer).
IndexPairs consecutivePairs(const std::vector<Eigen::Isometry3d>& T_world_ref, double delta, DeltaUnit unit);

struct RelativeErrors {
  std::vector<double> translation_m;  // |translation of E_ij|, E_ij = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)
  std::vector<double> rotation_deg;   // rotation angle of E_ij
};

// Q: reference, P: estimate, pose i of one with pose i of the other.
RelativeErrors relativePoseErrors(const std::vector<Eigen::Isometry3d>& T_world_ref,
                                  const std::vector<Eigen::Isometry3d>& T_world_est, const IndexPairs& pairs);

}  // namespace metroloc::evaluation
