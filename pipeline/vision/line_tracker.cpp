#include "vision/line_tracker.h"
#include "vision/step_clock.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace metroloc::vision {

namespace {
using Clock = StepClock;
constexpr double kDegToRad = M_PI / 180.0;

// Clips the segment a-b to the box [lo, hi] (Liang-Barsky); false when nothing is left.
bool clipToBox(Eigen::Vector2d& a, Eigen::Vector2d& b, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  const Eigen::Vector2d d = b - a;
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 2; ++i) {
    for (int side = 0; side < 2; ++side) {
      const double p = side == 0 ? -d[i] : d[i];
      const double q = side == 0 ? a[i] - lo[i] : hi[i] - a[i];
      if (p == 0.0) {
        if (q < 0) return false;
        continue;
      }
      const double r = q / p;
      if (p < 0)
        t0 = std::max(t0, r);
      else
        t1 = std::min(t1, r);
    }
  }
  if (t0 >= t1) return false;
  const Eigen::Vector2d a0 = a;
  a = a0 + t0 * d;
  b = a0 + t1 * d;
  return true;
}
}  // namespace

struct LineTracker::Impl {
  LineTrackerConfig config;
  PinholeCamera camera;
  cv::Ptr<cv::LineSegmentDetector> lsd;
  std::vector<cv::Mat> previousPyramid;
  std::vector<TrackedLine> lines;  // of the previous frame
  std::uint64_t nextId = 0;

  Impl(const LineTrackerConfig& c, const PinholeCamera& cam) : config(c), camera(cam) {
    lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD, c.lsd_scale);
  }

  Eigen::Vector2d lo() const { return Eigen::Vector2d::Constant(config.border_px); }
  Eigen::Vector2d hi() const {
    return Eigen::Vector2d(camera.width_px - 1 - config.border_px, camera.height_px - 1 - config.border_px);
  }

  void setNormalised(TrackedLine& l) const {
    l.start_normalised = camera.normalised(l.start_px);
    l.end_normalised = camera.normalised(l.end_px);
  }

  void trackInto(const std::vector<cv::Mat>& pyramid, LineTrackStats& stats) {
    if (lines.empty() || previousPyramid.empty()) return;
    const int n = config.samples_per_line;
    std::vector<cv::Point2f> p0, p1, pb;
    p0.reserve(lines.size() * n);
    for (const auto& l : lines)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d p = l.start_px + (k + 0.5) / n * (l.end_px - l.start_px);
        p0.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
      }
    std::vector<std::uint8_t> status, statusBack;
    std::vector<float> err;
    const cv::Size win(config.klt_window_px, config.klt_window_px);
    cv::calcOpticalFlowPyrLK(previousPyramid, pyramid, p0, p1, status, err, win, config.klt_pyramid_levels);
    pb = p0;
    cv::calcOpticalFlowPyrLK(pyramid, previousPyramid, p1, pb, statusBack, err, win, config.klt_pyramid_levels,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01),
                             cv::OPTFLOW_USE_INITIAL_FLOW);
    const Eigen::Vector2d boxLo = lo(), boxHi = hi();
    std::vector<TrackedLine> kept;
    std::vector<double> ts;
    std::vector<Eigen::Vector2d> ps;
    for (std::size_t li = 0; li < lines.size(); ++li) {
      ts.clear();
      ps.clear();
      for (int k = 0; k < n; ++k) {
        const std::size_t i = li * n + k;
        const Eigen::Vector2d q(p1[i].x, p1[i].y);
        if (!status[i] || !statusBack[i] || (q.array() < boxLo.array()).any() || (q.array() > boxHi.array()).any())
          continue;
        if (cv::norm(pb[i] - p0[i]) > config.max_backtrack_error_px) continue;
        ts.push_back((k + 0.5) / n);
        ps.push_back(q);
      }
      if (static_cast<int>(ps.size()) < std::max(2, config.min_samples_tracked)) continue;
      // Total least squares: the line through the mean along the principal direction.
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& p : ps) c += p;
      c /= static_cast<double>(ps.size());
      Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
      for (const auto& p : ps) S += (p - c) * (p - c).transpose();
      S /= static_cast<double>(ps.size());
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(S);
      Eigen::Vector2d dir = es.eigenvectors().col(1);
      const double rms = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
      if (rms > config.max_fit_rms_px) continue;
      const Eigen::Vector2d oldDir = (lines[li].end_px - lines[li].start_px).normalized();
      if (dir.dot(oldDir) < 0) dir = -dir;
      if (dir.dot(oldDir) < std::cos(config.max_angle_change_deg * kDegToRad)) continue;
      const Eigen::Vector2d qa = c + dir * (ps.front() - c).dot(dir);
      const Eigen::Vector2d qb = c + dir * (ps.back() - c).dot(dir);
      const double ta = ts.front(), tb = ts.back();
      TrackedLine l = lines[li];
      l.start_px = qa + (qb - qa) * (0.0 - ta) / (tb - ta);
      l.end_px = qa + (qb - qa) * (1.0 - ta) / (tb - ta);
      if (!clipToBox(l.start_px, l.end_px, boxLo, boxHi)) continue;
      if ((l.end_px - l.start_px).norm() < config.min_length_px) continue;
      setNormalised(l);
      ++l.track_count;
      kept.push_back(l);
    }
    stats.lost = static_cast<int>(lines.size() - kept.size());
    stats.tracked = static_cast<int>(kept.size());
    lines = std::move(kept);
  }

  // True when the segment a-b lies on segment l (same direction, midpoint near its line and span).
  bool duplicates(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const TrackedLine& l) const {
    const Eigen::Vector2d d = (l.end_px - l.start_px).normalized();
    const Eigen::Vector2d u = (b - a).normalized();
    if (std::abs(u.dot(d)) < std::cos(config.duplicate_angle_deg * kDegToRad)) return false;
    const Eigen::Vector2d m = 0.5 * (a + b) - l.start_px;
    const double along = m.dot(d), across = std::abs(m.x() * d.y() - m.y() * d.x());
    const double len = (l.end_px - l.start_px).norm();
    return across < config.duplicate_distance_px && along > -0.5 * (b - a).norm() && along < len + 0.5 * (b - a).norm();
  }

  void detect(const cv::Mat& img, LineTrackStats& stats) {
    const int want = config.max_lines - static_cast<int>(lines.size());
    if (want <= 0 || (want < config.min_missing_to_detect && !lines.empty())) return;
    std::vector<cv::Vec4f> segments;
    lsd->detect(img, segments);
    stats.lsd_segments = static_cast<int>(segments.size());
    struct Candidate {
      Eigen::Vector2d a, b;
      double length;
    };
    std::vector<Candidate> candidates;
    const Eigen::Vector2d boxLo = lo(), boxHi = hi();
    for (const auto& s : segments) {
      Eigen::Vector2d a(s[0], s[1]), b(s[2], s[3]);
      if (!clipToBox(a, b, boxLo, boxHi)) continue;
      const double length = (b - a).norm();
      if (length >= config.min_length_px) candidates.push_back({a, b, length});
    }
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& x, const Candidate& y) { return x.length > y.length; });
    for (const auto& c : candidates) {
      if (static_cast<int>(lines.size()) >= config.max_lines) break;
      if (std::any_of(lines.begin(), lines.end(), [&](const TrackedLine& l) { return duplicates(c.a, c.b, l); }))
        continue;
      TrackedLine l;
      l.id = nextId++;
      l.start_px = c.a;
      l.end_px = c.b;
      setNormalised(l);
      lines.push_back(l);
      ++stats.detected;
    }
  }
};

