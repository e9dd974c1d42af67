#pragma once
// The point front end of MetroVIO, as VINS-Mono's feature tracker (the paper's section IV.C):
//   1. optional contrast equalisation (CLAHE) for the dark tunnel images;
//   2. the previous frame's points are tracked into the new image by pyramidal Lucas-Kanade
//      optical flow, then tracked back; a point whose backward track misses its start by more than
//      `max_backtrack_error_px` is dropped (flow that slid along an edge or onto a repeated pattern);
//   3. outliers are removed by RANSAC on the fundamental matrix between the undistorted points
//      (as VINS, on a virtual camera of focal `ransac_focal_px`, threshold `ransac_threshold_px`);
//   4. new corners (Shi-Tomasi "good features to track") fill the image up to `max_points`, at least
//      `min_distance_px` from every tracked point, each with a new id, whenever at least
//      `min_missing_to_detect` points are missing (or none is left).
// Every point carries its id across frames and the number of frames it has been tracked. When
// fewer than `min_tracked` points survive tracking, the frame is reported (`too_few_tracked`);
// since an image short of points always gets new corners, tracking resumes as soon as the image
// has texture again.
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "vision/pinhole_camera.h"

namespace metroloc::vision {

// An 8-bit grey image in memory (not owned).
struct GrayImageView {
  int width = 0, height = 0;
  int stride = 0;  // bytes a row
  const std::uint8_t* data = nullptr;
};

// Throws std::invalid_argument ("<who>: image is WxH, the camera WxH") unless the image has the camera's size.
void checkImageMatchesCamera(const char* who, const GrayImageView& image, const PinholeCamera& camera);

struct PointTrackerConfig {
  int max_points = 150;              // VINS-Mono: 150
  double min_distance_px = 30.0;     // between detected corners (VINS-Mono: 30)
  // Corners are detected when at least this many of max_points are missing (VINS-Mono detects on
  // every image; the detector is the tracker's largest cost and a few missing points do not matter).
  int min_missing_to_detect = 15;
  double quality_level = 0.01;       // of goodFeaturesToTrack, relative to the strongest corner
  int klt_window_px = 15;            // VINS-Mono: 21 x 21 (more accurate, slower: docs/ODOMETRY.md)
  int klt_pyramid_levels = 3;
  double max_backtrack_error_px = 0.5;
  double ransac_threshold_px = 1.0;  // VINS-Mono: F_THRESHOLD 1.0
  double ransac_focal_px = 460.0;    // VINS-Mono's virtual focal length for the threshold
  int min_tracked = 20;              // fewer tracked points: the frame is reported
  double border_px = 2.0;
  bool equalize = true;              // CLAHE before tracking (dark tunnels)
  double clahe_clip_limit = 3.0;
  int clahe_tiles = 8;
};

struct TrackedPoint {
  std::uint64_t id = 0;
  Eigen::Vector2d uv_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d xy_normalised = Eigen::Vector2d::Zero();  // undistorted, z = 1
  int track_count = 1;                                      // frames this point has been seen in
};

struct TrackStats {
  int tracked = 0;            // points carried over from the previous frame (after every check)
  int lost_flow = 0;          // optical flow failed or left the image
  int lost_backtrack = 0;     // backward flow did not return to the start
  int lost_ransac = 0;        // rejected by the fundamental-matrix RANSAC
  int detected = 0;           // new corners
  bool too_few_tracked = false;
  double time_ms = 0.0;      // the whole call (wall clock); its parts:
  double time_equalize_ms = 0.0, time_flow_ms = 0.0, time_ransac_ms = 0.0, time_detect_ms = 0.0;
  double cpu_ms = 0.0;       // CPU time of the calling thread (OpenCV set to one thread: all of it)
};

struct TrackedFrame {
  double t_s = 0.0;
  std::vector<TrackedPoint> points;
  TrackStats stats;
};

class PointTracker {
 public:
  PointTracker(const PointTrackerConfig& config, const PinholeCamera& camera);
  ~PointTracker();
  // Tracks the previous frame's points into `image` (taken at t_s) and detects new ones.
  TrackedFrame track(const GrayImageView& image, double t_s);
  // The last image tracked, after the contrast equalisation (valid until the next track()): what
  // the line tracker works on.
  GrayImageView lastImage() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc::vision
