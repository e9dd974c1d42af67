#include "evaluation/track_frame_errors.h"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace metroloc::evaluation {
namespace {

TEST(TrackFrameErrors, AKnownAlongTrackDriftIsAlongTrackOnly) {
  std::vector<Eigen::Vector3d> ref, est;
  for (int i = 0; i <= 500; ++i) {
    ref.emplace_back(0.5 * i, 0.0, 0.0);
    est.emplace_back(0.5 * i * 1.002, 0.0, 0.0);  // 2 mm per metre ahead
  }
  const TrackFrameErrors e = trackFrameErrors(ref, est);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(e.chainage_m[i], 0.5 * static_cast<double>(i), 1e-9);
    EXPECT_NEAR(e.along_m[i], 0.002 * e.chainage_m[i], 1e-12);
    EXPECT_NEAR(e.cross_m[i], 0.0, 1e-12);
    EXPECT_NEAR(e.vertical_m[i], 0.0, 1e-12);
  }
}

TEST(TrackFrameErrors, CrossTrackIsToTheLeftOfTravel) {
  std::vector<Eigen::Vector3d> ref, est;
  for (int i = 0; i < 50; ++i) {
    ref.emplace_back(0.0, i, 0.0);         // heading north
    est.emplace_back(-0.3, i, 0.0);        // 0.3 m to the west: to the left
  }
  const TrackFrameErrors e = trackFrameErrors(ref, est);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(e.cross_m[i], 0.3, 1e-12);
    EXPECT_NEAR(e.along_m[i], 0.0, 1e-12);
  }
}

TEST(TrackFrameErrors, OnACurveARadialOffsetIsCrossTrack) {
  // Counter-clockwise on a 300 m radius, the estimate 0.25 m inside (to the left).
  const double R = 300.0;
  std::vector<Eigen::Vector3d> ref, est;
  for (int i = 0; i < 400; ++i) {
    const double a = 0.5 * i / R;
    ref.emplace_back(R * std::cos(a), R * std::sin(a), 0.0);
    est.emplace_back((R - 0.25) * std::cos(a), (R - 0.25) * std::sin(a), 0.0);
  }
  const TrackFrameErrors e = trackFrameErrors(ref, est);
  for (std::size_t i = 5; i + 5 < ref.size(); ++i) {  // away from the ends, where the chord is one-sided
    EXPECT_NEAR(e.cross_m[i], 0.25, 1e-9);
    EXPECT_NEAR(e.along_m[i], 0.0, 1e-9);
  }
  EXPECT_NEAR(e.chainage_m.back(), 2 * R * std::sin(0.25 / R) * 399, 1e-6);  // sum of the chords
}

TEST(TrackFrameErrors, OnAGradeAHeightErrorSplitsIntoVerticalAndAlong) {
  const double grade = 0.03, theta = std::atan(grade);
  std::vector<Eigen::Vector3d> ref, est;
  for (int i = 0; i < 100; ++i) {
    ref.emplace_back(i, 0.0, grade * i);
    est.emplace_back(i, 0.0, grade * i + 0.2);
  }
  const TrackFrameErrors e = trackFrameErrors(ref, est);
  for (std::size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(e.vertical_m[i], 0.2 * std::cos(theta), 1e-12);
    EXPECT_NEAR(e.along_m[i], 0.2 * std::sin(theta), 1e-12);
    EXPECT_NEAR(e.cross_m[i], 0.0, 1e-12);
    EXPECT_NEAR(e.chainage_m[i], static_cast<double>(i), 1e-9);  // horizontal
  }
}

TEST(TrackFrameErrors, NeedsAMovingReference) {
  const std::vector<Eigen::Vector3d> still(10, Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW(trackFrameErrors(still, still), std::invalid_argument);
  std::vector<Eigen::Vector3d> lift;
  for (int i = 0; i < 10; ++i) lift.emplace_back(0, 0, i);
  EXPECT_THROW(trackFrameErrors(lift, lift), std::invalid_argument);
  EXPECT_THROW(trackFrameErrors(lift, std::vector<Eigen::Vector3d>(9)), std::invalid_argument);  // lengths differ
}

TEST(ChainageBins, HoldTheRmsOfEachComponent) {
  TrackFrameErrors e;
  e.chainage_m = {0.0, 5.0, 12.0, 19.0, 35.0};
  e.along_m = {1.0, 3.0, 0.0, 0.0, 2.0};
  e.cross_m = {0.0, 0.0, 4.0, 4.0, 0.0};
  e.vertical_m = {0.0, 0.0, 0.0, 0.0, 0.0};
  const auto bins = binByChainage(e, 10.0);
  ASSERT_EQ(bins.size(), 3u);  // 20..30 has no pose
  EXPECT_EQ(bins[0].poses, 2u);
  EXPECT_DOUBLE_EQ(bins[0].along_rms_m, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(bins[1].cross_rms_m, 4.0);
  EXPECT_DOUBLE_EQ(bins[1].rms_m, 4.0);
  EXPECT_DOUBLE_EQ(bins[2].start_m, 30.0);
  EXPECT_DOUBLE_EQ(bins[2].end_m, 40.0);
  EXPECT_THROW(binByChainage(e, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::evaluation
