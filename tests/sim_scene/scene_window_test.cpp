// The scene built in chunks and its queries: chunk determinism and independence, nearest-surface
// distances against known geometry and against brute force, labels of surfaces where they are
// known, headwalls and crossovers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "sim/scene/closest_point.h"
#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_window.h"
#include "sim/scene/surface_sampling.h"
#include "sim/scene/track_frames.h"
#include "test_scenes.h"
#include "test_tracks.h"

namespace metroloc::sim {
namespace {

using testing::CircularTrack;
using testing::singleSection;
using testing::StraightTrack;

Eigen::Vector3d atTrack(const TrackGeometry& track, double s, double y, double z, bool level = true) {
  return (level ? levelPose(track, s) : trackPose(track, s)) * Eigen::Vector3d(0, y, z);
}

RayHit castDown(const SceneWindow& scene, const Eigen::Vector3d& from) {
  return scene.castRay(from, -Eigen::Vector3f::UnitZ(), 100.0f);
}

TEST(SceneChunk, IsDeterministicAndIndependentOfOtherChunks) {
  const CircularTrack track(400, 300, 0.03);
  const SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 20, 380);
  const SceneChunk a = buildSceneChunk(spec, track, 7, 3);
  buildSceneChunk(spec, track, 7, 2);  // building another chunk first changes nothing
  const SceneChunk b = buildSceneChunk(spec, track, 7, 3);
  ASSERT_GT(a.triangles.size(), 10000u);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_EQ(0, std::memcmp(a.vertices.data(), b.vertices.data(), a.vertices.size() * sizeof(a.vertices[0])));
  EXPECT_EQ(0, std::memcmp(a.triangles.data(), b.triangles.data(), a.triangles.size() * sizeof(a.triangles[0])));
  // Another seed rotates the bolt pockets: same kind of scene, different details.
  const SceneChunk c = buildSceneChunk(spec, track, 8, 3);
  EXPECT_FALSE(c.vertices.size() == a.vertices.size() &&
               std::memcmp(a.vertices.data(), c.vertices.data(), a.vertices.size() * sizeof(a.vertices[0])) == 0);
}

TEST(SceneWindow, KeepsOnlyTheChunksOfTheRange) {
  const StraightTrack track(5200);
  SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 60, 5200);
  SceneWindow scene(spec, track, 1);
  scene.prepare(1000, 1150);
  EXPECT_EQ(scene.loadedChunks(), (std::vector<int>{19, 20, 21, 22, 23}));  // 1000 - overhang is in chunk 19
  const std::size_t triangles = scene.triangleCount();
  scene.prepare(4000, 4150);
  EXPECT_EQ(scene.loadedChunks(), (std::vector<int>{79, 80, 81, 82, 83}));
  EXPECT_NEAR(static_cast<double>(scene.triangleCount()), static_cast<double>(triangles), 0.1 * triangles);
  // Nothing of the first range is left: a ray there finds nothing.
  EXPECT_FALSE(scene.castRay({1050, 0, 1.6}, Eigen::Vector3f::UnitZ(), 10).hit());
  EXPECT_TRUE(scene.castRay({4050, 0, 1.6}, Eigen::Vector3f::UnitZ(), 10).hit());
}

