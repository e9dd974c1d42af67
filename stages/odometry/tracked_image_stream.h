#pragma once
// The recording's camera images decoded and tracked (points, and lines when they are on) on a
// thread of their own, in order, a few images ahead of the estimator that takes them. Tracking
// depends on the images only, never on the estimators, so every frame is the one tracking in line
// would give and the stage's results do not change; but decoding and tracking (about half of the
// VIO's time a frame) run on one core while the LIO, the VIO window and the fuser run on the other
// (issue 8: LIO and VIO in parallel, the fused odometry faster than real time on 2 cores).
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "formats/ingest/reader.h"
#include "vision/line_tracker.h"
#include "vision/pinhole_camera.h"
#include "vision/point_tracker.h"

namespace metroloc {

// One image decoded and tracked; `frame` is nullopt when it could not be, `problem` says why
// (naming the file and the image).
struct TrackedImage {
  std::optional<vision::TrackedFrame> frame;
  vision::TrackedLineFrame lines;  // empty without a line tracker
  std::string problem;
};

// Image i of the ingest decoded and tracked, on the calling thread.
TrackedImage decodeAndTrack(const IngestReader& in, std::size_t i, const vision::PinholeCamera& camera,
                            vision::PointTracker& tracker, vision::LineTracker* lineTracker);

class TrackedImageStream {
 public:
  // Tracks images first, first + 1, ... of `in` with the trackers (which it then owns the use of
  // until destroyed), at most `ahead` images ahead of take().
  TrackedImageStream(const IngestReader& in, const vision::PinholeCamera& camera, vision::PointTracker& tracker,
                     vision::LineTracker* lineTracker, std::size_t first, std::size_t ahead = 4);
  ~TrackedImageStream();  // stops the thread (images not taken are dropped)
  TrackedImageStream(const TrackedImageStream&) = delete;
  TrackedImageStream& operator=(const TrackedImageStream&) = delete;

  // Image i, which must be the next one in order (throws std::logic_error otherwise); rethrows
  // what tracking it threw.
  TrackedImage take(std::size_t i);

 private:
  void run();
  const IngestReader& in_;
  const vision::PinholeCamera camera_;
  vision::PointTracker& tracker_;
  vision::LineTracker* lineTracker_;
  const std::size_t end_, ahead_;
  std::size_t next_;  // the next image take() gives
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<TrackedImage> queue_;
  std::exception_ptr error_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace metroloc
