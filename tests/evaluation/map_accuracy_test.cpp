// Map accuracy and completeness against the simulator's scene, with maps of known quality: points
// sampled on the true surfaces, with Gaussian noise, with far outliers, and of one label only.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "evaluation/map_accuracy.h"
#include "sim/scene/surface_sampling.h"
#include "../sim_scene/test_scenes.h"
#include "../sim_scene/test_tracks.h"

using namespace metroloc;
using namespace metroloc::evaluation;
using sim::testing::StraightTrack;

namespace {

struct TunnelFixture {
  StraightTrack track{400.0};
  sim::SceneSpec spec = sim::testing::singleSection(sim::SectionKind::kShieldTunnel, 50, 350);
  sim::SceneWindow scene{spec, track, 7};

  // The LiDAR every metre from s0 to s1, as the simulated rig holds it (1.6 m up, pitched 4 deg down).
  LidarViews views(double s0, double s1) const {
    LidarViews v;
    for (double s = s0; s <= s1; s += 1.0) v.T_world_lidar.push_back(sim::testing::sensorOnTrack(track, s, 1.6, 0.14));
    return v;
  }
  // Points on the true surfaces between chainage s0 and s1 (x, on this track), `density` per m^2,
  // of one label or all.
  std::vector<Eigen::Vector3d> surfacePoints(double s0, double s1, double density, int label = -1) {
    scene.prepare(s0, s1);
    std::vector<Eigen::Vector3d> p;
    for (int k : scene.loadedChunks())
      for (const auto& q : sim::sampleSurfaces(*scene.chunk(k), density, 1000 + k))
        if ((label < 0 || static_cast<int>(q.tag.label) == label) && q.point_world.x() >= s0 && q.point_world.x() < s1)
          p.push_back(q.point_world);
    return p;
  }
};

}  // namespace

TEST(MapAccuracy, PointsOnTheSurfacesAreExactAndComplete) {
  TunnelFixture f;
  const auto map = f.surfacePoints(95, 175, 1200.0);  // 3 cm apart on average
  MapAccuracyConfig config;
  const MapAccuracy a = mapAccuracy(map, f.scene, f.views(120, 150), config);
  EXPECT_EQ(a.points, map.size());
  EXPECT_EQ(a.points_beyond_search, 0u);
  ASSERT_TRUE(a.median_m && a.p99_m && a.max_m);
  EXPECT_LT(*a.p99_m, 1e-4);  // on the triangles, to float precision
  EXPECT_NEAR(a.chainage_begin_m, 100.0, 0.5);
  EXPECT_NEAR(a.chainage_end_m, 170.0, 0.5);
  // Every surface the LiDAR could see between 120 and 170 m has map points within 5 cm.
  EXPECT_GT(a.visible_samples, 5000u);
  EXPECT_GT(a.completeness, 0.99);
  // Not every sampled surface counts: some are out of view, out of reach or hidden.
  EXPECT_LT(a.visible_samples, a.samples * 0.8);
  // Visible area: about the inside of the tunnel over the 50 m the LiDAR looked at, give or take.
  EXPECT_GT(a.visible_area_m2, 300.0);
  EXPECT_LT(a.visible_area_m2, 1500.0);
}

