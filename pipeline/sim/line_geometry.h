#pragma once
// The line: horizontal alignment (straights, clothoids, circular arcs), vertical gradient profile
// with parabolic vertical curves, cant on curves, and small track irregularities. Gives the track
// frame at any chainage with its first and second derivatives along the chainage, exactly (in
// closed form but for the plane position, which is integrated once at construction), so that the
// vehicle's IMU can be sampled exactly from it.
#include <vector>

#include "sim/track_geometry.h"

namespace metroloc::sim {

// One element of the horizontal alignment. A clothoid's curvature ramps linearly from the element
// before to the element after it; its cant ramps along it too, with a quintic blend rather than
// linearly, so that the roll rate has no step (real suspension rounds the ramp ends likewise).
struct AlignmentElement {
  enum class Type { Straight, Clothoid, Arc };
  Type type = Type::Straight;
  double length_m = 100.0;
  double radius_m = 0.0;  // arcs only, > 0
  bool left = true;       // arcs only: curving to the left (curvature > 0)
  double cant_m = 0.0;    // arcs only: cant (height of the outer rail over the inner), metres
};

// One stretch of constant gradient. Consecutive gradients are joined by vertical curves of length
// R_v * |grade change| whose grade follows a quintic blend (not the textbook parabola, whose pitch
// rate steps at both ends: the IMU, 1.2 m above the track, would see a velocity step).
struct GradeSegment {
  double length_m = 100.0;
  double grade = 0.0;  // dz/ds, 0.03 = 3 %
};

// Track irregularities: sums of sinusoids in chainage (wavelengths of a few to tens of metres),
// random phases from the seed. Amplitudes are 1-sigma of each component.
struct IrregularitySpec {
  double lateral_m = 0.002;
  double vertical_m = 0.002;
  double cross_level_rad = 0.0005;  // roll of the track (twist), about 0.75 mm over 1.5 m
  double min_wavelength_m = 3.0;
  double max_wavelength_m = 70.0;
  int components = 8;
};

struct LineSpec {
  std::vector<AlignmentElement> horizontal;
  std::vector<GradeSegment> vertical;
  double vertical_curve_radius_m = 3000.0;  // mean radius of the vertical curves joining gradients
  double start_heading_rad = 0.0;           // ENU yaw at chainage 0: 0 = east, pi/2 = north
  double start_height_m = 0.0;              // rail-head height at chainage 0 in the ENU frame
  double rail_spacing_m = 1.5;              // distance between rail-head centres (cant -> angle)
  IrregularitySpec irregularity;
  unsigned long long seed = 1;
};

// A track frame with its derivatives along the chainage s.
struct TrackKinematics {
  TrackFrame frame;
  Eigen::Vector3d dp_ds = Eigen::Vector3d::Zero();    // tangent (not unit: horizontal part is unit)
  Eigen::Vector3d d2p_ds2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();        // R^T dR/ds = [w]x (track-frame rate per metre)
  Eigen::Vector3d dw_ds = Eigen::Vector3d::Zero();
};

class LineGeometry : public TrackGeometry {
 public:
  explicit LineGeometry(const LineSpec& spec);
  double length_m() const override { return length_m_; }
  TrackFrame frameAt(double chainage_m) const override { return kinematicsAt(chainage_m).frame; }
  TrackKinematics kinematicsAt(double chainage_m) const;

  double curvatureAt(double s) const;         // 1/m, positive left
  double minCurveRadius_m() const;            // tightest arc; infinity for a straight line

 private:
  struct Curvature { double k, dk; };
  Curvature curvature(double s) const;
  double heading(double s) const;             // integral of curvature
  void height(double s, double& z, double& dz, double& d2z, double& d3z) const;
  void cant(double s, double& phi, double& dphi, double& d2phi) const;
  void irregular(double s, int which, double& v, double& dv, double& d2v) const;

  LineSpec spec_;
  double length_m_ = 0.0;
  // Curvature is piecewise linear: knots (s, k) with k linear in between.
  std::vector<double> knotS_, knotK_, knotHeading_;
  std::vector<double> knotCant_;  // signed cant angle, piecewise linear on the same knots
  // Plane position integrated on a fine grid (Gauss-Legendre per step), Hermite-interpolated.
  double gridStep_m_ = 0.25;
  std::vector<double> gridX_, gridY_;
  // Vertical: grade is constant, or blends between two grades over a vertical curve.
  std::vector<double> gradeS_, gradeG_, gradeZ_;
  struct Wave { double amplitude, wavenumber, phase; };
  std::vector<Wave> waves_[3];  // lateral, vertical, cross level
};

}  // namespace metroloc::sim
