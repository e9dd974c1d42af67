#include "evaluation/kitti_drift.h"

#include <cmath>

#include <gtest/gtest.h>

#include "synthetic_trajectories.h"

namespace metroloc::evaluation {
namespace {

using testing::straightLine;

TEST(KittiDrift, AScaleErrorIsTheTranslationalDriftOverTheSegmentActuallyCovered) {
  // 1 m per frame: a 100 m segment ends at the first frame more than 100 m on, 101 m away.
  const auto ref = straightLine(1000);
  auto est = ref;
  for (auto& P : est) P.translation() *= 1.01;
  KittiDriftConfig config;
  config.segment_lengths_m = {100};
  const KittiDrift d = kittiDrift(ref, est, config);
  EXPECT_EQ(d.segments, 90u);  // first frames 0, 10, ..., 890 (890 + 101 = 991 < 1000)
  EXPECT_NEAR(d.translation_percent, 1.01, 1e-10);
  EXPECT_NEAR(d.rotation_deg_per_m, 0.0, 1e-12);
  ASSERT_EQ(d.by_length.size(), 1u);
  EXPECT_EQ(d.by_length[0].segments, 90u);
}

TEST(KittiDrift, AHeadingRateIsTheRotationalDrift) {
  const auto ref = straightLine(1000);
  auto est = ref;
  const double rate_rad = 1e-3;  // per frame
  for (std::size_t i = 0; i < est.size(); ++i) {
    est[i].linear() = Eigen::AngleAxisd(rate_rad * static_cast<double>(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }
  KittiDriftConfig config;
  config.segment_lengths_m = {100, 200};
  const KittiDrift d = kittiDrift(ref, est, config);
  ASSERT_EQ(d.by_length.size(), 2u);
  const double deg = 180.0 / M_PI;
  EXPECT_NEAR(d.by_length[0].rotation_deg_per_m, 101 * rate_rad / 100 * deg, 1e-9);
  EXPECT_NEAR(d.by_length[1].rotation_deg_per_m, 201 * rate_rad / 200 * deg, 1e-9);
  EXPECT_EQ(d.by_length[0].segments, 90u);
  EXPECT_EQ(d.by_length[1].segments, 80u);  // 790 + 201 = 991
  const double overall = (90 * 101 * rate_rad / 100 + 80 * 201 * rate_rad / 200) / 170 * deg;
  EXPECT_NEAR(d.rotation_deg_per_m, overall, 1e-9);
}

TEST(KittiDrift, DefaultsAreTheDevkitsAndShortRunsHaveNoSegment) {
  const KittiDriftConfig config;
  EXPECT_EQ(config.segment_lengths_m, (std::vector<double>{100, 200, 300, 400, 500, 600, 700, 800}));
  EXPECT_EQ(config.step_frames, 10u);
  const auto ref = straightLine(100);  // 99 m
  const KittiDrift d = kittiDrift(ref, ref);
  EXPECT_EQ(d.segments, 0u);
  EXPECT_TRUE(d.by_length.empty());
  const auto exact = straightLine(1000);
  EXPECT_NEAR(kittiDrift(exact, exact).translation_percent, 0.0, 1e-12);
}

}  // namespace
}  // namespace metroloc::evaluation
