#pragma once
// The geometry of the track the vehicle runs on: the shared interface between the line (alignment
// and gradient profile) and everything built along it (scene, sensors, motion).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace metroloc::sim {

// The track frame at a chainage: origin on the track centre line (midway between the two running
// rails) at the height of the rail heads; x along the track in the direction of travel, y to the
// left, z up (perpendicular to the rail plane: cant rolls it about x, the gradient pitches it).
// Expressed in the local ENU world frame of the scenario origin, metres.
struct TrackFrame {
  Eigen::Vector3d p_world_track = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_world_track = Eigen::Matrix3d::Identity();
  double curvature_1_per_m = 0.0;  // horizontal curvature, positive to the left
  double grade = 0.0;              // dz/ds (0.03 = 3 %)
  double cant_rad = 0.0;           // superelevation roll, positive lifts the right rail (banks to the left)
};

class TrackGeometry {
 public:
  virtual ~TrackGeometry() = default;
  // Chainage runs from 0 to length_m() (horizontal distance along the centre line, metres).
  virtual double length_m() const = 0;
  virtual TrackFrame frameAt(double chainage_m) const = 0;
};

}  // namespace metroloc::sim
