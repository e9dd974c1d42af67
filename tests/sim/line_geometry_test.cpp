#include "sim/line_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

#include "geometry/so3.h"
#include "sim/test_lines.h"

namespace metroloc::sim {
namespace {

TEST(LineGeometry, StraightLineHeadingAndLength) {
  LineSpec spec;
  spec.horizontal = {{AlignmentElement::Type::Straight, 500.0}};
  spec.irregularity = IrregularitySpec{0, 0, 0, 3, 70, 0};
  spec.start_heading_rad = M_PI / 2;  // north
  const LineGeometry line(spec);
  EXPECT_DOUBLE_EQ(line.length_m(), 500.0);
  const auto f = line.frameAt(250.0);
  EXPECT_NEAR(f.p_world_track.x(), 0.0, 1e-9);
  EXPECT_NEAR(f.p_world_track.y(), 250.0, 1e-9);
  EXPECT_NEAR((f.R_world_track.col(0) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  EXPECT_TRUE(std::isinf(line.minCurveRadius_m()));
}

TEST(LineGeometry, ArcPointsLieOnTheirCircle) {
  LineSpec spec;
  using T = AlignmentElement::Type;
  spec.horizontal = {{T::Straight, 50}, {T::Arc, 300, 300, false, 0}};
  spec.irregularity = IrregularitySpec{0, 0, 0, 3, 70, 0};
  const LineGeometry line(spec);
  // Right-hand arc from (50,0) heading east: centre at (50,-300).
  for (double s = 50; s <= 350; s += 10) {
    const auto p = line.frameAt(s).p_world_track;
    EXPECT_NEAR((p.head<2>() - Eigen::Vector2d(50, -300)).norm(), 300.0, 1e-6) << s;
  }
  EXPECT_DOUBLE_EQ(line.minCurveRadius_m(), 300.0);
  EXPECT_NEAR(line.curvatureAt(200), -1.0 / 300, 1e-15);
}

TEST(LineGeometry, ClothoidRampsCurvatureAndCant) {
  const LineGeometry line(testing::curvedLine());
  EXPECT_NEAR(line.curvatureAt(50), 0.0, 1e-15);
  EXPECT_NEAR(line.curvatureAt(130), 0.5 / 300, 1e-12);
  EXPECT_NEAR(line.curvatureAt(200), 1.0 / 300, 1e-12);
  const double cantArc = std::asin(0.1 / 1.5);
  auto spec = testing::curvedLine();
  spec.irregularity = IrregularitySpec{0, 0, 0, 3, 70, 0};
  const LineGeometry clean(spec);
  EXPECT_NEAR(clean.frameAt(250).cant_rad, cantArc, 1e-12);
  EXPECT_NEAR(clean.frameAt(130).cant_rad, 0.5 * cantArc, 1e-12);
  // Banking to the left in a left curve: the left (y) axis points down a little.
  EXPECT_LT(clean.frameAt(250).R_world_track.col(1).z(), -0.05);
}

TEST(LineGeometry, GradientProfileHeights) {
  auto spec = testing::curvedLine();
  spec.irregularity = IrregularitySpec{0, 0, 0, 3, 70, 0};
  spec.vertical_curve_radius_m = 2000;
  const LineGeometry line(spec);
  EXPECT_NEAR(line.frameAt(100).p_world_track.z(), 0.0, 1e-12);
  // Vertical curve of length 2000 * 0.03 = 60 m centred at 150 (120-180): grade 3 % from 180 m.
  EXPECT_NEAR(line.frameAt(200).grade, 0.03, 1e-12);
  EXPECT_NEAR(line.frameAt(150).grade, 0.015, 1e-12);
  // Height at 200: the parabola climbs at 1.5 % on average over its 60 m, then 3 % for 20 m.
  EXPECT_NEAR(line.frameAt(200).p_world_track.z(), 0.015 * 60 + 0.03 * 20, 1e-9);
}

// Every derivative the IMU depends on against central differences.
TEST(LineGeometry, DerivativesMatchNumericDifferentiation) {
  const LineGeometry line(testing::curvedLine());
  const double h = 1e-3;
  for (double s : {20.0, 120.0, 131.7, 250.0, 330.0, 401.0, 480.0}) {
    const auto k = line.kinematicsAt(s), a = line.kinematicsAt(s - h), b = line.kinematicsAt(s + h);
    const Eigen::Vector3d dp = (b.frame.p_world_track - a.frame.p_world_track) / (2 * h);
    const Eigen::Vector3d d2p = (b.frame.p_world_track - 2 * k.frame.p_world_track + a.frame.p_world_track) / (h * h);
    EXPECT_LT((dp - k.dp_ds).norm(), 1e-7) << s;
    EXPECT_LT((d2p - k.d2p_ds2).norm(), 2e-5) << s;
    const Eigen::Matrix3d dR = (b.frame.R_world_track - a.frame.R_world_track) / (2 * h);
    const Eigen::Matrix3d W = k.frame.R_world_track.transpose() * dR;
    EXPECT_LT((Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0)) - k.w).norm(), 1e-8) << s;
    EXPECT_LT(((b.w - a.w) / (2 * h) - k.dw_ds).norm(), 1e-8) << s;
  }
}

TEST(LineGeometry, IrregularitiesAreMillimetres) {
  auto spec = testing::curvedLine();
  const LineGeometry rough(spec);
  spec.irregularity = IrregularitySpec{0, 0, 0, 3, 70, 0};
  const LineGeometry clean(spec);
  double sum2 = 0;
  int n = 0;
  for (double s = 0; s < 500; s += 0.5, ++n) sum2 += (rough.frameAt(s).p_world_track - clean.frameAt(s).p_world_track).squaredNorm();
  const double rms = std::sqrt(sum2 / n);
  EXPECT_GT(rms, 0.0005);
  EXPECT_LT(rms, 0.01);
}

}  // namespace
}  // namespace metroloc::sim