TEST(SceneWindow, RaysDownHitTheTrack) {
  for (SectionKind kind : {SectionKind::kShieldTunnel, SectionKind::kBoxTunnel, SectionKind::kStation,
                           SectionKind::kOutdoor, SectionKind::kCrossover}) {
    SCOPED_TRACE(sectionKindName(kind));
    const CircularTrack track(300, 300, 0.03);
    const SceneSpec spec = singleSection(kind, 50, 250);
    SceneWindow scene(spec, track, 3);
    scene.prepare(100, 200);
    const double rc = railCentreOffset(spec.track);
    int on_rail = 0, on_bed = 0;
    for (double s = 110; s < 190; s += 0.37) {
      // On the crown of each rail: the rail, its top at the track frame's z = 0.
      for (int sign : {-1, 1}) {
        const RayHit hit = castDown(scene, atTrack(track, s, sign * rc, 1.5, false));
        ASSERT_TRUE(hit.hit());
        EXPECT_EQ(hit.tag.label, SurfaceLabel::kRail);
        EXPECT_NEAR(hit.distance_m, 1.5, 0.01);  // the ray is vertical, the track frame pitched by 3 %
        on_rail += hit.tag.label == SurfaceLabel::kRail;
      }
      // Between the rails: sleepers (outdoors) or the slab.
      const RayHit mid = castDown(scene, atTrack(track, s, 0.0, 1.5, false));
      ASSERT_TRUE(mid.hit());
      // (in a crossover the diagonal's rails run between the straight ones)
      if (kind != SectionKind::kCrossover) {
        EXPECT_EQ(mid.tag.label, SurfaceLabel::kSleeperOrBed);
      }
      on_bed += mid.tag.label == SurfaceLabel::kSleeperOrBed;
    }
    EXPECT_GT(on_rail, 400);
    EXPECT_GT(on_bed, 200);
  }
}

TEST(SceneWindow, RaysHitWallsPlatformsAndCeilingsWhereTheyAre) {
  const StraightTrack track(300);
  {
    const SceneSpec spec = singleSection(SectionKind::kStation, 50, 250);
    SceneWindow scene(spec, track, 3);
    scene.prepare(100, 200);
    const StationSpec& st = spec.station;
    // Down onto the platform (between the screen doors and the columns).
    const RayHit platform = castDown(scene, {150.3, st.platform_edge_offset_m + 1.0, 3.0});
    ASSERT_TRUE(platform.hit());
    EXPECT_EQ(platform.tag.label, SurfaceLabel::kPlatform);
    EXPECT_NEAR(platform.distance_m, 3.0 - st.platform_height_m, 1e-4);
    // Sideways at the track-side wall (no platform on the right).
    const RayHit wall = scene.castRay({150.3, 0, 3.0}, -Eigen::Vector3f::UnitY(), 20);
    ASSERT_TRUE(wall.hit());
    EXPECT_EQ(wall.tag.label, SurfaceLabel::kWall);
    EXPECT_NEAR(wall.distance_m, st.track_wall_offset_m, 1e-4);
  }
  {
    const SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 50, 250);
    SceneWindow scene(spec, track, 3);
    scene.prepare(100, 200);
    const ShieldTunnelSpec& sh = spec.shield;
    // Up from the axis in the middle of rings (no grooves, no pockets there): the lining.
    for (double s = 50 + 34.5 * sh.ring_width_m; s < 200; s += sh.ring_width_m) {
      const RayHit up = scene.castRay({s, 0, sh.axis_height_m}, Eigen::Vector3f::UnitZ(), 20);
      ASSERT_TRUE(up.hit());
      EXPECT_EQ(up.tag.label, SurfaceLabel::kWall);
      EXPECT_NEAR(up.distance_m, sh.inner_diameter_m / 2, 1e-3);
    }
  }
}

TEST(SceneWindow, DistanceToSurfaceMatchesKnownGeometry) {
  const StraightTrack track(300);
  {
    const SceneSpec spec = singleSection(SectionKind::kBoxTunnel, 50, 250);
    SceneWindow scene(spec, track, 5);
    scene.prepare(100, 200);
    const double ceiling = spec.box.ceiling_height_m;
    for (double s = 101; s < 200; s += 7.3) {
      const std::optional<SurfacePoint> top = scene.nearestSurface({s, 0.2, ceiling - 0.6}, 2.0);
      ASSERT_TRUE(top);
      EXPECT_NEAR(top->distance_m, 0.6, 1e-4);
      EXPECT_EQ(top->tag.label, SurfaceLabel::kWall);
      EXPECT_NEAR(top->closest_world.z(), ceiling, 1e-4);
      // Just above the slab between the rails.
      const double floor = slabTopZ(spec.track);
      EXPECT_NEAR(scene.distanceToSurface({s, 0.0, floor + 0.1}, 1.0), 0.1, 1e-4);
      // Nothing within a small radius: infinity.
      EXPECT_TRUE(std::isinf(scene.distanceToSurface({s, 0.2, ceiling - 0.6}, 0.5)));
    }
  }
  {
    const CircularTrack track_c(300, 300, 0.03);
    const SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 50, 250);
    SceneWindow scene(spec, track_c, 5);
    scene.prepare(100, 200);
    const ShieldTunnelSpec& sh = spec.shield;
    // 0.3 m below the crown, mid-ring: 0.3 m, less the sagitta of the flat lining cells.
    const double sagitta = sh.cell_arc_m * sh.cell_arc_m / (8 * sh.inner_diameter_m / 2);
    for (double s = 50 + 34.5 * sh.ring_width_m; s < 200; s += 3 * sh.ring_width_m) {  // mid-ring
      const double d = scene.distanceToSurface(atTrack(track_c, s, 0.0, sh.axis_height_m + sh.inner_diameter_m / 2 - 0.3), 1.0);
      EXPECT_GT(d, 0.3 - sagitta - 1e-4);
      EXPECT_LT(d, 0.3 + 1e-4);
    }
  }
}

