#pragma once
// TUM RGB-D trajectory files: one pose a row, "timestamp tx ty tz qx qy qz qw" separated by spaces,
// '#' comment lines; the pose of the body in the world frame, time in seconds.
#include <filesystem>
#include <iosfwd>

#include "formats/trajectory/pose_trajectory.h"

namespace metroloc {

// Throws InputError "<file>:<line>: <field>: <what>" (see readTrajectory).
PoseTrajectory readTumTrajectory(const std::filesystem::path& file);

// Writes every pose with the shortest digits that read back to the same doubles, quaternion with
// qw >= 0. Throws std::invalid_argument if the trajectory has no stamps.
void writeTumTrajectory(std::ostream& out, const PoseTrajectory& trajectory);
// Same into a file, through "<file>.tmp" and a rename: the file is complete or absent. Throws
// std::runtime_error naming the file if writing fails.
void writeTumTrajectoryFile(const std::filesystem::path& file, const PoseTrajectory& trajectory);

}  // namespace metroloc