TEST(MapAccuracy, GaussianNoiseGivesHalfNormalDistances) {
  TunnelFixture f;
  // Lining points only (flat cells), each moved by isotropic Gaussian noise of 1 cm per axis: the
  // distance to a plane is |n . e|, half-normal with sigma 1 cm: median 0.674, p95 1.960, p99 2.576 cm.
  auto map = f.surfacePoints(100, 200, 200.0, static_cast<int>(sim::SurfaceLabel::kWall));
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.01);
  for (auto& p : map) p += Eigen::Vector3d(n(rng), n(rng), n(rng));
  const MapAccuracy a = mapAccuracy(map, f.scene, f.views(120, 150), MapAccuracyConfig{});
  ASSERT_TRUE(a.median_m && a.p95_m && a.p99_m);
  EXPECT_NEAR(*a.median_m, 0.00674, 0.0004);
  EXPECT_NEAR(*a.p95_m, 0.0196, 0.0012);
  EXPECT_NEAR(*a.p99_m, 0.02576, 0.002);
  EXPECT_NEAR(a.mean_m, 0.01 * std::sqrt(2.0 / M_PI), 0.0005);
  // The histogram (2 mm bins up to the 0.5 m search): every point counted once, the half-normal's
  // share in the first bin (|e| < 2 mm: erf(0.2 / sqrt 2) = 15.9 %) and nothing beyond 6 sigma.
  ASSERT_EQ(a.histogram.size(), 250u);
  std::size_t total = 0;
  for (std::size_t c : a.histogram) total += c;
  EXPECT_EQ(total, a.points);
  EXPECT_NEAR(static_cast<double>(a.histogram[0]) / a.points, 0.1585, 0.01);
  for (std::size_t i = 30; i < a.histogram.size(); ++i) EXPECT_EQ(a.histogram[i], 0u) << "bin " << i;
}

TEST(MapAccuracy, FarPointsAndPartialMaps) {
  TunnelFixture f;
  auto map = f.surfacePoints(95, 175, 1200.0, static_cast<int>(sim::SurfaceLabel::kWall));
  const std::size_t on = map.size();
  // 2 % outliers 1 m inside the tunnel axis region: no surface within the 0.5 m search.
  for (std::size_t i = 0; i < on / 50; ++i) map.push_back(Eigen::Vector3d(100.0 + 0.001 * i, 0.0, 1.6));
  const MapAccuracy a = mapAccuracy(map, f.scene, f.views(120, 150), MapAccuracyConfig{});
  EXPECT_EQ(a.points_beyond_search, on / 50);
  ASSERT_FALSE(a.histogram.empty());
  EXPECT_EQ(a.histogram[0], on);  // the outliers are not in the histogram
  ASSERT_TRUE(a.median_m && a.p95_m);
  EXPECT_LT(*a.p95_m, 1e-4);
  EXPECT_FALSE(a.p99_m.has_value());  // falls on the outliers: unknown, not a number
  EXPECT_FALSE(a.max_m.has_value());
  // Only the lining is mapped: the lining is complete, the track and the fixtures are not.
  const auto wall = static_cast<std::size_t>(sim::SurfaceLabel::kWall);
  const auto bed = static_cast<std::size_t>(sim::SurfaceLabel::kSleeperOrBed);
  EXPECT_GT(static_cast<double>(a.covered_by_label[wall]) / a.visible_by_label[wall], 0.99);
  EXPECT_GT(a.visible_by_label[bed], 1000u);
  EXPECT_LT(static_cast<double>(a.covered_by_label[bed]) / a.visible_by_label[bed], 0.1);
  EXPECT_LT(a.completeness, 0.9);
  EXPECT_GT(a.completeness, 0.3);
}

TEST(MapAccuracy, AnEmptyMapCoversNothingAndBadConfigsThrow) {
  TunnelFixture f;
  const MapAccuracy a = mapAccuracy({}, f.scene, f.views(120, 130), MapAccuracyConfig{});
  EXPECT_EQ(a.points, 0u);
  EXPECT_FALSE(a.median_m.has_value());
  EXPECT_GT(a.visible_samples, 0u);
  EXPECT_EQ(a.covered_samples, 0u);
  EXPECT_EQ(a.completeness, 0.0);
  MapAccuracyConfig bad;
  bad.reach_m = 0;
  EXPECT_THROW(mapAccuracy({}, f.scene, f.views(120, 130), bad), std::invalid_argument);
  EXPECT_THROW(mapAccuracy({}, f.scene, LidarViews{}, MapAccuracyConfig{}), std::invalid_argument);
}