namespace {
const LineTrackerConfig& checked(const LineTrackerConfig& config, const PinholeCamera& camera) {
  if (camera.width_px <= 0 || camera.height_px <= 0 || !(camera.fx > 0) || !(camera.fy > 0))
    throw std::invalid_argument("LineTracker: camera size and focal lengths must be > 0");
  if (config.max_lines <= 0) throw std::invalid_argument("LineTracker: max_lines must be > 0");
  if (config.samples_per_line < 2 || config.min_samples_tracked > config.samples_per_line)
    throw std::invalid_argument("LineTracker: samples_per_line must be >= 2 and >= min_samples_tracked");
  if (!(config.lsd_scale > 0) || config.lsd_scale > 1)
    throw std::invalid_argument("LineTracker: lsd_scale must be in (0, 1]");
  return config;
}
}  // namespace

LineTracker::LineTracker(const LineTrackerConfig& config, const PinholeCamera& camera)
    : impl_(new Impl(checked(config, camera), camera)) {}

LineTracker::~LineTracker() = default;

TrackedLineFrame LineTracker::track(const GrayImageView& image, double t_s) {
  Impl& I = *impl_;
  const auto t0 = Clock::now();
  const double cpu0 = threadCpuMs();
  checkImageMatchesCamera("LineTracker", image, I.camera);
  const cv::Mat img(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data),
                    static_cast<std::size_t>(image.stride));
  TrackedLineFrame out;
  out.t_s = t_s;
  std::vector<cv::Mat> pyramid;
  const cv::Size win(I.config.klt_window_px, I.config.klt_window_px);
  // Copied (tryReuseInputImage false): the caller's image need not outlive this call.
  cv::buildOpticalFlowPyramid(img, pyramid, win, I.config.klt_pyramid_levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  I.trackInto(pyramid, out.stats);
  const auto tDetect = Clock::now();
  I.detect(img, out.stats);
  out.stats.time_detect_ms = msSince(tDetect);
  out.lines = I.lines;
  I.previousPyramid = std::move(pyramid);
  out.stats.time_ms = msSince(t0);
  out.stats.cpu_ms = threadCpuMs() - cpu0;
  return out;
}

}  // namespace metroloc::vision
