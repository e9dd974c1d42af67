#include "vision/point_tracker.h"
#include "vision/step_clock.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <numeric>
#include <stdexcept>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace metroloc::vision {

namespace {
using Clock = StepClock;
}  // namespace

struct PointTracker::Impl {
  PointTrackerConfig config;
  PinholeCamera camera;
  cv::Ptr<cv::CLAHE> clahe;
  cv::Mat previous;
  std::vector<cv::Mat> previousPyramid;  // built once per image, used by the forward and backward flow
  std::vector<TrackedPoint> points;  // of the previous frame
  std::uint64_t nextId = 0;

  Impl(const PointTrackerConfig& c, const PinholeCamera& cam) : config(c), camera(cam) {
    if (c.equalize) clahe = cv::createCLAHE(c.clahe_clip_limit, cv::Size(c.clahe_tiles, c.clahe_tiles));
  }

  bool inside(const cv::Point2f& p, const cv::Mat& img) const {
    const double b = config.border_px;
    return p.x >= b && p.y >= b && p.x < img.cols - b && p.y < img.rows - b;
  }

  template <class T>
  static void keep(std::vector<T>& v, const std::vector<std::uint8_t>& ok) {
    std::size_t j = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (ok[i]) v[j++] = v[i];
    v.resize(j);
  }

  // Tracks `points` from `previous` into `img`, applying the flow, backtrack and RANSAC checks.
  void trackInto(const cv::Mat& img, const std::vector<cv::Mat>& pyramid, TrackStats& stats) {
    if (points.empty() || previousPyramid.empty()) return;
    const auto tFlow = Clock::now();
    std::vector<cv::Point2f> p0, p1, pb;
    for (const auto& p : points) p0.emplace_back(static_cast<float>(p.uv_px.x()), static_cast<float>(p.uv_px.y()));
    std::vector<std::uint8_t> status, statusBack;
    std::vector<float> err;
    const cv::Size win(config.klt_window_px, config.klt_window_px);
    cv::calcOpticalFlowPyrLK(previousPyramid, pyramid, p0, p1, status, err, win, config.klt_pyramid_levels);
    std::vector<std::uint8_t> ok(p0.size(), 0);
    for (std::size_t i = 0; i < p0.size(); ++i) {
      ok[i] = status[i] && inside(p1[i], img);
      if (!ok[i]) ++stats.lost_flow;
    }
    if (config.max_backtrack_error_px > 0) {
      pb = p0;
      cv::calcOpticalFlowPyrLK(pyramid, previousPyramid, p1, pb, statusBack, err, win, config.klt_pyramid_levels,
                               cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
                               cv::OPTFLOW_USE_INITIAL_FLOW);
      for (std::size_t i = 0; i < p0.size(); ++i) {
        if (!ok[i]) continue;
        const double e = cv::norm(pb[i] - p0[i]);
        if (!statusBack[i] || e > config.max_backtrack_error_px) {
          ok[i] = 0;
          ++stats.lost_backtrack;
        }
      }
    }
    keep(points, ok);
    keep(p0, ok);
    keep(p1, ok);
    for (std::size_t i = 0; i < points.size(); ++i) {
      points[i].uv_px = Eigen::Vector2d(p1[i].x, p1[i].y);
      points[i].xy_normalised = camera.normalised(points[i].uv_px);
      ++points[i].track_count;
    }
    // Fundamental-matrix RANSAC on undistorted points on a virtual camera (VINS-Mono's rejectWithF).
    const auto tRansac = Clock::now();
    stats.time_flow_ms = msSince(tFlow);
    if (points.size() >= 8) {
      std::vector<cv::Point2f> a, b;
      const double f = config.ransac_focal_px;
      const double cx = camera.width_px / 2.0, cy = camera.height_px / 2.0;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector2d n0 = camera.normalised(Eigen::Vector2d(p0[i].x, p0[i].y));
        const Eigen::Vector2d& n1 = points[i].xy_normalised;
        a.emplace_back(static_cast<float>(f * n0.x() + cx), static_cast<float>(f * n0.y() + cy));
        b.emplace_back(static_cast<float>(f * n1.x() + cx), static_cast<float>(f * n1.y() + cy));
      }
      std::vector<std::uint8_t> inlier;
      cv::findFundamentalMat(a, b, cv::FM_RANSAC, config.ransac_threshold_px, 0.99, inlier);
      if (inlier.size() == points.size()) {
        for (auto v : inlier) stats.lost_ransac += v ? 0 : 1;
        keep(points, inlier);
      }
    }
    stats.tracked = static_cast<int>(points.size());
    stats.time_ransac_ms = msSince(tRansac);
  }

  void detect(const cv::Mat& img, TrackStats& stats) {
    const int want = config.max_points - static_cast<int>(points.size());
    if (want <= 0 || (want < config.min_missing_to_detect && !points.empty())) return;
    // Longest-tracked points first claim their neighbourhood (VINS-Mono's setMask).
    std::vector<std::size_t> order(points.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return points[a].track_count > points[b].track_count; });
    cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(255));
    const int b = static_cast<int>(config.border_px);
    if (b > 0) {
      mask.rowRange(0, b).setTo(0);
      mask.rowRange(img.rows - b, img.rows).setTo(0);
      mask.colRange(0, b).setTo(0);
      mask.colRange(img.cols - b, img.cols).setTo(0);
    }
    std::vector<TrackedPoint> kept;
    const int r = static_cast<int>(config.min_distance_px);
    for (std::size_t i : order) {
      const cv::Point c(static_cast<int>(points[i].uv_px.x() + 0.5), static_cast<int>(points[i].uv_px.y() + 0.5));
      if (mask.at<std::uint8_t>(c) == 0) continue;  // too close to a longer track
      kept.push_back(points[i]);
      cv::circle(mask, c, r, cv::Scalar(0), -1);
    }
    points = std::move(kept);
    const int need = config.max_points - static_cast<int>(points.size());
    if (need <= 0) return;
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(img, corners, need, config.quality_level, config.min_distance_px, mask);
    for (const auto& c : corners) {
      TrackedPoint p;
      p.id = nextId++;
      p.uv_px = Eigen::Vector2d(c.x, c.y);
      p.xy_normalised = camera.normalised(p.uv_px);
      points.push_back(p);
      ++stats.detected;
    }
  }
};

