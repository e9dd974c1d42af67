#pragma once
// The KITTI odometry benchmark's drift (devkit evaluate_odometry.cpp, Geiger et al., CVPR 2012):
// relative errors over path segments of fixed length, divided by the length, averaged.
#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

namespace metroloc::evaluation {

struct KittiDriftConfig {
  // Segment lengths, metres of path on the reference (the devkit's 100, 200, ..., 800).
  std::vector<double> segment_lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
  // A segment starts at every this many frames (devkit: 10).
  std::size_t step_frames = 10;
};

struct KittiSegmentLengthDrift {
  double length_m = 0.0;
  std::size_t segments = 0;
  double translation_percent = 0.0;  // mean translational error / length, in %
  double rotation_deg_per_m = 0.0;   // mean rotational error / length
};

struct KittiDrift {
  std::size_t segments = 0;          // over all lengths; 0 when the reference is shorter than every length
  double translation_percent = 0.0;  // the devkit's t_err (mean over all segments of |t_err| / length) in %
  double rotation_deg_per_m = 0.0;   // the devkit's r_err (mean of angle / length), degrees per metre
  std::vector<KittiSegmentLengthDrift> by_length;  // lengths that have at least one segment
};

// For each first frame f = 0, step, 2 step, ... and each length L, the segment ends at the first
// frame l whose path distance from f on the reference exceeds L (none: skipped). Its error is
// E = (P_f^-1 P_l)^-1 (Q_f^-1 Q_l) with full matrix inverses, as in the devkit; translational
// error |t(E)| / L, rotational acos(clamp((trace R(E) - 1) / 2)) / L. Pose i with pose i; not aligned.
KittiDrift kittiDrift(const std::vector<Eigen::Isometry3d>& T_world_ref, const std::vector<Eigen::Isometry3d>& T_world_est,
                      const KittiDriftConfig& config = {});

}  // namespace metroloc::evaluation
