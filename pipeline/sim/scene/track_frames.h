#pragma once
// Poses along the track for building geometry.
#include <vector>

#include <Eigen/Geometry>

#include "sim/track_geometry.h"

namespace metroloc::sim {

// The track frame at s as a pose (canted with the rails: for rails, sleepers, ballast).
Eigen::Isometry3d trackPose(const TrackGeometry& track, double chainage_m);
// The track frame with cant (and cross level) removed: x along the track, z in the vertical plane
// through it. Structures (linings, walls, platforms) are built in this frame.
Eigen::Isometry3d levelPose(const TrackGeometry& track, double chainage_m);
// Chainages from s0 to s1, both included, in equal steps no longer than max_step_m.
std::vector<double> chainageSamples(double s0_m, double s1_m, double max_step_m);
// levelPose (level = true) or trackPose at each sample.
std::vector<Eigen::Isometry3d> posesAlong(const TrackGeometry& track, const std::vector<double>& chainages_m, bool level);

}  // namespace metroloc::sim
