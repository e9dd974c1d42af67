// Headwalls: where two sections of different kind meet, a flat face in the cross-section plane
// closes the larger outline around the smaller one (a tunnel portal towards the outdoor section,
// the end walls of a station around a tunnel bore). Built in polar strips around a centre inside
// both outlines; every vertex of either outline is a strip edge, so each strip is exact.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

namespace {

constexpr double kCentreAboveFloor_m = 1.5;  // polar centre, inside every outline
constexpr int kMinStrips = 96;

// Distance from c along direction d to the (star-shaped) polygon's boundary.
double radiusAlong(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i] - c, e = poly[(i + 1) % poly.size()] - poly[i];
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const double t = (a.x() * e.y() - a.y() * e.x()) / den;   // along d
    const double u = (a.x() * d.y() - a.y() * d.x()) / den;   // along the edge
    if (t > 0 && u >= -1e-9 && u <= 1 + 1e-9) best = std::min(best, t);
  }
  return best;
}

}  // namespace

void buildHeadwall(const BuildContext& c, double s, SectionKind before, SectionKind after) {
  std::vector<Eigen::Vector2d> inner = crossSectionOutline(c.spec, before);
  std::vector<Eigen::Vector2d> outer = crossSectionOutline(c.spec, after);
  SectionKind zone = after;
  if (polygonArea(inner) > polygonArea(outer)) {
    std::swap(inner, outer);
    zone = before;
  }
  const Eigen::Vector2d centre(0.0, slabTopZ(c.spec.track) + kCentreAboveFloor_m);
  std::vector<double> angles;
  for (const auto* poly : {&inner, &outer})
    for (const Eigen::Vector2d& p : *poly) angles.push_back(std::atan2(p.y() - centre.y(), p.x() - centre.x()));
  for (int i = 0; i < kMinStrips; ++i) angles.push_back(-M_PI + 2 * M_PI * i / kMinStrips);
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(), [](double a, double b) { return b - a < 1e-9; }), angles.end());
  angles.push_back(angles.front() + 2 * M_PI);

  const Eigen::Isometry3d T = levelPose(c.track, s);
  auto point = [&](const Eigen::Vector2d& d, double r) {
    const Eigen::Vector2d p = centre + r * d;
    return T * Eigen::Vector3d(0.0, p.x(), p.y());
  };
  const SurfaceTag tag = tagOf(Material::kConcrete, SurfaceLabel::kWall, zone);
  for (std::size_t i = 0; i + 1 < angles.size(); ++i) {
    const Eigen::Vector2d d0(std::cos(angles[i]), std::sin(angles[i]));
    const Eigen::Vector2d d1(std::cos(angles[i + 1]), std::sin(angles[i + 1]));
    const double ri0 = radiusAlong(inner, centre, d0), ro0 = radiusAlong(outer, centre, d0);
    const double ri1 = radiusAlong(inner, centre, d1), ro1 = radiusAlong(outer, centre, d1);
    if (!std::isfinite(ri0 + ro0 + ri1 + ro1)) continue;
    if (ro0 <= ri0 && ro1 <= ri1) continue;  // the smaller outline reaches past the larger here
    c.mesh.quad(point(d0, ri0), point(d0, std::max(ro0, ri0)), point(d1, std::max(ro1, ri1)), point(d1, ri1), tag);
  }
}

}  // namespace metroloc::sim
