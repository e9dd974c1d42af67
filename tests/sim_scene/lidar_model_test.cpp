// The LiDAR model: returns on the true surfaces (exactly without noise, within the configured noise
// with it), the shield tunnel cross-section, labels, motion distortion, intensity by material and
// incidence, dropouts and range limits, and determinism across thread counts.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Dense>
#include <cmath>
#include <map>
#include <memory>

#include "sim/scene/cross_sections.h"
#include "sim/scene/lidar_model.h"
#include "test_scenes.h"
#include "test_tracks.h"

namespace metroloc::sim {
namespace {

using testing::CircularTrack;
using testing::sensorOnTrack;
using testing::singleSection;
using testing::StraightTrack;

LidarConfig testConfig(double noise_m, int points = 20000) {
  LidarConfig c;
  c.points_per_frame = points;
  c.range_noise_m = noise_m;
  c.dropout_probability = 0.0;
  return c;
}

SensorPoseAt still(const Eigen::Isometry3d& T) {
  return [T](double) { return T; };
}

Eigen::Vector3d toWorld(const SensorPoseAt& pose, double t0, const LidarPoint& p) {
  return pose(t0 + p.time_s) * Eigen::Vector3d(p.x, p.y, p.z);
}

struct Stats {
  double mean = 0, std = 0;
  std::size_t n = 0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = v.size();
  for (double x : v) s.mean += x / s.n;
  for (double x : v) s.std += (x - s.mean) * (x - s.mean) / (s.n - 1);
  s.std = std::sqrt(s.std);
  return s;
}

TEST(LidarModel, RasterCoversTheFieldOfViewInScanOrder) {
  const LidarModel lidar(LidarConfig{});
  EXPECT_NEAR(lidar.rays(), 100000, 500);
  EXPECT_NEAR(static_cast<double>(lidar.columns()) / lidar.rows(), 65.0 / 40.0, 0.02);
  const Eigen::Vector3f first = lidar.direction(0), last = lidar.direction(lidar.rays() - 1);
  EXPECT_GT(first.y(), 0);  // top left first
  EXPECT_GT(first.z(), 0);
  EXPECT_LT(last.y(), 0);   // bottom right last
  EXPECT_LT(last.z(), 0);
  EXPECT_NEAR(std::atan2(first.y(), first.x()) * 2 * 180 / M_PI, 65.0 * (1 - 1.0 / lidar.columns()), 1e-3);
  EXPECT_NEAR(lidar.rayTime_s(lidar.rays() - 1), 0.1, 1e-5);
}

TEST(LidarModel, NoiseFreeReturnsLieOnTheSurfaces) {
  const StraightTrack straight(400);
  const CircularTrack curve(400, 300, 0.03);
  for (const TrackGeometry* track : {static_cast<const TrackGeometry*>(&straight), static_cast<const TrackGeometry*>(&curve)}) {
    for (SectionKind kind : {SectionKind::kShieldTunnel, SectionKind::kStation, SectionKind::kOutdoor}) {
      SCOPED_TRACE(sectionKindName(kind));
      SceneWindow scene(singleSection(kind, 50, 350), *track, 11);
      scene.prepare(150, 350);
      const LidarModel lidar(testConfig(0.0));
      for (std::uint64_t seed : {1, 2, 3}) {
        const SensorPoseAt pose = still(sensorOnTrack(*track, 160 + 10 * seed));
        const std::vector<LidarPoint> points = lidar.scan(scene, pose, 0.0, seed, seed);
        ASSERT_GT(points.size(), 0.5 * lidar.rays());
        double worst = 0;
        for (const LidarPoint& p : points) {
          worst = std::max(worst, scene.distanceToSurface(toWorld(pose, 0.0, p), 0.05));
          ASSERT_NEAR(Eigen::Vector3d(p.x, p.y, p.z).norm(), p.range_true_m, 1e-4);
        }
        EXPECT_LT(worst, 1e-3);
      }
    }
  }
}

TEST(LidarModel, RangeNoiseHasTheConfiguredSpread) {
  const CircularTrack track(400, 300, 0.03);
  SceneWindow scene(singleSection(SectionKind::kShieldTunnel, 50, 350), track, 4);
  scene.prepare(150, 350);
  for (double sigma : {0.02, 0.05}) {
    const LidarModel lidar(testConfig(sigma));
    std::vector<double> residual;
    for (std::uint64_t seed : {1, 2, 3}) {
      const SensorPoseAt pose = still(sensorOnTrack(track, 170 + 5 * seed));
      for (const LidarPoint& p : lidar.scan(scene, pose, 0.0, 0, seed)) {
        const double r = Eigen::Vector3d(p.x, p.y, p.z).norm() - p.range_true_m;
        residual.push_back(r);
        // On the surface within the noise: never farther from it than the error along the ray.
        ASSERT_LT(scene.distanceToSurface(toWorld(pose, 0.0, p), 1.0), std::abs(r) + 1e-3);
      }
    }
    const Stats s = stats(residual);
    SCOPED_TRACE(sigma);
    EXPECT_GT(s.n, 50000u);
    EXPECT_NEAR(s.std, sigma, 0.1 * sigma);
    EXPECT_LT(std::abs(s.mean), 4 * sigma / std::sqrt(double(s.n)));
  }
}

// Circle through points (y, z) by linear least squares: y^2 + z^2 + a y + b z + c = 0.
Eigen::Vector3d fitCircle(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::MatrixXd A(pts.size(), 3);
  Eigen::VectorXd rhs(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    A.row(i) << pts[i].x(), pts[i].y(), 1.0;
    rhs(i) = -pts[i].squaredNorm();
  }
  const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector2d centre(-abc(0) / 2, -abc(1) / 2);
  return {centre.x(), centre.y(), std::sqrt(centre.squaredNorm() - abc(2))};
}

TEST(LidarModel, ShieldTunnelCrossSectionIsACircleOfTheInnerDiameter) {
  const StraightTrack track(400);
  for (double diameter : {5.4, 6.2}) {
    SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 50, 350);
    spec.shield.inner_diameter_m = diameter;
    SceneWindow scene(spec, track, 5);
    scene.prepare(150, 300);
    const LidarModel lidar(testConfig(0.0));
    std::vector<Eigen::Vector2d> wall;
    for (double s : {160.0, 173.0}) {
      const SensorPoseAt pose = still(sensorOnTrack(track, s, 2.0, 0.0));
      for (const LidarPoint& p : lidar.scan(scene, pose, 0.0, 0, 1)) {
        const Eigen::Vector3d w = toWorld(pose, 0.0, p);
        if (p.label == static_cast<std::uint8_t>(SurfaceLabel::kWall) && w.x() < s + 40) wall.emplace_back(w.y(), w.z());
      }
    }
    ASSERT_GT(wall.size(), 3000u);
    Eigen::Vector3d c = fitCircle(wall);
    // Refit without the joint grooves and bolt pockets, which lie outside the lining circle.
    std::vector<Eigen::Vector2d> lining;
    for (const Eigen::Vector2d& p : wall)
      if (std::abs((p - c.head<2>()).norm() - c(2)) < 0.01) lining.push_back(p);
    c = fitCircle(lining);
    SCOPED_TRACE(diameter);
    EXPECT_NEAR(2 * c(2), diameter, 0.003);
    EXPECT_NEAR(c(0), 0.0, 0.003);
    EXPECT_NEAR(c(1), spec.shield.axis_height_m, 0.003);
  }
}

TEST(LidarModel, ReturnsCarryTheLabelOfTheSurfaceTheyHit) {
  const StraightTrack track(400);
  const SceneSpec spec = singleSection(SectionKind::kShieldTunnel, 50, 350);
  SceneWindow scene(spec, track, 2);
  scene.prepare(150, 300);
  const LidarModel lidar(testConfig(0.0, 50000));
  const double rc = railCentreOffset(spec.track), crown = spec.shield.axis_height_m + spec.shield.inner_diameter_m / 2;
  int bed = 0, rail = 0, wall = 0, upper = 0;
  for (double s : {160.0, 181.0}) {
    const SensorPoseAt pose = still(sensorOnTrack(track, s, 2.0, 0.25));
    for (const LidarPoint& p : lidar.scan(scene, pose, 0.0, 0, 1)) {
      const Eigen::Vector3d w = toWorld(pose, 0.0, p);
      const auto label = static_cast<SurfaceLabel>(p.label);
      if (w.z() < sleeperTopZ(spec.track) - 0.005 && std::abs(w.y()) < 1.5) {  // below the rails: bed only
        EXPECT_EQ(label, SurfaceLabel::kSleeperOrBed) << w.transpose();
        ++bed;
      }
      if (w.z() > -0.02 && w.z() < 0.005 && std::abs(std::abs(w.y()) - rc) < 0.02) {  // on the rail heads
        EXPECT_EQ(label, SurfaceLabel::kRail) << w.transpose();
        ++rail;
      }
      if (w.z() > crown - 1.0) {  // upper lining
        ++upper;
        wall += label == SurfaceLabel::kWall;
      }
    }
  }
  EXPECT_GT(bed, 1000);
  EXPECT_GT(rail, 200);
  EXPECT_GT(upper, 1000);
  EXPECT_GT(wall, 0.97 * upper);
}

TEST(LidarModel, PointsTakenOverTheSweepUndistortWithTheirOwnPoses) {
  const CircularTrack track(400, 300, 0.03);
  SceneWindow scene(singleSection(SectionKind::kShieldTunnel, 50, 350), track, 8);
  scene.prepare(150, 300);
  const LidarModel lidar(testConfig(0.0));
  for (std::uint64_t seed : {1, 2}) {
    const double speed = 15.0 + 5.0 * seed, s0 = 160.0, t0 = 12.5;
    // Along the track at speed, swaying in yaw by a few degrees per second.
    const SensorPoseAt pose = [&](double t) {
      Eigen::Isometry3d T = sensorOnTrack(track, s0 + speed * (t - t0));
      T.rotate(Eigen::AngleAxisd(0.05 * std::sin(2 * M_PI * 2.0 * (t - t0)), Eigen::Vector3d::UnitZ()));
      return T;
    };
    const std::vector<LidarPoint> points = lidar.scan(scene, pose, t0, 5, seed);
    ASSERT_GT(points.size(), 10000u);
    double worst_own = 0, worst_start = 0;
    float last_time = 0;
    for (const LidarPoint& p : points) {
      EXPECT_GE(p.time_s, last_time);
      last_time = p.time_s;
      worst_own = std::max(worst_own, scene.distanceToSurface(toWorld(pose, t0, p), 2.0));
      worst_start = std::max(worst_start, scene.distanceToSurface(pose(t0) * Eigen::Vector3d(p.x, p.y, p.z), 2.0));
    }
    EXPECT_LT(last_time, 0.1);
    EXPECT_GT(last_time, 0.099);
    EXPECT_LT(worst_own, 1e-3);
    EXPECT_GT(worst_start, 0.3);  // with one pose for the whole frame the points leave the surfaces
  }
}

TEST(LidarModel, SampledSweepPosesMatchPerRayPoses) {
  const CircularTrack track(400, 300, 0.03);
  SceneWindow scene(singleSection(SectionKind::kShieldTunnel, 50, 350), track, 8);
  scene.prepare(150, 300);
  const SensorPoseAt pose = [&](double t) {
    Eigen::Isometry3d T = sensorOnTrack(track, 160 + 20 * t);
    T.rotate(Eigen::AngleAxisd(0.05 * std::sin(2 * M_PI * 3.0 * t), Eigen::Vector3d::UnitX()));
    return T;
  };
  LidarConfig exact = testConfig(0.02);
  exact.pose_samples_per_sweep = 0;
  const std::vector<LidarPoint> a = LidarModel(exact).scan(scene, pose, 0.0, 1, 1);
  const std::vector<LidarPoint> b = LidarModel(testConfig(0.02)).scan(scene, pose, 0.0, 1, 1);
  std::map<float, const LidarPoint*> by_time;
  for (const LidarPoint& p : a) by_time[p.time_s] = &p;
  std::size_t matched = 0;
  double worst = 0;
  for (const LidarPoint& p : b) {
    const auto it = by_time.find(p.time_s);
    if (it == by_time.end()) continue;
    ++matched;
    worst = std::max(worst, (Eigen::Vector3d(p.x, p.y, p.z) - Eigen::Vector3d(it->second->x, it->second->y, it->second->z)).norm());
  }
  EXPECT_GT(matched, 0.999 * a.size());
  EXPECT_LT(worst, 1e-4);
}

TEST(LidarModel, IntensityFollowsReflectivityAndIncidence) {
  const StraightTrack track(300);
  const SceneSpec spec = singleSection(SectionKind::kBoxTunnel, 50, 250);
  SceneWindow scene(spec, track, 3);
  scene.prepare(100, 200);
  LidarConfig config = testConfig(0.0);
  config.intensity_noise = 0.0;
  const LidarModel lidar(config);
  // Looking at the left wall (y = +W/2), normal incidence in the middle of the field of view.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translate(Eigen::Vector3d(160.2, 0.0, 3.6));  // between construction joints
  T.rotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const SensorPoseAt pose = still(T);
  const double wall_y = spec.box.inner_width_m / 2;
  const double rho = materialProperties(Material::kConcrete).lidar_reflectivity;
  int checked = 0, matching = 0;
  for (const LidarPoint& p : lidar.scan(scene, pose, 0.0, 0, 1)) {
    const Eigen::Vector3d w = toWorld(pose, 0.0, p);
    if (std::abs(w.y() - wall_y) > 1e-3 || w.z() < 3.0) continue;  // the wall above the fixtures
    const double cos_incidence = (wall_y - T.translation().y()) / p.range_true_m;
    ++checked;
    matching += std::abs(p.intensity - 255.0 * rho * cos_incidence) < 0.01;
  }
  EXPECT_GT(checked, 2000);
  EXPECT_GT(matching, 0.98 * checked);  // the rest: dark construction joints
}

TEST(LidarModel, DropoutsAndRangeLimits) {
  const CircularTrack track(400, 300, 0.03);
  SceneWindow scene(singleSection(SectionKind::kShieldTunnel, 50, 350), track, 6);
  scene.prepare(150, 350);
  const SensorPoseAt pose = still(sensorOnTrack(track, 170));
  const std::size_t all = LidarModel(testConfig(0.02)).scan(scene, pose, 0, 0, 1).size();
  for (double p : {0.1, 0.3}) {
    LidarConfig c = testConfig(0.02);
    c.dropout_probability = p;
    const double kept = static_cast<double>(LidarModel(c).scan(scene, pose, 0, 0, 1).size());
    EXPECT_NEAR(kept / all, 1 - p, 0.015);
  }
  LidarConfig c = testConfig(0.0);
  c.min_range_m = 4.0;
  c.max_range_m = 25.0;
  const std::vector<LidarPoint> limited = LidarModel(c).scan(scene, pose, 0, 0, 1);
  ASSERT_GT(limited.size(), 1000u);
  EXPECT_LT(limited.size(), all);
  for (const LidarPoint& q : limited) {
    EXPECT_GE(q.range_true_m, 4.0f);
    EXPECT_LE(q.range_true_m, 25.0f);
  }
  LidarConfig bad;
  bad.horizontal_fov_deg = 0;
  EXPECT_EQ(validateLidarConfig(bad).rfind("horizontal_fov_deg:", 0), 0u);
  EXPECT_THROW(LidarModel{bad}, std::invalid_argument);
}

std::vector<LidarPoint> scanWithThreads(int threads, const TrackGeometry& track) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  SceneWindow scene(singleSection(SectionKind::kStation, 50, 350), track, 21);
  scene.prepare(150, 300);
  const SensorPoseAt pose = [&](double t) { return sensorOnTrack(track, 150 + 12 * t); };
  return LidarModel(LidarConfig{}).scan(scene, pose, 0.0, 17, 99);
}

TEST(LidarModel, IsBitIdenticalWithOneAndTwoThreads) {
  const CircularTrack track(400, 300, 0.03);
  const std::vector<LidarPoint> one = scanWithThreads(1, track), two = scanWithThreads(2, track);
  ASSERT_EQ(one.size(), two.size());
  ASSERT_GT(one.size(), 50000u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    const LidarPoint &a = one[i], &b = two[i];
    ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z && a.intensity == b.intensity && a.time_s == b.time_s &&
                a.range_true_m == b.range_true_m && a.label == b.label && a.row == b.row)
        << "point " << i;
  }
}

}  // namespace
}  // namespace metroloc::sim
