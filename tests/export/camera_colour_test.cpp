// pipeline/mapping camera colour: projection with distortion, colours of a textured wall seen
// through a posed camera, and occlusion by a nearer surface.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "mapping/camera_colour.h"

using namespace metroloc::mapping;

namespace {

CameraModel camera() {
  CameraModel c;
  c.width = 320, c.height = 240, c.fx = 200, c.fy = 200, c.cx = 160, c.cy = 120;
  return c;
}

// The camera looks along world +x (optical z) from the origin: optical x = -world y, y = -world z.
Eigen::Isometry3d T_world_camera() {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = Eigen::Vector3d(1.0, 2.0, 0.5);
  return T;
}

// The colour the wall x = 5 (world) has at (y, z): stripes in y (red), in z (green), blue constant.
std::array<int, 3> wallColour(double y, double z) {
  return {int(std::floor(y * 2.0 + 100)) % 2 ? 200 : 40, int(std::floor(z * 2.0 + 100)) % 2 ? 180 : 20, 90};
}

}  // namespace

TEST(CameraColour, ProjectsWithDistortion) {
  CameraModel c = camera();
  double u, v;
  ASSERT_TRUE(projectToPixel(c, {0.0, 0.0, 2.0}, u, v));
  EXPECT_DOUBLE_EQ(u, 160.0);
  EXPECT_DOUBLE_EQ(v, 120.0);
  ASSERT_TRUE(projectToPixel(c, {0.2, -0.1, 2.0}, u, v));
  EXPECT_NEAR(u, 180.0, 1e-12);
  EXPECT_NEAR(v, 110.0, 1e-12);
  EXPECT_FALSE(projectToPixel(c, {0.0, 0.0, -1.0}, u, v));   // behind
  EXPECT_FALSE(projectToPixel(c, {10.0, 0.0, 1.0}, u, v));   // outside
  c.distortion = {0.1, 0.0, 0.0, 0.0};                        // k1: x (1 + k1 r^2)
  ASSERT_TRUE(projectToPixel(c, {0.2, 0.0, 1.0}, u, v));
  EXPECT_NEAR(u, 160.0 + 200.0 * 0.2 * (1 + 0.1 * 0.04), 1e-9);
  EXPECT_THROW(ViewColourer(CameraModel{}), std::invalid_argument);
}

TEST(CameraColour, ColoursAWallAndHidesWhatIsBehindSomethingNearer) {
  const CameraModel c = camera();
  const Eigen::Isometry3d T = T_world_camera();
  // The image the camera takes of the wall: for each pixel, the wall point its ray meets (BGR).
  std::vector<std::uint8_t> img(std::size_t(c.width) * c.height * 3);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray = T.linear() * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      const double s = (5.0 - T.translation().x()) / ray.x();
      const Eigen::Vector3d w = T.translation() + s * ray;
      const auto col = wallColour(w.y(), w.z());
      for (int k = 0; k < 3; ++k) img[(std::size_t(v) * c.width + u) * 3 + k] = std::uint8_t(col[2 - k]);
    }
  ImageView view;
  view.data = img.data(), view.width = c.width, view.height = c.height, view.channels = 3, view.step = std::size_t(c.width) * 3;
  // LiDAR points: the wall on a grid, and a plate at x = 3 in front of part of it.
  std::vector<Eigen::Vector3d> wall, plate;
  for (double y = 0.3; y < 3.7; y += 0.05)
    for (double z = -0.8; z < 1.8; z += 0.05) wall.push_back({5.0, y, z});
  for (double y = 2.4; y < 3.2; y += 0.02)
    for (double z = 0.6; z < 1.2; z += 0.02) plate.push_back({3.0, y, z});
  std::vector<Eigen::Vector3d> all = wall;
  all.insert(all.end(), plate.begin(), plate.end());
  ViewColourer vc(c);
  vc.prepare(view, T, all.data(), all.size());
  std::size_t seen = 0, hidden = 0, wrong = 0;
  for (const auto& p : wall) {
    std::array<std::uint8_t, 3> rgb;
    // Whether the plate (y 2.4..3.2, z 0.6..1.2 at x 3) lies on the camera's line of sight.
    const Eigen::Vector3d d = p - T.translation();
    const double s = (3.0 - T.translation().x()) / d.x();
    const Eigen::Vector3d q = T.translation() + s * d;
    const bool behind = q.y() > 2.45 && q.y() < 3.15 && q.z() > 0.65 && q.z() < 1.15;
    const bool clear = q.y() < 2.3 || q.y() > 3.3 || q.z() < 0.5 || q.z() > 1.3;  // away from the plate's edge blocks
    const bool got = vc.colour(p, rgb);
    if (behind) {
      EXPECT_FALSE(got) << p.transpose();
      hidden += !got;
      continue;
    }
    if (!clear || !got) continue;
    ++seen;
    // Away from the stripes' edges the colour is the wall's exactly.
    const double fy = std::abs(p.y() * 2.0 - std::round(p.y() * 2.0)), fz = std::abs(p.z() * 2.0 - std::round(p.z() * 2.0));
    if (fy < 0.05 || fz < 0.05) continue;
    const auto want = wallColour(p.y(), p.z());
    for (int k = 0; k < 3; ++k) wrong += std::abs(int(rgb[k]) - want[k]) > 1;
  }
  EXPECT_GT(hidden, 50u);
  EXPECT_GT(seen, 1000u);
  EXPECT_EQ(wrong, 0u);
  // The plate itself is seen.
  std::array<std::uint8_t, 3> rgb;
  EXPECT_TRUE(vc.colour(plate[plate.size() / 2], rgb));
  // Grey images: the one channel in r, g and b.
  std::vector<std::uint8_t> grey(std::size_t(c.width) * c.height, 77);
  view.data = grey.data(), view.channels = 1, view.step = std::size_t(c.width);
  vc.prepare(view, T, all.data(), all.size());
  ASSERT_TRUE(vc.colour(wall[10], rgb));
  EXPECT_EQ(rgb, (std::array<std::uint8_t, 3>{77, 77, 77}));
  view.width = 100;
  EXPECT_THROW(vc.prepare(view, T, all.data(), all.size()), std::invalid_argument);
}
