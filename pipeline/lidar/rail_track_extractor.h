#pragma once
// Extraction of the two running rails under the vehicle from one LiDAR frame (the paper, section
// IV.B): the track bed region from the mounting height; two candidate areas around the left and
// right rail; the points standing above the bed; a line per rail by RANSAC in a seed area 3 m long
// at the near end; then region growing along the rail with a 0.07 m distance threshold, at most
// 15 m per rail. Curves: the line each growing step extrapolates is refitted on the last
// `local_fit_m` of rail only, so the rail is followed as a chain of short straight pieces (at a
// 300 m radius a 3 m chord deviates 4 mm from the arc); the output is those pieces.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace metroloc::lidar {

struct RailTrackConfig {
  double rail_head_z_m = -1.2;            // rail-head height in the body (IMU) frame: the mounting height
  double half_gauge_m = 0.7535;           // rail-head centre from the track centre: 1.435 / 2 + 0.036
  double candidate_half_width_m = 0.25;   // each candidate area reaches this far either side of its rail
  double grow_lateral_m = 1.0;            // growing may follow a rail this far beyond the candidate area (curves)
  double bed_depth_m = 0.5;               // the track bed region reaches this far below the rail heads
  double above_bed_m = 0.08;              // rail points stand at least this high above the bed
  double min_forward_m = 0.5;             // ignore points closer ahead than this
  double seed_length_m = 3.0;             // the paper's seed area: 3 m from the nearest rail points
  double distance_threshold_m = 0.07;     // the paper's region-growing threshold (the rail-head width)
  double max_length_m = 15.0;             // the paper's longest rail per frame
  double step_m = 0.5;                    // region growing advances this far at a time
  double local_fit_m = 3.0;               // the extrapolated line is fitted on the last this much
  double max_gap_m = 2.0;                 // growing stops after this long without rail points
  double piece_length_m = 3.0;            // output line pieces
  int ransac_iterations = 200;
  double ransac_inlier_m = 0.03;
  int min_seed_inliers = 8;
};

// A straight piece of rail: a point on it, its unit direction (forward), its length.
struct RailPiece {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  double length_m = 0.0;
  int points = 0;
};

struct ExtractedRail {
  bool found = false;
  std::vector<std::size_t> indices;  // of the input points on this rail
  std::vector<RailPiece> pieces;     // near to far
  double length_m = 0.0;             // along the rail, from the first to the last point
};

struct RailTrack {
  ExtractedRail left, right;
};

// `points_body`: one de-skewed frame in the body frame (x forward, y left, z up).
RailTrack extractRailTrack(const std::vector<Eigen::Vector3f>& points_body, const RailTrackConfig& config,
                           std::uint64_t seed = 1);

}  // namespace metroloc::lidar
