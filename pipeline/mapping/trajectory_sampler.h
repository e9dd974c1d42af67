#pragma once
// The refined trajectory as the export samples it: the pose at any time (linear in position,
// spherical-linear in rotation between the two neighbouring poses), and the chainage, the path
// length of the pose's position from the first pose, with the path's direction there.
#include <cstddef>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

namespace metroloc::mapping {

class TrajectorySampler {
 public:
  // Copies the poses (T_world_body). Throws std::invalid_argument for fewer than two poses, stamps
  // not strictly increasing or sizes that differ.
  TrajectorySampler(std::vector<double> stamps_s, std::vector<Eigen::Isometry3d> T_world_body);

  double beginTime() const { return stamps_.front(); }
  double endTime() const { return stamps_.back(); }
  double length() const { return chainage_.back(); }

  // The pose at t_s; nothing outside [begin, end] or where the neighbouring poses are more than
  // max_gap_s apart (a hole in the trajectory).
  std::optional<Eigen::Isometry3d> at(double t_s, double max_gap_s) const;

  // Path length from the first pose to the position at t_s (clamped to the trajectory's span).
  double chainageAt(double t_s) const;
  // The position at chainage s (clamped to [0, length]).
  Eigen::Vector3d positionAtChainage(double s_m) const;
  // The unit direction of the path around chainage s: from s - half_window_m to s + half_window_m
  // (clamped); +x of the first pose when the path is shorter than a millimetre.
  Eigen::Vector3d directionAtChainage(double s_m, double half_window_m = 1.0) const;

 private:
  std::size_t segmentAt(double t_s) const;  // i with stamps_[i] <= t_s < stamps_[i + 1]
  std::vector<double> stamps_;
  std::vector<Eigen::Isometry3d> T_;
  std::vector<double> chainage_;  // path length at each pose
};

}  // namespace metroloc::mapping