PointTracker::PointTracker(const PointTrackerConfig& config, const PinholeCamera& camera)
    : impl_(new Impl(config, camera)) {
  if (camera.width_px <= 0 || camera.height_px <= 0 || !(camera.fx > 0) || !(camera.fy > 0))
    throw std::invalid_argument("PointTracker: camera size and focal lengths must be > 0");
  if (config.max_points <= 0) throw std::invalid_argument("PointTracker: max_points must be > 0");
}

PointTracker::~PointTracker() = default;

void checkImageMatchesCamera(const char* who, const GrayImageView& image, const PinholeCamera& camera) {
  if (image.width != camera.width_px || image.height != camera.height_px)
    throw std::invalid_argument(std::string(who) + ": image is " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + ", the camera " + std::to_string(camera.width_px) +
                                "x" + std::to_string(camera.height_px));
}

TrackedFrame PointTracker::track(const GrayImageView& image, double t_s) {
  Impl& I = *impl_;
  const auto t0 = Clock::now();
  const double cpu0 = threadCpuMs();
  checkImageMatchesCamera("PointTracker", image, I.camera);
  const cv::Mat raw(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data),
                    static_cast<std::size_t>(image.stride));
  cv::Mat img;
  const auto tEq = Clock::now();
  if (I.clahe)
    I.clahe->apply(raw, img);
  else
    img = raw.clone();
  TrackedFrame out;
  out.t_s = t_s;
  const bool hadPoints = !I.points.empty();
  std::vector<cv::Mat> pyramid;
  const cv::Size win(I.config.klt_window_px, I.config.klt_window_px);
  cv::buildOpticalFlowPyramid(img, pyramid, win, I.config.klt_pyramid_levels, true);
  out.stats.time_equalize_ms = msSince(tEq);  // with the pyramid
  I.trackInto(img, pyramid, out.stats);
  out.stats.too_few_tracked = !hadPoints || out.stats.tracked < I.config.min_tracked;
  const auto tDetect = Clock::now();
  I.detect(img, out.stats);
  out.stats.time_detect_ms = msSince(tDetect);
  out.points = I.points;
  I.previous = img;
  I.previousPyramid = std::move(pyramid);
  out.stats.time_ms = msSince(t0);
  out.stats.cpu_ms = threadCpuMs() - cpu0;
  return out;
}

GrayImageView PointTracker::lastImage() const {
  const cv::Mat& m = impl_->previous;
  return {m.cols, m.rows, static_cast<int>(m.step), m.data};
}

}  // namespace metroloc::vision
