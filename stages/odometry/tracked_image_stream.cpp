#include "tracked_image_stream.h"

#include <stdexcept>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace metroloc {

TrackedImage decodeAndTrack(const IngestReader& in, std::size_t i, const vision::PinholeCamera& camera,
                            vision::PointTracker& tracker, vision::LineTracker* lineTracker) {
  TrackedImage out;
  const auto bytes = in.cameraImageBytes(i);
  cv::Mat img;
  const auto& e = in.cameraImages()[i];
  if (e.encoding == ImageEncoding::kMono8) {
    img = cv::Mat(static_cast<int>(e.height), static_cast<int>(e.width), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()), e.step);
  } else {
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()));
    img = cv::imdecode(raw, cv::IMREAD_GRAYSCALE);
  }
  if (img.empty() || img.cols != camera.width_px || img.rows != camera.height_px) {
    out.problem = (in.dir() / "camera.bin").string() + ": image " + std::to_string(i) + " " +
                  (img.empty() ? "could not be decoded" : "does not match rig.yaml camera.width/height");
    return out;
  }
  out.frame = tracker.track({img.cols, img.rows, static_cast<int>(img.step), img.data}, e.t_s);
  if (lineTracker) out.lines = lineTracker->track(tracker.lastImage(), e.t_s);
  return out;
}

TrackedImageStream::TrackedImageStream(const IngestReader& in, const vision::PinholeCamera& camera,
                                       vision::PointTracker& tracker, vision::LineTracker* lineTracker, std::size_t first,
                                       std::size_t ahead)
    : in_(in), camera_(camera), tracker_(tracker), lineTracker_(lineTracker), end_(in.cameraImages().size()),
      ahead_(ahead < 1 ? 1 : ahead), next_(first) {
  thread_ = std::thread([this] { run(); });
}

TrackedImageStream::~TrackedImageStream() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  space_.notify_all();
  thread_.join();
}

void TrackedImageStream::run() {
  for (std::size_t i = next_; i < end_; ++i) {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      space_.wait(lock, [&] { return stop_ || queue_.size() < ahead_; });
      if (stop_) return;
    }
    TrackedImage item;
    try {
      item = decodeAndTrack(in_, i, camera_, tracker_, lineTracker_);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      ready_.notify_all();
      return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.push_back(std::move(item));
    ready_.notify_all();
  }
}

TrackedImage TrackedImageStream::take(std::size_t i) {
  if (i != next_) throw std::logic_error("TrackedImageStream::take: image " + std::to_string(i) + " asked, " + std::to_string(next_) + " is next");
  if (i >= end_) throw std::out_of_range("TrackedImageStream::take: image " + std::to_string(i) + " of " + std::to_string(end_));
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait(lock, [&] { return !queue_.empty() || error_; });
  if (queue_.empty()) std::rethrow_exception(error_);
  TrackedImage item = std::move(queue_.front());
  queue_.pop_front();
  ++next_;
  lock.unlock();
  space_.notify_all();
  return item;
}

}  // namespace metroloc
