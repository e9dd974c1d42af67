// The point front end on synthetic images with known motion: KLT follows a translation to a
// fraction of a pixel and keeps the ids, the fundamental-matrix RANSAC removes a patch that moves
// against the epipolar geometry, and a black frame is reported and recovered from.
#include "vision/point_tracker.h"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/imgproc.hpp>

namespace metroloc::vision {
namespace {

PinholeCamera testCamera() {
  PinholeCamera c;
  c.width_px = 640, c.height_px = 480;
  c.fx = c.fy = 500.0;
  c.cx = 319.5, c.cy = 239.5;
  return c;
}

cv::Mat texture(int seed) {
  cv::Mat noise(480, 640, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat fine, coarse;
  cv::GaussianBlur(noise, fine, cv::Size(0, 0), 1.5);
  cv::GaussianBlur(noise, coarse, cv::Size(0, 0), 6.0);
  cv::Mat sum = fine + 3.0 * coarse, out;
  cv::normalize(sum, sum, 0, 255, cv::NORM_MINMAX);
  sum.convertTo(out, CV_8U);
  return out;
}

cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy), out;
  cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

GrayImageView view(const cv::Mat& m) { return {m.cols, m.rows, static_cast<int>(m.step), m.data}; }

PointTrackerConfig testConfig() {
  PointTrackerConfig c;
  c.equalize = false;  // the synthetic images are well exposed; keeps the motion exact
  return c;
}

TEST(PointTracker, FollowsATranslationAndKeepsIds) {
  PointTracker tracker(testConfig(), testCamera());
  const cv::Mat base = texture(1);
  const TrackedFrame f0 = tracker.track(view(base), 0.0);
  ASSERT_GE(f0.points.size(), 100u);
  std::map<std::uint64_t, Eigen::Vector2d> start;
  for (const auto& p : f0.points) start[p.id] = p.uv_px;
  const double dx = 2.7, dy = -1.3;
  TrackedFrame f;
  for (int k = 1; k <= 4; ++k) f = tracker.track(view(shifted(base, k * dx, k * dy)), 0.05 * k);
  EXPECT_FALSE(f.stats.too_few_tracked);
  int followed = 0;
  double maxErr = 0.0;
  for (const auto& p : f.points) {
    auto it = start.find(p.id);
    if (it == start.end()) continue;
    ++followed;
    EXPECT_EQ(p.track_count, 5);
    // Near the border the shifted image shows reflected content, not the translation.
    const Eigen::Vector2d s = it->second;
    if (s.x() < 40 || s.y() < 40 || s.x() > 600 || s.y() > 440) continue;
    maxErr = std::max(maxErr, (p.uv_px - it->second - Eigen::Vector2d(4 * dx, 4 * dy)).norm());
  }
  EXPECT_GE(followed, 0.8 * start.size());
  EXPECT_LT(maxErr, 0.15);
}

TEST(PointTracker, RansacRemovesAPatchMovingAgainstTheEpipolarGeometry) {
  PointTrackerConfig cfg = testConfig();
  cfg.max_points = 500;
  cfg.min_distance_px = 10;
  cfg.max_backtrack_error_px = 0;  // this test is about the RANSAC alone
  PointTracker tracker(cfg, testCamera());
  const cv::Mat base = texture(2);
  const TrackedFrame f0 = tracker.track(view(base), 0.0);
  // Forward motion towards two walls: the left half of the image at one depth (zoom 1.03 about
  // the principal point), the right half nearer (zoom 1.06). Every point moves along its
  // epipolar line, radially (two planes: the epipole is fixed, no planar degeneracy). A patch in
  // the upper left moves 6 px across its epipolar lines.
  const cv::Point2f c(319.5f, 239.5f);
  cv::Mat img, nearer;
  cv::warpAffine(base, img, cv::getRotationMatrix2D(c, 0.0, 1.03), base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  cv::warpAffine(base, nearer, cv::getRotationMatrix2D(c, 0.0, 1.06), base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  nearer.colRange(320, 640).copyTo(img.colRange(320, 640));
  const cv::Rect patch(170, 30, 140, 130);
  const Eigen::Vector2d radial = (Eigen::Vector2d(240, 95) - Eigen::Vector2d(c.x, c.y)).normalized();
  const Eigen::Vector2d across = 6.0 * Eigen::Vector2d(-radial.y(), radial.x());
  shifted(img, across.x(), across.y())(patch).copyTo(img(patch));
  const TrackedFrame f1 = tracker.track(view(img), 0.05);
  std::map<std::uint64_t, bool> survived;
  for (const auto& p : f1.points) survived[p.id] = true;
  int inPatch = 0, inPatchKept = 0, outside = 0, outsideKept = 0;
  const cv::Rect inner(patch.x + 15, patch.y + 15, patch.width - 30, patch.height - 30);
  const cv::Rect nearPatch(patch.x - 25, patch.y - 25, patch.width + 50, patch.height + 50);
  for (const auto& p : f0.points) {
    const cv::Point q(static_cast<int>(p.uv_px.x()), static_cast<int>(p.uv_px.y()));
    const bool kept = survived.count(p.id) > 0;
    if (inner.contains(q)) {
      ++inPatch, inPatchKept += kept;
    } else if (!nearPatch.contains(q) && std::abs(q.x - 320) > 25 && q.x > 30 && q.x < 610 && q.y > 30 && q.y < 450) {
      ++outside, outsideKept += kept;
    }
  }
  ASSERT_GE(inPatch, 8);
  ASSERT_GE(outside, 100);
  EXPECT_GT(f1.stats.lost_ransac, 0);
  EXPECT_LE(inPatchKept, 0.2 * inPatch) << inPatchKept << " of " << inPatch;
  EXPECT_GE(outsideKept, 0.8 * outside) << outsideKept << " of " << outside;
}

TEST(PointTracker, ReportsABlackFrameAndRecovers) {
  PointTracker tracker(testConfig(), testCamera());
  const cv::Mat base = texture(3);
  tracker.track(view(base), 0.0);
  const TrackedFrame dark = tracker.track(view(cv::Mat::zeros(480, 640, CV_8U)), 0.05);
  EXPECT_TRUE(dark.stats.too_few_tracked);
  EXPECT_LT(dark.stats.tracked, 20);
  const TrackedFrame again = tracker.track(view(shifted(base, 1.0, 0.0)), 0.10);
  EXPECT_TRUE(again.stats.too_few_tracked);  // nothing to carry over from the black frame
  EXPECT_GE(again.stats.detected, 100);
  const TrackedFrame next = tracker.track(view(shifted(base, 2.0, 0.0)), 0.15);
  EXPECT_FALSE(next.stats.too_few_tracked);
  EXPECT_GE(next.stats.tracked, 100);
}

TEST(PointTracker, RefusesAnImageOfTheWrongSize) {
  PointTracker tracker(testConfig(), testCamera());
  const cv::Mat small(100, 100, CV_8U, cv::Scalar(0));
  EXPECT_THROW(tracker.track(view(small), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::vision
