#pragma once
// Position errors in the frame of the track: along-track, cross-track and vertical, against chainage.
// For the run-folder evaluation of metro runs, where "how far ahead or behind" and "how far off the
// line" matter separately.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace metroloc::evaluation {

struct TrackFrameErrorsConfig {
  // The direction of travel at a pose is that of the reference's chord from the pose half this much
  // path length behind to the one half this much ahead (clipped at the ends), metres. Long enough to
  // average out the reference's noise, short against the curve radii of a line (>= 100 m).
  double direction_baseline_m = 2.0;
};

// Per pose, in the track frame of the reference pose: x along the direction of travel, y horizontal
// to the left, z = x cross y (up, tilted with the gradient). World frame: z up (local ENU).
struct TrackFrameErrors {
  std::vector<double> chainage_m;  // horizontal distance along the reference from its first pose
  std::vector<double> along_m;     // (p_est - p_ref) . x: positive ahead
  std::vector<double> cross_m;     // (p_est - p_ref) . y: positive to the left
  std::vector<double> vertical_m;  // (p_est - p_ref) . z: positive up
};

// Pose i with pose i. Throws std::invalid_argument if the lengths differ, or where the reference
// does not move horizontally over the baseline (no direction of travel).
TrackFrameErrors trackFrameErrors(const std::vector<Eigen::Vector3d>& p_world_ref,
                                  const std::vector<Eigen::Vector3d>& p_world_est,
                                  const TrackFrameErrorsConfig& config = {});

// The errors of consecutive chainage bins [k L, (k + 1) L) of length L = bin_length_m.
struct ChainageBin {
  double start_m = 0.0, end_m = 0.0;
  std::size_t poses = 0;
  double along_rms_m = 0.0, cross_rms_m = 0.0, vertical_rms_m = 0.0;
  double rms_m = 0.0;  // of the whole position error
};

// Bins without poses are left out. Throws std::invalid_argument if bin_length_m is not positive.
std::vector<ChainageBin> binByChainage(const TrackFrameErrors& errors, double bin_length_m);

}  // namespace metroloc::evaluation
