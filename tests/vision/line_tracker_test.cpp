// The line front end on synthetic images with known motion: LSD finds the edges of bright
// quadrilaterals on a textured background, tracking follows a translation to a fraction of a pixel
// and keeps the ids, a black frame loses every segment and detection starts again after it.
#include "vision/line_tracker.h"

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

// Edges of the quadrilaterals (a, b), in the base image.
using Edge = std::pair<Eigen::Vector2d, Eigen::Vector2d>;

cv::Mat scene(std::vector<Edge>& edges) {
  cv::Mat noise(480, 640, CV_32F);
  cv::RNG rng(7);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat blurred, out;
  cv::GaussianBlur(noise, blurred, cv::Size(0, 0), 2.0);
  cv::normalize(blurred, blurred, 50, 90, cv::NORM_MINMAX);
  blurred.convertTo(out, CV_8U);
  const std::vector<std::vector<cv::Point>> quads = {
      {{80, 60}, {260, 90}, {240, 200}, {70, 170}},
      {{360, 70}, {560, 60}, {580, 180}, {380, 160}},
      {{120, 290}, {300, 270}, {330, 420}, {100, 410}},
      {{400, 300}, {550, 330}, {520, 430}, {380, 400}}};
  for (const auto& q : quads) {
    cv::fillConvexPoly(out, q, cv::Scalar(200), cv::LINE_AA);
    for (std::size_t i = 0; i < q.size(); ++i) {
      const cv::Point& a = q[i];
      const cv::Point& b = q[(i + 1) % q.size()];
      edges.push_back({Eigen::Vector2d(a.x, a.y), Eigen::Vector2d(b.x, b.y)});
    }
  }
  return out;
}

cv::Mat shifted(const cv::Mat& img, double dx, double dy) {
  cv::Mat M = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy), out;
  cv::warpAffine(img, out, M, img.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

GrayImageView view(const cv::Mat& m) { return {m.cols, m.rows, static_cast<int>(m.step), m.data}; }

// Distance of p to the infinite line through a and b.
double distanceToLine(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d v = p - a;
  return std::abs(v.x() * d.y() - v.y() * d.x());
}

// Distance of the segment's endpoints to the nearest of the edges (shifted by s), the larger of the two.
double distanceToEdges(const TrackedLine& l, const std::vector<Edge>& edges, const Eigen::Vector2d& s) {
  double best = 1e9;
  for (const auto& e : edges)
    best = std::min(best, std::max(distanceToLine(l.start_px, e.first + s, e.second + s),
                                   distanceToLine(l.end_px, e.first + s, e.second + s)));
  return best;
}

TEST(LineTracker, DetectsTheEdgesWithLsd) {
  std::vector<Edge> edges;
  const cv::Mat base = scene(edges);
  LineTracker tracker(LineTrackerConfig{}, testCamera());
  const TrackedLineFrame f = tracker.track(view(base), 0.0);
  EXPECT_GT(f.stats.lsd_segments, 0);  // LSD is compiled into this OpenCV (it was missing in 4.1-4.5.0)
  EXPECT_GE(f.lines.size(), 12u);      // most of the 16 edges, each once
  EXPECT_LE(f.lines.size(), 20u);
  for (const auto& l : f.lines) {
    EXPECT_GE((l.end_px - l.start_px).norm(), 40.0);
    // The anti-aliased fill puts the edge within half a pixel of the vertices' line; LSD on the
    // half-scale image finds it within about a pixel more.
    EXPECT_LT(distanceToEdges(l, edges, Eigen::Vector2d::Zero()), 2.0);
    // The normalised endpoints are the pixels through the camera (no distortion here).
    EXPECT_NEAR(l.start_normalised.x(), (l.start_px.x() - 319.5) / 500.0, 1e-12);
  }
}

TEST(LineTracker, FollowsATranslationAndKeepsIds) {
  std::vector<Edge> edges;
  const cv::Mat base = scene(edges);
  LineTracker tracker(LineTrackerConfig{}, testCamera());
  const TrackedLineFrame f0 = tracker.track(view(base), 0.0);
  ASSERT_GE(f0.lines.size(), 12u);
  std::map<std::uint64_t, TrackedLine> start;
  for (const auto& l : f0.lines) start[l.id] = l;
  const Eigen::Vector2d step(2.6, -1.7);
  TrackedLineFrame f;
  for (int k = 1; k <= 4; ++k) f = tracker.track(view(shifted(base, k * step.x(), k * step.y())), 0.05 * k);
  EXPECT_EQ(f.stats.lost, 0);
  EXPECT_EQ(f.stats.detected, 0);  // nothing missing: no detection
  int followed = 0;
  for (const auto& l : f.lines) {
    auto it = start.find(l.id);
    ASSERT_NE(it, start.end());
    ++followed;
    EXPECT_EQ(l.track_count, 5);
    // Both endpoints on the first detection's line moved by the translation.
    const Eigen::Vector2d s = 4 * step;
    EXPECT_LT(distanceToLine(l.start_px, it->second.start_px + s, it->second.end_px + s), 0.2);
    EXPECT_LT(distanceToLine(l.end_px, it->second.start_px + s, it->second.end_px + s), 0.2);
    // The segment keeps its length within a few pixels (the samples slide little along it).
    EXPECT_NEAR((l.end_px - l.start_px).norm(), (it->second.end_px - it->second.start_px).norm(), 4.0);
  }
  EXPECT_EQ(followed, static_cast<int>(start.size()));
}

TEST(LineTracker, LosesEverythingOnABlackFrameAndDetectsAgain) {
  std::vector<Edge> edges;
  const cv::Mat base = scene(edges);
  LineTracker tracker(LineTrackerConfig{}, testCamera());
  const std::size_t n0 = tracker.track(view(base), 0.0).lines.size();
  ASSERT_GE(n0, 12u);
  const TrackedLineFrame dark = tracker.track(view(cv::Mat::zeros(480, 640, CV_8U)), 0.05);
  EXPECT_EQ(dark.stats.tracked, 0);
  EXPECT_EQ(dark.stats.lost, static_cast<int>(n0));
  EXPECT_TRUE(dark.lines.empty());
  const TrackedLineFrame again = tracker.track(view(shifted(base, 1.0, 0.0)), 0.10);
  EXPECT_GE(again.stats.detected, 12);
  for (const auto& l : again.lines) EXPECT_LT(distanceToEdges(l, edges, Eigen::Vector2d(1.0, 0.0)), 2.0);
}

TEST(LineTracker, RejectsABadConfiguration) {
  LineTrackerConfig c;
  c.min_samples_tracked = c.samples_per_line + 1;
  EXPECT_THROW(LineTracker(c, testCamera()), std::invalid_argument);
  c = LineTrackerConfig{};
  c.lsd_scale = 0.0;
  EXPECT_THROW(LineTracker(c, testCamera()), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::vision
