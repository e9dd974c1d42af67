#include "evaluation/relative_pose_error.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "evaluation/error_statistics.h"
#include "synthetic_trajectories.h"

namespace metroloc::evaluation {
namespace {

using testing::curvingPath;
using testing::straightLine;

TEST(RpePairs, InFramesAreConsecutiveAndNonOverlapping) {
  const auto T = straightLine(10);
  EXPECT_EQ(consecutivePairs(T, 3, DeltaUnit::kFrames), (IndexPairs{{0, 3}, {3, 6}, {6, 9}}));
  EXPECT_EQ(consecutivePairs(T, 4, DeltaUnit::kFrames), (IndexPairs{{0, 4}, {4, 8}}));
  EXPECT_EQ(consecutivePairs(T, 1, DeltaUnit::kFrames).size(), 9u);
  EXPECT_TRUE(consecutivePairs(T, 10, DeltaUnit::kFrames).empty());
}

TEST(RpePairs, InMetresFollowThePathOnTheReferenceAndSkipTheFirstPose) {
  // 0.4 m steps: the path reaches 1 m at pose 3 (1.2 m), then 1.2 m more at 6 and at 9.
  const auto T = straightLine(11, 0.4);
  EXPECT_EQ(consecutivePairs(T, 1.0, DeltaUnit::kMeters), (IndexPairs{{3, 6}, {6, 9}}));
  // Path, not distance: a back-and-forth walk counts every step.
  std::vector<Eigen::Isometry3d> zigzag(9, Eigen::Isometry3d::Identity());
  for (int i = 0; i < 9; ++i) zigzag[static_cast<std::size_t>(i)].translation().x() = (i % 2) * 1.0;
  EXPECT_EQ(consecutivePairs(zigzag, 2.0, DeltaUnit::kMeters), (IndexPairs{{2, 4}, {4, 6}, {6, 8}}));
}

TEST(RpePairs, RejectsBadDeltas) {
  const auto T = straightLine(10);
  EXPECT_THROW(consecutivePairs(T, 0, DeltaUnit::kFrames), std::invalid_argument);
  EXPECT_THROW(consecutivePairs(T, 1.5, DeltaUnit::kFrames), std::invalid_argument);
  EXPECT_THROW(consecutivePairs(T, -1, DeltaUnit::kMeters), std::invalid_argument);
}

TEST(RelativePoseError, AScaleErrorGivesItsShareOfEachStep) {
  const auto ref = straightLine(50);
  auto est = ref;
  for (auto& P : est) P.translation() *= 1.1;  // odometry 10 % long
  const auto pairs = consecutivePairs(ref, 5, DeltaUnit::kFrames);
  const RelativeErrors e = relativePoseErrors(ref, est, pairs);
  const ErrorStatistics s = computeStatistics(e.translation_m);
  EXPECT_EQ(s.pairs, 9u);
  EXPECT_NEAR(s.min, 0.5, 1e-12);  // 10 % of 5 m
  EXPECT_NEAR(s.max, 0.5, 1e-12);
  EXPECT_NEAR(computeStatistics(e.rotation_deg).max, 0.0, 1e-12);
}

TEST(RelativePoseError, AHeadingDriftGivesItsRatePerPairAndARigidOffsetNothing) {
  const auto ref = curvingPath(200);
  auto est = ref;
  const double rate_rad = 0.1 * M_PI / 180.0;  // 0.1 deg per frame about the body's z
  Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
  world.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  world.translation() << 100, 200, 300;
  for (std::size_t i = 0; i < est.size(); ++i) {
    est[i].linear() = est[i].linear() * Eigen::AngleAxisd(rate_rad * static_cast<double>(i), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    est[i] = world * est[i];
  }
  const RelativeErrors e = relativePoseErrors(ref, est, consecutivePairs(ref, 1, DeltaUnit::kFrames));
  const ErrorStatistics r = computeStatistics(e.rotation_deg);
  EXPECT_NEAR(r.min, 0.1, 1e-9);
  EXPECT_NEAR(r.max, 0.1, 1e-9);
  // A turned body sees the next pose 1 m ahead from a heading off by i * rate: the error grows.
  EXPECT_GT(computeStatistics(e.translation_m).max, computeStatistics(e.translation_m).min);

  std::vector<Eigen::Isometry3d> offset_only = ref;
  for (auto& P : offset_only) P = world * P;
  const RelativeErrors z = relativePoseErrors(ref, offset_only, consecutivePairs(ref, 10, DeltaUnit::kMeters));
  EXPECT_LT(computeStatistics(z.translation_m).max, 1e-10);
  EXPECT_LT(computeStatistics(z.rotation_deg).max, 1e-9);
}

}  // namespace
}  // namespace metroloc::evaluation
