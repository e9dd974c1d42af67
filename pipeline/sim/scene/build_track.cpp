// Rails, sleepers or twin blocks with base plates, and the ballast bed.
#include <cmath>

#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

void forEachOnGrid(double spacing, double offset, double s0, double s1, const std::function<void(double, long)>& fn) {
  if (!(spacing > 0.0) || !(s1 > s0)) return;
  for (long k = static_cast<long>(std::ceil((s0 - offset) / spacing)); ; ++k) {
    const double s = offset + k * spacing;
    if (s < s0) continue;
    if (s >= s1) break;
    fn(s, k);
  }
}

LateralPath constantOffset(double y) {
  return {[y](double) { return y; }, [](double) { return 0.0; }};
}

namespace {

// Track frame at s moved sideways onto the path and turned along it.
Eigen::Isometry3d pathPose(const TrackGeometry& track, const LateralPath& path, double s) {
  Eigen::Isometry3d T = trackPose(track, s);
  T.translate(Eigen::Vector3d(0.0, path.y_m(s), 0.0));
  T.rotate(Eigen::AngleAxisd(std::atan(path.dy_ds(s)), Eigen::Vector3d::UnitZ()));
  return T;
}

std::vector<Eigen::Isometry3d> pathPoses(const BuildContext& c, double s0, double s1, const LateralPath& path) {
  std::vector<Eigen::Isometry3d> poses;
  for (double s : chainageSamples(s0, s1, c.spec.sweep_step_m)) poses.push_back(pathPose(c.track, path, s));
  return poses;
}

LateralPath shifted(const LateralPath& path, double dy) {
  return {[path, dy](double s) { return path.y_m(s) + dy; }, path.dy_ds};
}

}  // namespace

void buildRail(const BuildContext& c, double s0, double s1, const LateralPath& path, SectionKind zone) {
  if (!(s1 > s0)) return;
  const std::vector<Eigen::Vector2d> profile = railProfile(c.spec.track);
  // railProfile: 0..9 left flank up, 10 crown, 11..20 right flank down; 7..13 is the head top.
  const std::vector<Eigen::Vector2d> head(profile.begin() + 7, profile.begin() + 14);
  std::vector<Eigen::Vector2d> body(profile.begin() + 13, profile.end());
  body.insert(body.end(), profile.begin(), profile.begin() + 8);
  const std::vector<Eigen::Isometry3d> poses = pathPoses(c, s0, s1, path);
  c.mesh.sweep(poses, head, false, tagOf(Material::kRailHead, SurfaceLabel::kRail, zone));
  c.mesh.sweep(poses, body, false, tagOf(Material::kRailSteel, SurfaceLabel::kRail, zone));
}

void buildRails(const BuildContext& c, double s0, double s1, const LateralPath& path, SectionKind zone) {
  const double rc = railCentreOffset(c.spec.track);
  buildRail(c, s0, s1, shifted(path, rc), zone);
  buildRail(c, s0, s1, shifted(path, -rc), zone);
}

void buildSleepers(const BuildContext& c, double s0, double s1, const LateralPath& path, bool ballast,
                   SectionKind zone) {
  const TrackSpec& t = c.spec.track;
  const double top = sleeperTopZ(t), rc = railCentreOffset(t);
  constexpr double kBuried_m = 0.15;          // sleeper and block depth hidden below the bed
  constexpr double kPlateLength_m = 0.36;     // base plate across the track
  constexpr double kPlateWidth_m = 0.18;      // base plate along the track
  const SurfaceTag concrete = tagOf(Material::kSleeperConcrete, SurfaceLabel::kSleeperOrBed, zone);
  const SurfaceTag plate = tagOf(Material::kGalvanisedSteel, SurfaceLabel::kSleeperOrBed, zone);
  forEachOnGrid(t.sleeper_spacing_m, t.sleeper_spacing_m / 2, s0, s1, [&](double s, long) {
    const Eigen::Isometry3d T = pathPose(c.track, path, s);
    if (ballast) {
      const double h = (t.sleeper_exposed_height_m + kBuried_m) / 2;
      c.mesh.box(T * Eigen::Translation3d(0, 0, top - h), Eigen::Vector3d(t.sleeper_width_m / 2, t.sleeper_length_m / 2, h),
                 concrete);
    } else {
      const double bottom = slabTopZ(t) - kBuried_m, h = (top - bottom) / 2;
      for (int sign : {-1, 1})
        c.mesh.box(T * Eigen::Translation3d(0, sign * rc, top - h),
                   Eigen::Vector3d(t.block_width_m / 2, t.block_length_m / 2, h), concrete);
    }
    if (t.rail_seat_height_m > 0.0)
      for (int sign : {-1, 1})
        c.mesh.box(T * Eigen::Translation3d(0, sign * rc, top + t.rail_seat_height_m / 2),
                   Eigen::Vector3d(kPlateWidth_m / 2, kPlateLength_m / 2, t.rail_seat_height_m / 2), plate);
  });
}

void buildBallastBed(const BuildContext& c, double s0, double s1) {
  const TrackSpec& t = c.spec.track;
  const double crib = ballastCribZ(t), sh = t.ballast_shoulder_half_width_m;
  const double toe = sh + t.ballast_depth_m * t.ballast_slope, foot = crib - t.ballast_depth_m;
  const std::vector<Eigen::Vector2d> profile = {{-toe, foot}, {-sh, crib}, {sh, crib}, {toe, foot}};
  c.mesh.sweep(posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), false), profile, false,
               tagOf(Material::kBallast, SurfaceLabel::kSleeperOrBed, SectionKind::kOutdoor));
}

}  // namespace metroloc::sim