TEST(SceneWindow, NearestSurfaceAgreesWithBruteForce) {
  const CircularTrack track(200, 300, 0.03);
  SceneSpec spec = singleSection(SectionKind::kStation, 30, 170);
  SceneWindow scene(spec, track, 9);
  scene.prepare(95, 105);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> s(96, 104), y(-3, 8), z(-0.5, 5);
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d p = atTrack(track, s(rng), y(rng), z(rng));
    double brute = std::numeric_limits<double>::infinity();
    for (int k : scene.loadedChunks()) {
      const SceneChunk& chunk = *scene.chunk(k);
      for (const auto& t : chunk.triangles) {
        const Eigen::Vector3d q = closestPointOnTriangle(p, chunk.vertexWorld(t[0]), chunk.vertexWorld(t[1]),
                                                         chunk.vertexWorld(t[2]));
        brute = std::min(brute, (q - p).norm());
      }
    }
    EXPECT_NEAR(scene.distanceToSurface(p, 10.0), brute, 1e-5) << p.transpose();
  }
}

TEST(SceneWindow, PortalFacesTheApproach) {
  const StraightTrack track(300);
  const SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 150, 300);
  SceneWindow scene(spec, track, 1);
  scene.prepare(100, 200);
  const ShieldTunnelSpec& sh = spec.shield;
  // Above the bore the ray meets the portal at the section start; on the axis it enters the tunnel.
  const RayHit face = scene.castRay({120, 0, sh.axis_height_m + sh.inner_diameter_m / 2 + 1.0}, Eigen::Vector3f::UnitX(), 200);
  ASSERT_TRUE(face.hit());
  EXPECT_NEAR(face.distance_m, 30.0, 1e-4);
  EXPECT_EQ(face.tag.label, SurfaceLabel::kWall);
  const RayHit bore = scene.castRay({120, 0, sh.axis_height_m}, Eigen::Vector3f::UnitX(), 200);
  EXPECT_TRUE(!bore.hit() || bore.distance_m > 31.0);
}

TEST(SceneWindow, CrossoverHasTheOtherTrackAndGuardRails) {
  const StraightTrack track(300);
  const SceneSpec spec = singleSection(SectionKind::kCrossover, 50, 250);
  SceneWindow scene(spec, track, 1);
  scene.prepare(50, 250);
  const CrossoverSpec& x = spec.crossover;
  const double rc = railCentreOffset(spec.track), y1 = crossoverTrackOffset(x, 1);
  // The parallel track's rails at its own offset, everywhere along the section.
  for (double s = 55; s < 245; s += 9.1) {
    const RayHit hit = castDown(scene, {s, y1 + rc, 1.5});
    ASSERT_TRUE(hit.hit());
    EXPECT_EQ(hit.tag.label, SurfaceLabel::kRail);
  }
  // Guard rails lie inside the running rails only around the frogs.
  const double inset = rc - spec.track.rail_head_width_m - x.guard_rail_flangeway_m;
  int guard_hits = 0, far_hits = 0;
  for (double s = 51; s < 249; s += 0.25) {
    const RayHit hit = castDown(scene, {s, -inset, 1.5});
    const bool rail = hit.hit() && hit.tag.label == SurfaceLabel::kRail && hit.distance_m < 1.51;
    if (s > 120 && s < 180) guard_hits += rail;
    else far_hits += rail;
  }
  EXPECT_GT(guard_hits, 0.8 * x.guard_rail_length_m / 0.25);
  EXPECT_EQ(far_hits, 0);
}

