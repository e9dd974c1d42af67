// Fixtures on tunnel walls (walkway, cable trays with cables, pipe, lamps, signal boxes) and the
// plates along every section (hectometre plates or posts, numbered signs).
#include <cmath>

#include "sim/scene/counter_rng.h"
#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

namespace {

constexpr double kFixtureEndMargin_m = 1.0;  // discrete fixtures keep this far from section ends
constexpr int kCableSides = 6;               // cables and pipes are swept polygons
constexpr int kPipeSides = 10;
constexpr double kWallGap_m = 0.005;         // fixtures stand this far off the wall surface

enum class FixtureKey : std::uint64_t { kCable = 1, kSignalBox = 2, kSign = 3 };

bool inside(const SceneSection& section, double s) {
  return s >= section.start_m + kFixtureEndMargin_m && s < section.end_m - kFixtureEndMargin_m;
}

std::vector<Eigen::Vector2d> circleProfile(double y, double z, double r, int sides) {
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < sides; ++i) {
    const double a = 2 * M_PI * i / sides;
    out.emplace_back(y + r * std::cos(a), z + r * std::sin(a));
  }
  return out;
}

Eigen::Isometry3d levelAt(const TrackGeometry& track, double s, double y, double z) {
  Eigen::Isometry3d T = levelPose(track, s);
  T.translate(Eigen::Vector3d(0, y, z));
  return T;
}

}  // namespace

Eigen::Isometry3d wallFacingPose(const TrackGeometry& track, double s, int sign, double y_abs, double z) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(sign, 0, 0);
  R.col(1) = Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d(0, -sign, 0);
  Eigen::Isometry3d T = levelAt(track, s, sign * y_abs, z);
  T.rotate(R);
  return T;
}

