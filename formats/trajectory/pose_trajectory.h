#pragma once
// A trajectory as a file holds it, and the file formats metroloc reads.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace metroloc {

// Poses T_world_body (the body frame's pose in the file's world frame, x_world = T * x_body), and
// their times when the format has them (seconds, non-decreasing).
struct PoseTrajectory {
  std::vector<double> stamps_s;  // empty for formats without time (KITTI)
  std::vector<Eigen::Isometry3d> T_world_body;

  bool hasStamps() const { return !stamps_s.empty(); }
  std::size_t size() const { return T_world_body.size(); }
};

enum class TrajectoryFormat {
  kTum,    // "t tx ty tz qx qy qz qw" per row, spaces (TUM RGB-D benchmark)
  kKitti,  // the 3x4 matrix [R | t] row by row, 12 numbers per row, no time (KITTI odometry)
  kEuroc,  // csv "t_ns, px, py, pz, qw, qx, qy, qz, ..." (EuRoC / ASL ground truth)
};

// "tum", "kitti", "euroc".
std::optional<TrajectoryFormat> trajectoryFormatFromName(const std::string& name);
const char* trajectoryFormatName(TrajectoryFormat format);

// The format of an existing file: ".csv" is EuRoC; otherwise the number of numbers on the first
// data row: 8 is TUM, 12 is KITTI. Throws InputError if it cannot be told (or read).
TrajectoryFormat detectTrajectoryFormat(const std::filesystem::path& file);

// Reads a trajectory file in the given format. Throws metroloc::InputError "<file>:<line>: <what>"
// on a malformed row (column count, not a number, NaN or infinite, not a rotation, time going
// back), and "<file>: <what>" if it cannot be read or holds no pose.
PoseTrajectory readTrajectory(const std::filesystem::path& file, TrajectoryFormat format);

}  // namespace metroloc
