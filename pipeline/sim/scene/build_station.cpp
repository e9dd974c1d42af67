// Underground station: a box with one or two side platforms, edge coping and tactile strip,
// columns, platform screen doors, ceiling luminaires and name boards.
#include <cmath>

#include "sim/scene/counter_rng.h"
#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

namespace {
constexpr double kEndMargin_m = 1.0;        // discrete objects keep this far from the station ends
constexpr double kCopingWidth_m = 0.3;      // plain concrete at the platform edge
constexpr double kTactileWidth_m = 0.3;     // yellow tactile strip behind the coping
constexpr double kDoorHeaderHeight_m = 0.3; // steel box on top of the screen doors
constexpr double kDoorGlassGap_m = 0.05;    // glass starts this far above the platform
}  // namespace

void buildStation(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const StationSpec& st = c.spec.station;
  const SectionKind zone = SectionKind::kStation;
  const double zf = slabTopZ(c.spec.track), zp = st.platform_height_m, zc = st.ceiling_height_m;
  const double e = st.platform_edge_offset_m, back = e + st.platform_width_m;
  const std::vector<Eigen::Isometry3d> frames = posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), true);
  auto tag = [&](Material m, SurfaceLabel l) { return tagOf(m, l, zone); };
  auto inside = [&](double s) { return s >= section.start_m + kEndMargin_m && s < section.end_m - kEndMargin_m; };
  auto at = [&](double s, double y, double z) {
    Eigen::Isometry3d T = levelPose(c.track, s);
    T.translate(Eigen::Vector3d(0, y, z));
    return T;
  };

  double floor_half[2];  // right (index 0) and left
  for (int sign : {-1, 1}) {
    const bool platform = onSide(st.platform_side, sign);
    floor_half[sign > 0] = platform ? e : st.track_wall_offset_m;
    const double extent = platform ? back : st.track_wall_offset_m;
    // The ceiling over this half.
    c.mesh.sweep(frames, {{0.0, zc}, {sign * extent, zc}}, false, tag(Material::kPaintWhite, SurfaceLabel::kWall));
    if (!platform) {
      c.mesh.sweep(frames, {{sign * extent, zf}, {sign * extent, zc}}, false, tag(Material::kConcrete, SurfaceLabel::kWall));
      forEachOnGrid(st.sign_spacing_m, st.sign_spacing_m / 2, s0, s1, [&](double s, long k) {
        if (!inside(s)) return;
        c.mesh.plate(wallFacingPose(c.track, s, sign, extent - 0.03, 2.2), 2.5, 1.0, Material::kPaintWhite,
                     tag(Material::kGalvanisedSteel, SurfaceLabel::kWall), DecalKind::kNameBoard, static_cast<int>(k));
      });
      continue;
    }
    // Platform: face, top in three strips, back wall.
    c.mesh.sweep(frames, {{sign * e, zf}, {sign * e, zp}}, false, tag(Material::kConcrete, SurfaceLabel::kPlatform));
    const double y1 = e + kCopingWidth_m, y2 = y1 + kTactileWidth_m;
    c.mesh.sweep(frames, {{sign * e, zp}, {sign * y1, zp}}, false, tag(Material::kConcrete, SurfaceLabel::kPlatform));
    c.mesh.sweep(frames, {{sign * y1, zp}, {sign * y2, zp}}, false, tag(Material::kPaintYellow, SurfaceLabel::kPlatform));
    c.mesh.sweep(frames, {{sign * y2, zp}, {sign * back, zp}}, false, tag(Material::kTiles, SurfaceLabel::kPlatform));
    c.mesh.sweep(frames, {{sign * back, zp}, {sign * back, zc}}, false, tag(Material::kConcrete, SurfaceLabel::kWall));

    // Columns down the middle of the platform.
    forEachOnGrid(st.column_spacing_m, st.column_spacing_m / 2, s0, s1, [&](double s, long) {
      if (!inside(s)) return;
      const double half = st.column_size_m / 2;
      c.mesh.box(at(s, sign * (e + st.platform_width_m / 2), (zp + zc) / 2), Eigen::Vector3d(half, half, (zc - zp) / 2),
                 tag(Material::kConcrete, SurfaceLabel::kWall));
    });

    // Screen doors: glass between steel posts, a steel header on top.
    if (st.screen_doors) {
      const double y = sign * (e + st.screen_door_setback_m), top = zp + st.screen_door_height_m;
      const double glass_top = top - kDoorHeaderHeight_m;
      c.mesh.sweep(frames, {{y, zp + kDoorGlassGap_m}, {y, glass_top}}, false, tag(Material::kGlass, SurfaceLabel::kPlatform));
      c.mesh.sweep(frames, {{y - 0.1, glass_top}, {y + 0.1, glass_top}, {y + 0.1, top}, {y - 0.1, top}}, true,
                   tag(Material::kGalvanisedSteel, SurfaceLabel::kPlatform));
      forEachOnGrid(st.screen_door_panel_m, section.start_m, s0, s1, [&](double s, long) {
        if (!inside(s)) return;
        c.mesh.box(at(s, y, (zp + glass_top) / 2), Eigen::Vector3d(0.05, 0.05, (glass_top - zp) / 2),
                   tag(Material::kGalvanisedSteel, SurfaceLabel::kPlatform));
      });
    }

    // Name boards on the back wall.
    forEachOnGrid(st.sign_spacing_m, st.sign_spacing_m / 2, s0, s1, [&](double s, long k) {
      if (!inside(s)) return;
      c.mesh.plate(wallFacingPose(c.track, s, sign, back - 0.03, zp + 2.2), 2.0, 0.5, Material::kPaintWhite,
                   tag(Material::kGalvanisedSteel, SurfaceLabel::kWall), DecalKind::kNameBoard, static_cast<int>(k));
    });
  }
  c.mesh.sweep(frames, {{-floor_half[0] - 0.02, zf}, {floor_half[1] + 0.02, zf}}, false,
               tag(Material::kSlabConcrete, SurfaceLabel::kSleeperOrBed));

  // Ceiling luminaires: a row above the track and one above each platform.
  std::vector<double> rows = {0.0};
  for (int sign : {-1, 1})
    if (onSide(st.platform_side, sign)) rows.push_back(sign * (e + 0.35 * st.platform_width_m));
  forEachOnGrid(st.light_spacing_m, st.light_spacing_m / 2, s0, s1, [&](double s, long) {
    if (!inside(s)) return;
    for (double y : rows) {
      constexpr double kHalfLength_m = 0.6, kHalfWidth_m = 0.15, kHalfHeight_m = 0.04;
      c.mesh.box(at(s, y, zc - kHalfHeight_m), Eigen::Vector3d(kHalfLength_m, kHalfWidth_m, kHalfHeight_m),
                 tag(Material::kLampHousing, SurfaceLabel::kOther), false);
      const double z = zc - 2 * kHalfHeight_m - 0.002, a = kHalfLength_m - 0.02, b = kHalfWidth_m - 0.02;
      const Eigen::Isometry3d T = at(s, y, z);
      c.mesh.quad(T * Eigen::Vector3d(-a, -b, 0), T * Eigen::Vector3d(-a, b, 0), T * Eigen::Vector3d(a, b, 0),
                  T * Eigen::Vector3d(a, -b, 0), tag(Material::kLampLens, SurfaceLabel::kOther));
      c.mesh.light(at(s, y, zc - 0.2).translation(), st.light_intensity_cd);
    }
  });
}

}  // namespace metroloc::sim