TEST(SurfaceSampling, SpreadsPointsOverTheSurfacesByArea) {
  const CircularTrack track(200, 300, 0.03);
  const SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 20, 180);
  SceneWindow scene(spec, track, 4);
  scene.prepare(60, 90);
  for (int k : scene.loadedChunks()) {
    const SceneChunk& chunk = *scene.chunk(k);
    for (std::uint64_t seed : {1, 2}) {
      const double density = 20.0;
      const std::vector<SurfaceSample> samples = sampleSurfaces(chunk, density, seed);
      const double expected = surfaceArea(chunk) * density;
      EXPECT_NEAR(static_cast<double>(samples.size()), expected, 4 * std::sqrt(expected));
      for (std::size_t i = 0; i < samples.size(); i += 97)
        EXPECT_LT(scene.distanceToSurface(samples[i].point_world, 0.01), 1e-4);
      // The share of wall samples is the share of wall area.
      double wall_area = 0;
      for (std::size_t t = 0; t < chunk.triangles.size(); ++t) {
        if (chunk.tags[t].label != SurfaceLabel::kWall) continue;
        const auto& tri = chunk.triangles[t];
        wall_area += 0.5 * (chunk.vertexWorld(tri[1]) - chunk.vertexWorld(tri[0]))
                               .cross(chunk.vertexWorld(tri[2]) - chunk.vertexWorld(tri[0]))
                               .norm();
      }
      const double walls = std::count_if(samples.begin(), samples.end(),
                                         [](const SurfaceSample& s) { return s.tag.label == SurfaceLabel::kWall; });
      EXPECT_NEAR(walls, wall_area * density, 4 * std::sqrt(wall_area * density));
    }
  }
}

TEST(SceneSpec, ValidationNamesTheField) {
  SceneSpec spec = singleSection(SectionKind::kStation, 100, 50);
  EXPECT_EQ(validateSceneSpec(spec).rfind("sections[0].end_m:", 0), 0u) << validateSceneSpec(spec);
  spec = singleSection(SectionKind::kStation, 0, 50);
  spec.shield.inner_diameter_m = -1;
  EXPECT_EQ(validateSceneSpec(spec).rfind("shield.inner_diameter_m:", 0), 0u) << validateSceneSpec(spec);
  spec.shield.inner_diameter_m = 5.4;
  EXPECT_EQ(validateSceneSpec(spec), "");
  spec.sections.push_back({SectionKind::kShieldTunnel, 40, 90});
  EXPECT_EQ(validateSceneSpec(spec).rfind("sections[1].start_m:", 0), 0u) << validateSceneSpec(spec);
  EXPECT_THROW(SceneWindow(spec, StraightTrack(100), 1), std::invalid_argument);
}

TEST(SceneSpec, SectionsCoveringFillsGapsWithOutdoor) {
  SceneSpec spec;
  spec.sections = {{SectionKind::kShieldTunnel, 60, 200}, {SectionKind::kStation, 250, 380}};
  const std::vector<SceneSection> pieces = sectionsCovering(spec, 300);
  ASSERT_EQ(pieces.size(), 4u);
  EXPECT_EQ(pieces[0].kind, SectionKind::kOutdoor);
  EXPECT_EQ(pieces[0].end_m, 60);
  EXPECT_EQ(pieces[2].kind, SectionKind::kOutdoor);
  EXPECT_EQ(pieces[3].kind, SectionKind::kStation);
  EXPECT_EQ(pieces[3].end_m, 300);
  EXPECT_EQ(sectionKindAt(spec, 220), SectionKind::kOutdoor);
  EXPECT_EQ(sectionKindAt(spec, 260), SectionKind::kStation);
}

}  // namespace
}  // namespace metroloc::sim