void buildTunnelFixtures(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const FixtureSpec& f = c.spec.fixtures;
  const SectionKind kind = section.kind;
  const bool bore = kind == SectionKind::kShieldTunnel || kind == SectionKind::kBoxTunnel;
  const double zf = slabTopZ(c.spec.track);
  auto wall = [&](int sign, double z) { return wallOffsetAt(c.spec, kind, sign, z); };
  const std::vector<Eigen::Isometry3d> frames = posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), true);
  const SurfaceTag concrete = tagOf(Material::kConcrete, SurfaceLabel::kOther, kind);
  const SurfaceTag steel = tagOf(Material::kGalvanisedSteel, SurfaceLabel::kCableOrPipe, kind);

  // Walkway: a raised concrete ledge along one wall.
  const int ws = sideSign(f.walkway_side);
  if (bore) {
    const double e = f.walkway_edge_offset_m, zw = f.walkway_height_m;
    c.mesh.sweep(frames, {{ws * e, zf}, {ws * e, zw}, {ws * (wall(ws, zw) + 0.02), zw}}, false, concrete);
  }

  // Cable trays: tiers of trays on brackets with cables lying in them.
  const int cs = sideSign(f.cable_side);
  const double depth = f.cable_tray_depth_m;
  constexpr double kTrayLip_m = 0.06, kBracketHalfHeight_m = 0.025, kBracketHalfWidth_m = 0.02;
  for (int tier = 0; tier < f.cable_tray_tiers; ++tier) {
    const double z = f.cable_tray_lowest_m + tier * f.cable_tray_spacing_m;
    const double yw = wall(cs, z) - kWallGap_m;
    if (yw - depth < railCentreOffset(c.spec.track) + 0.5) continue;  // no room on this wall
    c.mesh.sweep(frames, {{cs * (yw - depth), z + kTrayLip_m}, {cs * (yw - depth), z}, {cs * yw, z}}, false, steel);
    for (int j = 0; j < f.cables_per_tray; ++j) {
      const std::uint64_t h = counterHash(c.seed, RngStream::kFixture,
                                          static_cast<std::uint64_t>(FixtureKey::kCable), tier * 64 + j);
      const double r = f.cable_diameter_m / 2 * (0.7 + 0.6 * uniform01(h));
      const double y = yw - 0.02 - (j + 0.5) * (depth - 0.04) / f.cables_per_tray;
      c.mesh.sweep(frames, circleProfile(cs * y, z + r + 0.002, r, kCableSides), true,
                   tagOf(Material::kCable, SurfaceLabel::kCableOrPipe, kind));
    }
    forEachOnGrid(f.cable_bracket_spacing_m, f.cable_bracket_spacing_m / 2, s0, s1, [&](double s, long) {
      if (!inside(section, s)) return;
      c.mesh.box(levelAt(c.track, s, cs * (yw - depth / 2), z - kBracketHalfHeight_m),
                 Eigen::Vector3d(kBracketHalfWidth_m, depth / 2 + 0.01, kBracketHalfHeight_m), steel, true);
    });
  }

  // Pipe (water main) above the walkway, on brackets.
  if (bore && f.pipe_diameter_m > 0.0) {
    constexpr double kPipeStandOff_m = 0.1;
    const double r = f.pipe_diameter_m / 2, z = f.pipe_height_m;
    const double y = wall(ws, z) - r - kPipeStandOff_m;
    c.mesh.sweep(frames, circleProfile(ws * y, z, r, kPipeSides), true,
                 tagOf(Material::kPipe, SurfaceLabel::kCableOrPipe, kind));
    forEachOnGrid(f.pipe_bracket_spacing_m, f.pipe_bracket_spacing_m / 2, s0, s1, [&](double s, long) {
      if (!inside(section, s)) return;
      const double half = (wall(ws, z - r) - y) / 2;
      c.mesh.box(levelAt(c.track, s, ws * (y + half), z - r - 0.02), Eigen::Vector3d(0.03, half + 0.02, 0.02), steel,
                 true);
    });
  }

  // Lamps: a housing on the wall with a glowing lens facing the track.
  const int ls = sideSign(f.lamp_side);
  forEachOnGrid(f.lamp_spacing_m, f.lamp_spacing_m / 2, s0, s1, [&](double s, long) {
    if (!inside(section, s)) return;
    constexpr double kHalfLength_m = 0.3, kHalfDepth_m = 0.06, kHalfHeight_m = 0.05;
    const double z = f.lamp_height_m, y = wall(ls, z + kHalfHeight_m) - kHalfDepth_m - kWallGap_m;
    c.mesh.box(levelAt(c.track, s, ls * y, z), Eigen::Vector3d(kHalfLength_m, kHalfDepth_m, kHalfHeight_m),
               tagOf(Material::kLampHousing, SurfaceLabel::kOther, kind), true);
    const Eigen::Isometry3d T = wallFacingPose(c.track, s, ls, y - kHalfDepth_m - 0.002, z);
    const SurfaceTag lens = tagOf(Material::kLampLens, SurfaceLabel::kOther, kind);
    const double a = kHalfLength_m - 0.02, b = kHalfHeight_m - 0.01;
    c.mesh.quad(T * Eigen::Vector3d(-a, -b, 0), T * Eigen::Vector3d(a, -b, 0), T * Eigen::Vector3d(a, b, 0),
                T * Eigen::Vector3d(-a, b, 0), lens);
    c.mesh.light(levelAt(c.track, s, ls * (y - 0.25), z).translation(), f.lamp_intensity_cd);
  });

  // Signal boxes: cabinets on the floor by the cable-side wall, near-regular spacing.
  if (bore) {
    forEachOnGrid(f.signal_box_spacing_m, 0.37 * f.signal_box_spacing_m, s0, s1, [&](double s_grid, long k) {
      const std::uint64_t h = counterHash(c.seed, RngStream::kFixture, static_cast<std::uint64_t>(FixtureKey::kSignalBox), k);
      const double s = s_grid + (uniform01(h) - 0.5) * 0.2 * f.signal_box_spacing_m;
      if (!inside(section, s)) return;
      const Eigen::Vector3d half(0.3, 0.2, 0.45);
      const double y = wall(cs, zf + 2 * half.z()) - half.y() - kWallGap_m;
      c.mesh.box(levelAt(c.track, s, cs * y, zf + half.z()), half, tagOf(Material::kDoor, SurfaceLabel::kOther, kind));
    });
  }
}

