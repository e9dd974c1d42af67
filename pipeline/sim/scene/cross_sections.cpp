#include "sim/scene/cross_sections.h"

#include <algorithm>
#include <cmath>

namespace metroloc::sim {

double sleeperTopZ(const TrackSpec& t) { return -(t.rail_height_m + t.rail_seat_height_m); }
double slabTopZ(const TrackSpec& t) { return sleeperTopZ(t) - t.block_exposed_height_m; }
double ballastCribZ(const TrackSpec& t) { return sleeperTopZ(t) - t.sleeper_exposed_height_m; }
double railCentreOffset(const TrackSpec& t) { return t.gauge_m / 2 + t.rail_head_width_m / 2; }

double crossoverTrackOffset(const CrossoverSpec& x, int k) { return sideSign(x.tracks_side) * k * x.track_spacing_m; }

double wallOffsetAt(const SceneSpec& spec, SectionKind kind, int sign, double z) {
  switch (kind) {
    case SectionKind::kShieldTunnel: {
      const double r = spec.shield.inner_diameter_m / 2;
      const double dz = z - spec.shield.axis_height_m;
      return std::abs(dz) < r ? std::sqrt(r * r - dz * dz) : 0.0;
    }
    case SectionKind::kBoxTunnel:
      return spec.box.inner_width_m / 2;
    case SectionKind::kStation: {
      const StationSpec& st = spec.station;
      return onSide(st.platform_side, sign) ? st.platform_edge_offset_m + st.platform_width_m : st.track_wall_offset_m;
    }
    case SectionKind::kCrossover: {
      const CrossoverSpec& x = spec.crossover;
      const bool tracks_here = sideSign(x.tracks_side) == sign;
      return (tracks_here ? (x.track_count - 1) * x.track_spacing_m : 0.0) + x.wall_clearance_m;
    }
    case SectionKind::kOutdoor:
      return spec.outdoor.portal_half_width_m;
  }
  return 0.0;
}

std::vector<Eigen::Vector2d> crossSectionOutline(const SceneSpec& spec, SectionKind kind) {
  const double zf = slabTopZ(spec.track);
  auto rectangle = [&](double right, double left, double top) {
    return std::vector<Eigen::Vector2d>{{-right, zf}, {-right, top}, {left, top}, {left, zf}};
  };
  switch (kind) {
    case SectionKind::kShieldTunnel: {
      const double r = spec.shield.inner_diameter_m / 2, zc = spec.shield.axis_height_m;
      const double a = std::asin(std::clamp((zf - zc) / r, -1.0, 1.0));  // left floor corner
      const double b = M_PI - a;                                          // right floor corner
      constexpr int kArcPoints = 72;
      std::vector<Eigen::Vector2d> out;
      // From the right floor corner back over the top to the left one (y decreasing -> increasing).
      for (int i = 0; i <= kArcPoints; ++i) {
        const double phi = b - (b - a) * i / kArcPoints;
        out.emplace_back(r * std::cos(phi), zc + r * std::sin(phi));
      }
      return out;
    }
    case SectionKind::kBoxTunnel:
      return rectangle(spec.box.inner_width_m / 2, spec.box.inner_width_m / 2, spec.box.ceiling_height_m);
    case SectionKind::kCrossover:
      return rectangle(wallOffsetAt(spec, kind, -1, 0), wallOffsetAt(spec, kind, 1, 0), spec.crossover.ceiling_height_m);
    case SectionKind::kOutdoor: {  // the portal face reaches down to the ground beside the embankment
      const OutdoorSpec& o = spec.outdoor;
      const double ground = ballastCribZ(spec.track) - spec.track.ballast_depth_m - o.embankment_height_m;
      const double w = o.portal_half_width_m;
      return {{-w, ground}, {-w, o.portal_height_m}, {w, o.portal_height_m}, {w, ground}};
    }
    case SectionKind::kStation: {
      const StationSpec& st = spec.station;
      auto side = [&](int sign) {  // from the floor up to the ceiling
        const double e = st.platform_edge_offset_m, back = e + st.platform_width_m;
        std::vector<Eigen::Vector2d> pts;
        if (onSide(st.platform_side, sign)) {
          pts = {{sign * e, zf}, {sign * e, st.platform_height_m}, {sign * back, st.platform_height_m},
                 {sign * back, st.ceiling_height_m}};
        } else {
          pts = {{sign * st.track_wall_offset_m, zf}, {sign * st.track_wall_offset_m, st.ceiling_height_m}};
        }
        return pts;
      };
      std::vector<Eigen::Vector2d> out = side(-1);
      std::vector<Eigen::Vector2d> left = side(1);
      out.insert(out.end(), left.rbegin(), left.rend());
      return out;
    }
  }
  return {};
}

double polygonArea(const std::vector<Eigen::Vector2d>& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return std::abs(a) / 2;
}

std::vector<Eigen::Vector2d> railProfile(const TrackSpec& t) {
  // The right half of a 60 kg/m flat-bottom rail, from the crown down to the foot centre, in
  // fractions of the head width (y) and of the rail height (z); web and foot from their own widths.
  const double hw = t.rail_head_width_m / 2, web = t.rail_web_thickness_m / 2, foot = t.rail_foot_width_m / 2;
  const double h = t.rail_height_m;
  const std::vector<Eigen::Vector2d> right = {
      {0.0, 0.0},                     // crown
      {0.55 * hw, -0.010 * h},        // crown radius
      {0.90 * hw, -0.035 * h},
      {hw, -0.080 * h},               // gauge corner
      {hw, -0.215 * h},               // head side
      {0.55 * hw, -0.280 * h},        // head underside (fishing surface)
      {web, -0.320 * h},              // web top
      {web, -0.790 * h},              // web bottom
      {web + 0.012, -0.860 * h},      // fillet into the foot
      {foot, -0.925 * h},             // foot top at the edge
      {foot, -h},                     // foot edge
  };
  // Left (+y) side from the foot edge up to the crown, then the right side down; the closing edge
  // is the foot's underside.
  std::vector<Eigen::Vector2d> out;
  for (int i = static_cast<int>(right.size()) - 1; i >= 1; --i) out.emplace_back(right[i].x(), right[i].y());
  out.emplace_back(0.0, 0.0);
  for (std::size_t i = 1; i < right.size(); ++i) out.emplace_back(-right[i].x(), right[i].y());
  return out;
}

}  // namespace metroloc::sim
