#pragma once
// The line front end of MetroVIO (the paper's section IV.C, after PL-VINS):
//   1. the previous frame's segments are tracked into the new image: `samples_per_line` points
//      along each segment are followed by pyramidal Lucas-Kanade optical flow and tracked back
//      (forward-backward error at most `max_backtrack_error_px`); a line is fitted to the samples
//      that survive (total least squares), and the segment is kept when at least
//      `min_samples_tracked` survived, their rms distance to the fitted line is at most
//      `max_fit_rms_px`, its direction turned by at most `max_angle_change_deg`, and it is still
//      `min_length_px` long after clipping to the image. The new endpoints are the fitted line at
//      the first and last samples, extrapolated to the segment's ends in the segment's parameter.
//      (PL-VINS matches LBD descriptors of segments detected in every image; tracking samples is
//      cheaper, needs no detection on every image, and the reprojection residual uses only the
//      distance of the endpoints to the line, so the endpoints sliding along it does not matter.)
//   2. new segments are detected by LSD (OpenCV's createLineSegmentDetector, restored in OpenCV
//      4.5.1; Debian bookworm's 4.6 has it) on the image scaled by `lsd_scale`, whenever fewer than
//      `max_lines - min_missing_to_detect` are tracked; the longest ones at least `min_length_px`
//      long that do not lie on a tracked segment (midpoint within `duplicate_distance_px` of its
//      line and direction within `duplicate_angle_deg`) fill up to `max_lines`, each with a new id.
// The image given is the one the point tracker tracked (already contrast-equalised).
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "vision/pinhole_camera.h"
#include "vision/point_tracker.h"  // GrayImageView

namespace metroloc::vision {

struct LineTrackerConfig {
  int max_lines = 40;
  int min_missing_to_detect = 10;     // detect when at least this many of max_lines are missing
  double min_length_px = 40.0;        // shorter segments are neither detected nor kept
  double lsd_scale = 0.5;             // LSD's image scale (PL-VINS: 0.5; OpenCV's default 0.8)
  int samples_per_line = 8;
  int min_samples_tracked = 5;
  int klt_window_px = 15;
  int klt_pyramid_levels = 3;
  double max_backtrack_error_px = 1.0;
  double max_fit_rms_px = 1.0;
  double max_angle_change_deg = 10.0;
  double duplicate_distance_px = 5.0;
  double duplicate_angle_deg = 5.0;
  double border_px = 2.0;
};

struct TrackedLine {
  std::uint64_t id = 0;
  Eigen::Vector2d start_px = Eigen::Vector2d::Zero(), end_px = Eigen::Vector2d::Zero();
  // Undistorted normalised coordinates (z = 1) of the endpoints.
  Eigen::Vector2d start_normalised = Eigen::Vector2d::Zero(), end_normalised = Eigen::Vector2d::Zero();
  int track_count = 1;  // frames this segment has been seen in
};

struct LineTrackStats {
  int tracked = 0;        // segments carried over from the previous frame
  int lost = 0;           // segments of the previous frame not carried over
  int detected = 0;       // new segments
  int lsd_segments = 0;   // what LSD found (before the filters), on images where it ran
  double time_ms = 0.0;   // the whole call (wall clock)
  double time_detect_ms = 0.0;
  double cpu_ms = 0.0;    // CPU time of the calling thread
};

struct TrackedLineFrame {
  double t_s = 0.0;
  std::vector<TrackedLine> lines;
  LineTrackStats stats;
};

class LineTracker {
 public:
  LineTracker(const LineTrackerConfig& config, const PinholeCamera& camera);
  ~LineTracker();
  // Tracks the previous frame's segments into `image` (taken at t_s) and detects new ones.
  TrackedLineFrame track(const GrayImageView& image, double t_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc::vision
