// Open-air approach: formation on an embankment over flat ground, overhead line masts. The ballast
// bed, sleepers and rails are built with every outdoor section by the track builder.
#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

void buildOutdoor(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const OutdoorSpec& o = c.spec.outdoor;
  const TrackSpec& t = c.spec.track;
  const SectionKind zone = SectionKind::kOutdoor;
  const double formation = ballastCribZ(t) - t.ballast_depth_m, ground = formation - o.embankment_height_m;
  const double fw = o.formation_half_width_m, toe = fw + o.embankment_height_m * o.embankment_slope;
  const double gw = std::max(o.ground_half_width_m, toe + 1.0);
  const std::vector<Eigen::Isometry3d> frames = posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), true);
  c.mesh.sweep(frames, {{-fw, formation}, {fw, formation}}, false, tagOf(Material::kSoil, SurfaceLabel::kOther, zone));
  for (int sign : {-1, 1})
    c.mesh.sweep(frames, {{sign * fw, formation}, {sign * toe, ground}, {sign * gw, ground}}, false,
                 tagOf(Material::kGrass, SurfaceLabel::kOther, zone));

  // Overhead line masts with a cantilever arm over the track.
  const int ms = sideSign(o.mast_side);
  constexpr double kMastHalf_m = 0.15, kArmHalf_m = 0.05, kArmBelowTop_m = 0.8, kEndMargin_m = 1.0;
  forEachOnGrid(o.mast_spacing_m, o.mast_spacing_m / 2, s0, s1, [&](double s, long) {
    if (s < section.start_m + kEndMargin_m || s >= section.end_m - kEndMargin_m) return;
    const SurfaceTag steel = tagOf(Material::kGalvanisedSteel, SurfaceLabel::kOther, zone);
    Eigen::Isometry3d T = levelPose(c.track, s);
    c.mesh.box(T * Eigen::Translation3d(0, ms * o.mast_offset_m, (formation + o.mast_height_m) / 2),
               Eigen::Vector3d(kMastHalf_m, kMastHalf_m, (o.mast_height_m - formation) / 2), steel);
    c.mesh.box(T * Eigen::Translation3d(0, ms * o.mast_offset_m / 2, o.mast_height_m - kArmBelowTop_m),
               Eigen::Vector3d(kArmHalf_m, o.mast_offset_m / 2, kArmHalf_m), steel, true);
  });
}

}  // namespace metroloc::sim