void buildLinePlates(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const FixtureSpec& f = c.spec.fixtures;
  const SectionKind kind = section.kind;
  const SurfaceTag back = tagOf(Material::kGalvanisedSteel, SurfaceLabel::kOther, kind);
  const int ws = sideSign(f.walkway_side);
  constexpr double kHmWidth_m = 0.45, kHmHeight_m = 0.3;

  // Hectometre marks: the chainage in hectometres, on a post outdoors and a wall plate elsewhere.
  forEachOnGrid(f.hectometre_spacing_m, 0.0, s0, s1, [&](double s, long k) {
    if (!inside(section, s)) return;
    const int number = static_cast<int>(std::lround(s / 100.0));
    if (kind == SectionKind::kOutdoor) {
      constexpr double kPostOffset_m = 2.6, kPostTop_m = 1.0, kTurnToTrack_rad = M_PI / 6;
      const TrackSpec& t = c.spec.track;
      const double base = ballastCribZ(t) - t.ballast_depth_m;
      c.mesh.box(levelAt(c.track, s, ws * kPostOffset_m, (base + kPostTop_m) / 2),
                 Eigen::Vector3d(0.04, 0.04, (kPostTop_m - base) / 2), back);
      // The plate faces the approaching train, turned a little towards the track.
      Eigen::Isometry3d T = levelAt(c.track, s, ws * kPostOffset_m, kPostTop_m + kHmHeight_m / 2);
      const double a = -ws * kTurnToTrack_rad;
      const Eigen::Vector3d normal(-std::cos(a), std::sin(a), 0.0);
      Eigen::Matrix3d R;
      R.col(2) = normal;
      R.col(1) = Eigen::Vector3d::UnitZ();
      R.col(0) = R.col(1).cross(R.col(2));
      T.rotate(R);
      c.mesh.plate(T, kHmWidth_m, kHmHeight_m, Material::kRetroreflective, back, DecalKind::kNumberPlate, number);
      return;
    }
    int side = ws;
    double z = f.walkway_height_m + 0.9;
    if (kind == SectionKind::kStation) {  // on a track-side wall, if there is one
      const StationSpec& st = c.spec.station;
      if (st.platform_side == Side::kBoth) return;
      side = -sideSign(st.platform_side);
      z = 1.8;
    }
    const double y = wallOffsetAt(c.spec, kind, side, z + kHmHeight_m / 2) - 0.03;
    c.mesh.plate(wallFacingPose(c.track, s, side, y, z), kHmWidth_m, kHmHeight_m, Material::kRetroreflective, back,
                 DecalKind::kNumberPlate, number);
  });

  // Numbered signs between the hectometre plates (tunnels).
  if (kind != SectionKind::kShieldTunnel && kind != SectionKind::kBoxTunnel) return;
  forEachOnGrid(f.sign_spacing_m, 0.0, s0, s1, [&](double s, long k) {
    if (!inside(section, s)) return;
    if (f.hectometre_spacing_m > 0 && std::abs(std::remainder(s, f.hectometre_spacing_m)) < 1.0) return;
    const std::uint64_t h = counterHash(c.seed, RngStream::kFixture, static_cast<std::uint64_t>(FixtureKey::kSign), k);
    constexpr double kWidth_m = 0.3, kHeight_m = 0.2;
    const double z = f.walkway_height_m + 0.6;
    const double y = wallOffsetAt(c.spec, kind, ws, z + kHeight_m / 2) - 0.03;
    c.mesh.plate(wallFacingPose(c.track, s, ws, y, z), kWidth_m, kHeight_m, Material::kPaintWhite, back,
                 DecalKind::kNumberPlate, static_cast<int>(10 + h % 90));
  });
}

}  // namespace metroloc::sim
