#pragma once
// Simple track geometries for the scene tests: a straight line heading east, and a circular curve
// to the left on a constant gradient. Both start at the world origin, without cant.
#include <cmath>

#include "sim/track_geometry.h"

namespace metroloc::sim::testing {

inline TrackFrame frameFromTangent(const Eigen::Vector3d& p, const Eigen::Vector3d& tangent, double curvature,
                                   double grade) {
  TrackFrame f;
  f.p_world_track = p;
  const Eigen::Vector3d x = tangent.normalized();
  const Eigen::Vector3d z = (Eigen::Vector3d::UnitZ() - x.z() * x).normalized();
  f.R_world_track.col(0) = x;
  f.R_world_track.col(1) = z.cross(x);
  f.R_world_track.col(2) = z;
  f.curvature_1_per_m = curvature;
  f.grade = grade;
  return f;
}

class StraightTrack : public TrackGeometry {
 public:
  explicit StraightTrack(double length_m, double grade = 0.0) : length_(length_m), grade_(grade) {}
  double length_m() const override { return length_; }
  TrackFrame frameAt(double s) const override {
    return frameFromTangent(Eigen::Vector3d(s, 0.0, grade_ * s), Eigen::Vector3d(1.0, 0.0, grade_), 0.0, grade_);
  }

 private:
  double length_, grade_;
};

// Curving left with radius R around the centre (0, R); chainage is horizontal arc length.
class CircularTrack : public TrackGeometry {
 public:
  CircularTrack(double length_m, double radius_m, double grade) : length_(length_m), radius_(radius_m), grade_(grade) {}
  double length_m() const override { return length_; }
  TrackFrame frameAt(double s) const override {
    const double psi = s / radius_;
    return frameFromTangent(Eigen::Vector3d(radius_ * std::sin(psi), radius_ * (1 - std::cos(psi)), grade_ * s),
                            Eigen::Vector3d(std::cos(psi), std::sin(psi), grade_), 1.0 / radius_, grade_);
  }
  // The chainage whose track frame is nearest (horizontally) to a world point.
  double chainageOf(const Eigen::Vector3d& p) const { return radius_ * std::atan2(p.x(), radius_ - p.y()); }

 private:
  double length_, radius_, grade_;
};

}  // namespace metroloc::sim::testing
