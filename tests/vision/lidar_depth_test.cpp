// LiDAR depth for image points on synthetic clouds at the simulated LiDAR's angular resolution:
// a tilted wall gives the depth to a centimetre (noise-free) or a few (2 cm range noise); at a
// depth step the answer is either surface or none, never a depth in between.
#include "vision/lidar_depth.h"

#include <gtest/gtest.h>

#include <random>

namespace metroloc::vision {
namespace {

PinholeCamera testCamera() {
  PinholeCamera c;
  c.width_px = 960, c.height_px = 540;
  c.fx = c.fy = 480.0;
  c.cx = 479.5, c.cy = 269.5;
  return c;
}

// Rays over 65 x 40 deg at 0.16 deg, hitting the surface z(x) given per ray.
template <class Depth>
std::vector<Eigen::Vector3f> scan(Depth depthOf, double noise_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  std::vector<Eigen::Vector3f> pts;
  const double d2r = M_PI / 180.0;
  for (double az = -32.5; az <= 32.5; az += 0.16)
    for (double el = -20; el <= 20; el += 0.16) {
      const Eigen::Vector3d ray = Eigen::Vector3d(std::tan(az * d2r), std::tan(el * d2r), 1.0).normalized();
      const double z = depthOf(ray);
      if (!(z > 0)) continue;
      const double range = z / ray.z() + (noise_m > 0 ? n(rng) : 0.0);
      pts.push_back((ray * range).cast<float>());
    }
  return pts;
}

TEST(LidarDepth, TiltedWall) {
  const PinholeCamera cam = testCamera();
  // Plane z = 6 + 0.4 x (in the camera frame): along the ray r, t r_z = 6 + 0.4 t r_x.
  auto wall = [](const Eigen::Vector3d& r) { return 6.0 * r.z() / (r.z() - 0.4 * r.x()); };
  for (double noise : {0.0, 0.02}) {
    LidarDepthImage depth({}, cam);
    depth.setPoints(scan(wall, noise, 1));
    ASSERT_GT(depth.projectedPoints(), 50000u);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(250, 710), v(120, 420);
    int valid = 0;
    double maxErr = 0;
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d uv(u(rng), v(rng));
      const Eigen::Vector2d xy = cam.normalised(uv);
      const PointDepth d = depth.depthAt(uv, xy);
      if (!d.valid()) continue;
      ++valid;
      const double truth = 6.0 / (1.0 - 0.4 * xy.x());
      maxErr = std::max(maxErr, std::abs(d.depth_m - truth));
    }
    EXPECT_GE(valid, 190) << "noise " << noise;
    EXPECT_LT(maxErr, noise > 0 ? 0.04 : 0.01) << "noise " << noise;
  }
}

TEST(LidarDepth, DepthStepGivesOneSurfaceOrNone) {
  const PinholeCamera cam = testCamera();
  // Left of x = 0 a wall at 5 m, right a wall at 9 m.
  auto step = [](const Eigen::Vector3d& r) { return r.x() < 0 ? 5.0 : 9.0; };
  LidarDepthImage depth({}, cam);
  depth.setPoints(scan(step, 0.0, 1));
  int valid = 0, wrong = 0, total = 0;
  for (double u = 470; u <= 490; u += 0.5)
    for (double v = 150; v <= 390; v += 20) {
      ++total;
      const Eigen::Vector2d uv(u, v);
      const PointDepth d = depth.depthAt(uv, cam.normalised(uv));
      if (!d.valid()) continue;
      ++valid;
      if (std::abs(d.depth_m - 5.0) > 0.05 && std::abs(d.depth_m - 9.0) > 0.05) ++wrong;
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(valid, total / 4);  // away from the step itself there is depth
  // Far from the step each side has its own depth.
  const Eigen::Vector2d left(300, 270), right(700, 270);
  EXPECT_NEAR(depth.depthAt(left, cam.normalised(left)).depth_m, 5.0, 0.01);
  EXPECT_NEAR(depth.depthAt(right, cam.normalised(right)).depth_m, 9.0, 0.01);
}

TEST(LidarDepth, NoDepthWhereTheLidarDoesNotSee) {
  const PinholeCamera cam = testCamera();
  auto wall = [](const Eigen::Vector3d&) { return 6.0; };
  LidarDepthImage depth({}, cam);
  depth.setPoints(scan(wall, 0.0, 1));
  // The LiDAR's 40 deg vertical field ends near v = 270 +- 175 px; the image corners are outside.
  const Eigen::Vector2d corner(20, 10);
  EXPECT_FALSE(depth.depthAt(corner, cam.normalised(corner)).valid());
  LidarDepthImage empty({}, cam);
  const Eigen::Vector2d centre(480, 270);
  EXPECT_FALSE(empty.depthAt(centre, cam.normalised(centre)).valid());
}

}  // namespace
}  // namespace metroloc::vision
