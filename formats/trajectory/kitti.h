#pragma once
// KITTI odometry pose files: one pose a row, the 3x4 matrix [R | t] of the camera's pose in the
// first camera's frame, row by row (12 numbers separated by spaces); no time: pose i is frame i.
#include <filesystem>

#include "formats/trajectory/pose_trajectory.h"

namespace metroloc {

// Throws InputError "<file>:<line>: <field>: <what>" (see readTrajectory). The rotation is kept as
// printed (orthonormal to its digits), as the KITTI devkit and evo use it.
PoseTrajectory readKittiTrajectory(const std::filesystem::path& file);

}  // namespace metroloc
