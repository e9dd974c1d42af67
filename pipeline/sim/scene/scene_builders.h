#pragma once
// The builders of the scene, one per section kind plus the track, the tunnel fixtures and the
// headwalls between sections. Each appends the geometry of the part [s0, s1) of one section that
// lies in the chunk being built; discrete objects belong to the chunk holding their chainage.
#include <cstdint>
#include <functional>

#include "sim/scene/mesh_builder.h"
#include "sim/scene/scene_spec.h"
#include "sim/track_geometry.h"

namespace metroloc::sim {

struct BuildContext {
  const SceneSpec& spec;
  const TrackGeometry& track;
  std::uint64_t seed;
  MeshBuilder& mesh;
};

inline SurfaceTag tagOf(Material material, SurfaceLabel label, SectionKind zone) {
  SurfaceTag tag;
  tag.material = material;
  tag.label = label;
  tag.zone = zone;
  return tag;
}

// Calls fn(s, k) for every s = offset + k * spacing in [s0, s1) (spacing > 0).
void forEachOnGrid(double spacing_m, double offset_m, double s0_m, double s1_m,
                   const std::function<void(double s_m, long k)>& fn);

// A lateral path beside the track: offset y(s) from the centre line and its slope dy/ds.
struct LateralPath {
  std::function<double(double)> y_m;
  std::function<double(double)> dy_ds;
};
LateralPath constantOffset(double y_m);

// A pose on the wall at chainage s, side `sign` (+1 left), |y| = y_abs, height z, facing the
// track (for MeshBuilder::plate: x to the viewer's right, y up, z towards the track).
Eigen::Isometry3d wallFacingPose(const TrackGeometry& track, double s, int sign, double y_abs, double z);

// Two running rails centred on `path`, from s0 to s1.
void buildRails(const BuildContext& c, double s0, double s1, const LateralPath& path, SectionKind zone);
// One rail whose centre line follows `path` (guard rails, diverging rails).
void buildRail(const BuildContext& c, double s0, double s1, const LateralPath& path, SectionKind zone);
// Sleepers (ballast) or twin blocks (slab) with base plates under a track on `path`.
void buildSleepers(const BuildContext& c, double s0, double s1, const LateralPath& path, bool ballast,
                   SectionKind zone);
// The ballast bed of an outdoor track.
void buildBallastBed(const BuildContext& c, double s0, double s1);

void buildShieldTunnel(const BuildContext& c, const SceneSection& section, double s0, double s1);
void buildBoxTunnel(const BuildContext& c, const SceneSection& section, double s0, double s1);
void buildStation(const BuildContext& c, const SceneSection& section, double s0, double s1);
void buildCrossover(const BuildContext& c, const SceneSection& section, double s0, double s1);
void buildOutdoor(const BuildContext& c, const SceneSection& section, double s0, double s1);

// Walkway, cable trays and cables, pipe, lamps, signal boxes, hectometre and numbered plates on
// the walls of a shield or box tunnel (and the lamps, trays and plates of a crossover).
void buildTunnelFixtures(const BuildContext& c, const SceneSection& section, double s0, double s1);
// Hectometre plates or posts and numbered signs of any section kind.
void buildLinePlates(const BuildContext& c, const SceneSection& section, double s0, double s1);

// The face closing the larger cross-section around the smaller one at a section boundary s.
void buildHeadwall(const BuildContext& c, double s, SectionKind before, SectionKind after);

}  // namespace metroloc::sim
