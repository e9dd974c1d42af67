#pragma once
// MetroVIO: the paper's visual-inertial odometry (section IV.C, equation 9) after VINS-Mono, with
// LiDAR depth for the features. A fixed-lag sliding window over the states at the image times
// (IMU-centric, equation 1), solved with Levenberg-Marquardt in Ceres. Per image:
//   1. IMU propagation from the last state predicts the image-time pose; preintegration (Earth
//      rate and Coriolis removed) gives the IMU factor to the new state;
//   2. the latest de-skewed LiDAR frame, moved into the camera frame at the image time with the
//      predicted motion and the camera-IMU extrinsic, gives depth to the tracked points
//      (vision/lidar_depth.h);
//   3. each tracked point (vision/point_tracker.h, ids across frames) is a feature anchored in the
//      first window frame that saw it, with an inverse depth: from the LiDAR where associated (and
//      then also a prior on it), else triangulated once the anchor and the newest view are far
//      enough apart; reprojection factors tie it to every later window frame that saw it;
//   4. with `use_lines`, each tracked line segment (vision/line_tracker.h) is a line feature
//      anchored in the camera frame of the first window frame that saw it, as an infinite line in
//      the orthonormal representation (odometry/line_landmark.h), triangulated from the anchor and
//      the newest view once their viewing planes are `line_min_triangulation_deg` apart, or from
//      the LiDAR depths along its segment (then with a prior on them, as the points); line
//      reprojection factors (line_factors.h) tie it to every window frame that saw it;
//   5. the window is solved: marginalization prior, IMU factors, reprojection factors of points
//      and lines (Cauchy loss), depth priors, and in the fused mode the IMU odometry's prediction
//      of the newest state; features whose reprojection stays beyond `outlier_px` (lines:
//      `line_outlier_px`) are removed;
//   6. when the window is full the oldest state is marginalised with the point and line features
//      anchored in it (window_prior.h), and it is output.
// Its start is the same static alignment as the LIO's (the vehicle starts at rest): VINS-Mono's
// visual-inertial initialisation (SfM, gravity and scale alignment) is not needed.
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/earth_model.h"
#include "imu/imu_types.h"
#include "odometry/lio_estimator.h"  // ImuState, StateSigmas
#include "vision/lidar_depth.h"
#include "vision/pinhole_camera.h"
#include "vision/line_tracker.h"
#include "vision/point_tracker.h"

