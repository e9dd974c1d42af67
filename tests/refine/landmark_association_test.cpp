// Landmark association: the same plane, rail piece or edge seen from several keyframes becomes one
// landmark; an observation off its landmark is dropped; too few views make no landmark; keyframes
// are every frame in motion and one a second at rest.
#include <random>

#include <gtest/gtest.h>

#include "refine/landmark_association.h"

namespace metroloc::refine {
namespace {

// Points of a patch around `centre` spanned by a, b (world), seen from pose T (stored in its frame).
lidar::PointCluster patch(const Eigen::Isometry3d& T, const Eigen::Vector3d& centre, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, double noise, std::mt19937& rng, int n = 60) {
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::normal_distribution<double> e(0.0, noise);
  const Eigen::Vector3d normal = a.cross(b).normalized();
  lidar::PointCluster c;
  for (int i = 0; i < n; ++i) c.add(T.inverse() * (centre + a * u(rng) + b * u(rng) + normal * e(rng)));
  return c;
}

std::vector<Eigen::Isometry3d> posesAlongX(int n, double step) {
  std::vector<Eigen::Isometry3d> T(n, Eigen::Isometry3d::Identity());
  for (int k = 0; k < n; ++k) T[k].translation() = Eigen::Vector3d(step * k, 0.0, 0.0);
  return T;
}

TEST(LandmarkAssociation, OnePlaneSeenFromFiveKeyframesIsOneLandmark) {
  std::mt19937 rng(1);
  const auto T = posesAlongX(5, 1.0);
  std::vector<FrameFeatures> f(5);
  // A 0.4 m patch of wall inside one 0.5 m voxel, and one inside another voxel.
  for (int k = 0; k < 5; ++k) {
    f[k].planes.push_back(patch(T[k], {3.25, 2.25, 1.25}, {0.4, 0, 0}, {0, 0, 0.4}, 0.002, rng));
    f[k].planes.push_back(patch(T[k], {3.25, 2.25, 0.75}, {0.4, 0, 0}, {0, 0, 0.4}, 0.002, rng));
  }
  RefineConfig cfg;
  const auto a = associateLandmarks(T, f, cfg);
  ASSERT_EQ(a.planes.size(), 2u);
  for (const auto& p : a.planes) {
    EXPECT_EQ(p.observations.size(), 5u);
    EXPECT_NEAR(std::abs(p.normal.y()), 1.0, 1e-3);
    EXPECT_NEAR(std::abs(p.normal.dot(Eigen::Vector3d(3.25, 2.25, 1.0)) + p.d), 0.0, 0.005);
    EXPECT_LT(p.thickness_m, 0.004);
  }
  EXPECT_NEAR(medianPlaneThickness(T, f, a.planes), 0.002, 0.001);
}

TEST(LandmarkAssociation, AnObservationOffThePlaneIsAnOutlierAndTooFewViewsMakeNoLandmark) {
  std::mt19937 rng(2);
  const auto T = posesAlongX(6, 1.0);
  std::vector<FrameFeatures> f(6);
  for (int k = 0; k < 6; ++k) {
    // The same voxel, but one keyframe's cluster is turned 30 degrees: not this plane.
    const Eigen::Vector3d b = k == 3 ? Eigen::Vector3d(0, 0.2, 0.35) : Eigen::Vector3d(0, 0, 0.4);
    f[k].planes.push_back(patch(T[k], {3.25, 2.25, 1.25}, {0.4, 0, 0}, b, 0.002, rng));
  }
  f[0].planes.push_back(patch(T[0], {8.25, 2.25, 1.25}, {0.4, 0, 0}, {0, 0, 0.4}, 0.002, rng));  // seen once
  f[1].planes.push_back(patch(T[1], {8.25, 2.25, 1.25}, {0.4, 0, 0}, {0, 0, 0.4}, 0.002, rng));  // and twice
  RefineConfig cfg;
  const auto a = associateLandmarks(T, f, cfg);
  ASSERT_EQ(a.planes.size(), 1u);
  EXPECT_EQ(a.planes[0].observations.size(), 5u);
  EXPECT_EQ(a.rejected_observations, 1u);
}

TEST(LandmarkAssociation, PlaneObservationsBeyondTheRangeLimitAreNotUsed) {
  std::mt19937 rng(3);
  // Keyframes at x = 0, -2, ..., -10 look at a wall patch around x = 3: ranges about 4 to 13 m.
  const int n = 6;
  std::vector<Eigen::Isometry3d> T(n, Eigen::Isometry3d::Identity());
  for (int k = 0; k < n; ++k) T[k].translation() = Eigen::Vector3d(-2.0 * k, 0.0, 0.0);
  std::vector<FrameFeatures> f(n);
  for (int k = 0; k < n; ++k) f[k].planes.push_back(patch(T[k], {3.25, 2.25, 1.25}, {0.4, 0, 0}, {0, 0, 0.4}, 0.002, rng));
  const Eigen::Vector3d lidar(0.5, 0.0, 0.0);  // ranges from the LiDAR, 0.5 m ahead of the IMU
  RefineConfig cfg;
  cfg.max_plane_range_m = 8.0;
  const auto a = associateLandmarks(T, f, cfg, lidar);
  // |(3.25 + 2k - 0.5, 2.25, 1.25)| <= 8 for k = 0, 1, 2 only.
  ASSERT_EQ(a.planes.size(), 1u);
  EXPECT_EQ(a.planes[0].observations.size(), 3u);
  EXPECT_EQ(a.far_observations, 3u);
  for (const auto& o : a.planes[0].observations) EXPECT_LE(o.keyframe, 2u);
  cfg.max_plane_range_m = 0.0;  // off: every observation
  const auto all = associateLandmarks(T, f, cfg, lidar);
  ASSERT_EQ(all.planes.size(), 1u);
  EXPECT_EQ(all.planes[0].observations.size(), 6u);
  EXPECT_EQ(all.far_observations, 0u);
}

TEST(LandmarkAssociation, EdgesJoinTheLineTheyLieOnWhereverTheirCentresAre) {
  std::mt19937 rng(4);
  const auto T = posesAlongX(6, 0.5);
  std::vector<FrameFeatures> f(6);
  std::normal_distribution<double> e(0.0, 0.002);
  for (int k = 0; k < 6; ++k) {
    // An edge across the track at x = 5, each view seeing a different 0.5 m stretch of it, and
    // a second edge 0.2 m further on (a different landmark).
    for (double x : {5.0, 5.2}) {
      lidar::PointCluster c;
      for (int i = 0; i < 25; ++i)
        c.add(T[k].inverse() * Eigen::Vector3d(x + e(rng), -1.0 + 0.2 * k + 0.02 * i, 2.0 + e(rng)));
      f[k].edges.push_back(c);
    }
  }
  RefineConfig cfg;
  const auto a = associateLandmarks(T, f, cfg);
  ASSERT_EQ(a.edges.size(), 2u);
  for (const auto& l : a.edges) {
    EXPECT_EQ(l.observations.size(), 6u);
    EXPECT_NEAR(std::abs(l.direction.y()), 1.0, 1e-3);
    EXPECT_LT(l.spread_m, 0.005);
  }
  EXPECT_NEAR(std::abs(a.edges[0].centre.x() - a.edges[1].centre.x()), 0.2, 0.005);
}

TEST(KeyframeSelection, EveryFrameInMotionOneASecondAtRest) {
  std::vector<ImuState> s;
  for (int i = 0; i < 50; ++i) {  // 5 s at rest, then 5 s at 5 m/s, at 10 Hz
    ImuState x;
    x.t_s = 0.1 * i;
    x.T_world_imu.translation() = Eigen::Vector3d(i < 25 ? 0.0 : 0.5 * (i - 25), 0, 0);
    s.push_back(x);
  }
  const auto k = selectKeyframes(s, 0.3, 1.0);
  // Rest: frames 0, 10, 20; motion: 26..49 every frame (25 is still at 0 m), and the last.
  std::vector<std::size_t> expected = {0, 10, 20};
  for (std::size_t i = 26; i < 50; ++i) expected.push_back(i);
  EXPECT_EQ(k, expected);
}

}  // namespace
}  // namespace metroloc::refine
