#pragma once
// EuRoC / ASL ground-truth csv files: "#timestamp [ns], p_x, p_y, p_z [m], q_w, q_x, q_y, q_z, ..."
// (the state ground truth adds velocity and biases, which are not read); '#' header.
#include <filesystem>

#include "formats/trajectory/pose_trajectory.h"

namespace metroloc {

// At least 8 columns, the same count on every row; time = nanoseconds / 1e9. Throws InputError
// "<file>:<line>: <field>: <what>" (see readTrajectory).
PoseTrajectory readEurocTrajectory(const std::filesystem::path& file);

}  // namespace metroloc