namespace metroloc::odometry {

struct VioConfig {
  int window_frames = 10;               // VINS-Mono: 10 keyframes
  double pixel_sigma_px = 1.5;          // VINS-Mono: sqrt information FOCAL_LENGTH / 1.5
  double cauchy_whitened = 1.0;         // Cauchy loss scale on the whitened reprojection residual
  double lidar_depth_sigma_m = 0.05;    // depth prior sigma at the anchor (plus the relative part)
  double lidar_depth_sigma_rel = 0.01;  // share of the depth added to that sigma
  bool use_lidar_depth = true;
  double min_triangulation_deg = 1.0;   // parallax for a feature without LiDAR depth
  double min_depth_m = 0.5, max_depth_m = 80.0;
  double outlier_px = 3.0;              // reprojection error that removes a feature after a solve
  int max_iterations = 4;
  double lidar_max_age_s = 0.25;        // a LiDAR frame older than this gives no depth
  int lidar_point_stride = 1;           // every n-th LiDAR point is de-skewed and projected for depth
  double deskew_step_s = 0.001;
  vision::LidarDepthConfig depth;
  // Line features (PL-VINS): used when the images' tracked lines are given and this is set.
  bool use_lines = false;
  double line_min_triangulation_deg = 2.0;  // angle between the anchor's and the newest viewing planes
  double line_outlier_px = 3.0;             // endpoint distance to the line that removes it after a solve
  // A line is anchored with the LiDAR (and a prior on its endpoints' depths, sigmas as the
  // points') where line_depth_samples points along its segment give at least 3 depths spread over
  // half of it that lie on a 3-D line within line_depth_max_rms_m.
  bool line_lidar_depth = true;
  int line_depth_samples = 7;
  double line_depth_max_rms_m = 0.05;
};

struct VioDiagnostics {
  double t_s = 0.0;
  std::size_t image_index = 0;
  int tracked = 0, detected = 0, lost_flow = 0, lost_backtrack = 0, lost_ransac = 0;
  bool too_few_tracked = false;
  int depth_associated = 0;     // points of this image given a LiDAR depth
  int features_used = 0;        // features with reprojection factors in this solve
  int features_lidar_depth = 0; // ... of which anchored with a LiDAR depth
  int reprojection_factors = 0;
  int outliers_removed = 0;
  double reprojection_rms_px = 0.0;
  // Lines: segments tracked into this image and detected in it; line features with factors in
  // this solve, their reprojection factors (an anchor observation counts), those removed after it,
  // the rms distance of the segments' endpoints to their lines before the removal.
  int lines_tracked = 0, lines_detected = 0;
  int lines_used = 0, line_factors = 0, line_outliers_removed = 0;
  double line_residual_rms_px = 0.0;
  int iterations = 0;
  bool visually_constrained = false;  // at least `min` features in the solve
  // Wall-clock times of the steps, and the CPU time of the whole image (tracking included) on the
  // calling thread: on a shared machine the wall clock also counts other processes' time. The
  // de-skew of the LiDAR frames since the previous image counts in time_depth_ms and the totals.
  // time_track_ms and cpu_track_ms are points and lines; time_track_lines_ms the lines' part.
  double time_track_ms = 0, time_track_lines_ms = 0, time_depth_ms = 0, time_solve_ms = 0, time_marginalize_ms = 0,
         time_total_ms = 0;
  double cpu_track_ms = 0, cpu_depth_ms = 0, cpu_solve_ms = 0, cpu_total_ms = 0;
};

struct VioOutput {
  ImuState state;
  VioDiagnostics diagnostics;
  // IMU from the previous output state to this one (Earth rate removed, ends interpolated).
  std::vector<imu::ImuMeasurement> imu_from_previous;
};

class VioEstimator {
 public:
  VioEstimator(const VioConfig& config, const imu::ImuNoise& noise, const imu::EarthModel& earth,
               const vision::PinholeCamera& camera, const Eigen::Isometry3d& T_imu_camera,
               const Eigen::Isometry3d& T_imu_lidar);
  ~VioEstimator();

  // The state at the first image's time and its uncertainty. Also a restart: the window, the
  // landmarks, the LiDAR depth and the pose prior are dropped (flush() first to keep the window's
  // states); the IMU readings are kept.
  void initialize(const ImuState& start, const StateSigmas& sigmas);
  // Raw IMU readings in time order; they must reach each image's (and LiDAR frame's) end first.
  void addImu(const imu::ImuMeasurement& m);
  // A LiDAR frame (points in the LiDAR frame at t_start_s + t_rel_s[i]): de-skewed to its end with
  // the IMU and kept, in the world frame, as the depth source of the next images.
  void addLidarFrame(double t_start_s, double t_end_s, const std::vector<Eigen::Vector3f>& points_lidar,
                     const std::vector<float>& t_rel_s);
  // The IMU odometry's prediction for the next image's state (fused mode); used once.
  void setPosePrior(const LidarPoseConstraint& prior);
  // One tracked image at t_s (IMU time). Returns the states that left the window (zero or one).
  // `lines`: the image's tracked line segments (used with config.use_lines; may be null).
  std::vector<VioOutput> addImage(std::size_t image_index, const vision::TrackedFrame& frame,
                                  const vision::TrackedLineFrame* lines = nullptr);
  std::vector<VioOutput> flush();

  ImuState latest() const;
  const VioDiagnostics& latestDiagnostics() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc::odometry
