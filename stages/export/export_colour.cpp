#include "export_colour.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "formats/rig_pose.h"
#include "stagekit/errors.h"

namespace metroloc {

namespace {

mapping::CameraModel modelOf(const CameraRig& c) {
  mapping::CameraModel m;
  m.width = c.width, m.height = c.height;
  m.fx = c.intrinsics.fx, m.fy = c.intrinsics.fy, m.cx = c.intrinsics.cx, m.cy = c.intrinsics.cy;
  m.distortion = c.distortion;
  return m;
}

// The image as 8-bit grey or BGR; empty when it cannot be decoded.
cv::Mat decode(const CameraImageEntry& e, const Records<std::uint8_t>& bytes) {
  switch (e.encoding) {
    case ImageEncoding::kJpeg:
    case ImageEncoding::kPng: {
      const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()));
      cv::Mat m = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
      if (m.empty() || m.depth() != CV_8U || (m.channels() != 1 && m.channels() != 3)) return {};
      return m;
    }
    case ImageEncoding::kMono8:
      return cv::Mat(int(e.height), int(e.width), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()), e.step);
    case ImageEncoding::kBgr8:
      return cv::Mat(int(e.height), int(e.width), CV_8UC3, const_cast<std::uint8_t*>(bytes.data()), e.step);
    case ImageEncoding::kRgb8: {
      cv::Mat bgr;
      cv::cvtColor(cv::Mat(int(e.height), int(e.width), CV_8UC3, const_cast<std::uint8_t*>(bytes.data()), e.step), bgr,
                   cv::COLOR_RGB2BGR);
      return bgr;
    }
  }
  return {};
}

}  // namespace

ExportColour::ExportColour(const Rig& rig, const IngestReader& reader, const mapping::ColourOptions& options)
    : in_(reader), T_imu_camera_(isometryOf(rig.camera->T_imu_camera)), view_([&] {
        try {
          return mapping::ViewColourer(modelOf(*rig.camera), options);
        } catch (const std::invalid_argument& e) {
          throw InputError((reader.dir() / "rig.yaml").string() + ": camera: " + e.what());
        }
      }()) {
  const auto images = in_.cameraImages();
  stamps_.reserve(images.size());
  for (const auto& e : images) stamps_.push_back(e.t_s);
}

void ExportColour::colourSweep(double t0, double t1, const mapping::TrajectorySampler& trajectory, double max_gap_s,
                               std::vector<mapping::PointSample>& points) {
  if (points.empty() || stamps_.empty()) return;
  // The images taken during the sweep; none: the nearest within 50 ms of its middle.
  std::size_t a = std::lower_bound(stamps_.begin(), stamps_.end(), t0) - stamps_.begin();
  std::size_t b = std::upper_bound(stamps_.begin(), stamps_.end(), t1) - stamps_.begin();
  if (a == b) {
    const double mid = 0.5 * (t0 + t1);
    const auto near = in_.cameraImageNearest(mid);
    if (!near || std::abs(stamps_[*near] - mid) > 0.05) return;
    a = *near, b = *near + 1;
  }
  // The images before this sweep's are not read again: their pages of the mapped camera.bin go
  // back to the kernel (on exp3-long-run they were most of the 1 GB of file pages in the peak).
  if (a > released_ + 50) {
    in_.releaseCameraImages(released_, a);
    released_ = a;
  }
  const std::size_t n = points.size();
  positions_.resize(n);
  for (std::size_t i = 0; i < n; ++i) positions_[i] = points[i].p;
  sums_.assign(3 * n, 0);
  views_.assign(n, 0);
  const auto images = in_.cameraImages();
  for (std::size_t k = a; k < b; ++k) {
    const auto T = trajectory.at(stamps_[k], max_gap_s);
    if (!T) {
      ++no_pose_;
      continue;
    }
    const cv::Mat img = decode(images[k], in_.cameraImageBytes(k));
    if (img.empty() || img.cols != view_.camera().width || img.rows != view_.camera().height) {
      if (unreadable_++ == 0) spdlog::warn("export: camera image {} at {:.3f} s cannot be decoded or is not of the rig's size: skipped (and any more)", k, stamps_[k]);
      continue;
    }
    ++used_;
    mapping::ImageView v;
    v.data = img.data, v.width = img.cols, v.height = img.rows, v.channels = img.channels(), v.step = img.step;
    view_.prepare(v, *T * T_imu_camera_, positions_.data(), n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      std::array<std::uint8_t, 3> rgb;
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        if (!view_.colour(positions_[i], rgb)) continue;
        for (int c = 0; c < 3; ++c) sums_[3 * i + c] += rgb[c];
        ++views_[i];
      }
    });
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (views_[i] == 0) continue;
    points[i].coloured = true;
    for (int c = 0; c < 3; ++c) points[i].rgb[c] = std::uint8_t((sums_[3 * i + c] + views_[i] / 2) / views_[i]);
    ++coloured_;
  }
}

}  // namespace metroloc
