#pragma once
// What the full-batch refinement takes and gives (no files, no command line: the stage wires
// them). Frames: the world is the local ENU frame of the RTK start (the odometry's), states are
// the IMU's (T_world_imu), clusters are in the IMU frame of their keyframe.
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/imu_types.h"
#include "lidar/point_cluster.h"
#include "odometry/lio_estimator.h"

namespace metroloc::refine {

using odometry::ImuState;

// One LiDAR frame's features as the odometry left them: point clusters in the IMU frame at the
// frame's state time, each with the world voxel it was binned in (planes) or its rail side.
struct FrameFeatures {
  double t_s = 0.0;
  odometry::DeskewMotion deskew;  // the motion the clusters are de-skewed with (refine/deskew_correction.h)
  std::vector<lidar::PointCluster> planes;
  std::vector<lidar::PointCluster> rails[2];  // left, right
  std::vector<lidar::PointCluster> edges;     // depth-continuous edges (short line pieces)
};

// An RTK fix of the GNSS antenna, converted into the world frame.
struct GnssPosition {
  double t_s = 0.0;
  Eigen::Vector3d p_world_antenna = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Identity();
};

struct WheelSpeedSample {
  double t_s = 0.0;
  double speed_m_s = 0.0;
};

struct RefineInput {
  std::vector<ImuState> keyframes;          // initial states (the odometry's), strictly increasing t_s
  std::vector<FrameFeatures> features;      // one per keyframe
  std::vector<imu::ImuMeasurement> imu;     // raw readings covering the keyframes
  imu::ImuNoise noise;
  std::vector<GnssPosition> gnss;           // RTK fixes (empty: unanchored, see RefineConfig)
  Eigen::Vector3d lever_arm_imu_m = Eigen::Vector3d::Zero();  // antenna in the IMU frame
  Eigen::Vector3d lidar_origin_imu_m = Eigen::Vector3d::Zero();  // where the LiDAR's rays start, IMU frame
  std::vector<WheelSpeedSample> wheel;      // used when RefineConfig::use_wheel_odometer
};

struct RefineConfig {
  int outer_rounds = 3;               // re-associate landmarks, then solve; this many times
  int max_iterations = 15;            // Levenberg-Marquardt iterations per round
  double function_tolerance = 1e-7;   // a round converges when the cost falls by less than this fraction
  double initial_trust_region_radius = 1e12;  // Levenberg-Marquardt's first radius each round (1 / damping)
  int threads = 0;                    // 0: all cores
  // "sparse_schur" (landmarks eliminated first, the keyframes' reduced system factored by
  // CHOLMOD) or "sparse_normal_cholesky" (CHOLMOD on the whole normal equations). Same solution;
  // on exp2 the Schur form is 10x faster per iteration (docs/REFINE.md).
  std::string linear_solver = "sparse_schur";
  // Landmarks. Plane voxels: the world grid the odometry binned planes in; rails: 2 m pieces.
  double plane_voxel_m = 0.5;
  double rail_voxel_m = 2.0;
  int min_observations = 3;           // keyframes that must see a landmark
  // A landmark keeps the observations of at most this many consecutive keyframes (around the
  // median of those that saw it; 0: all). The normal equations' fill is the band of keyframes that
  // share landmarks, so this bounds the solver's time and memory per keyframe (docs/REFINE.md).
  int max_landmark_span_keyframes = 30;
  double max_plane_thickness_m = 0.04;  // of the merged landmark (sqrt of its smallest eigenvalue)
  double max_rail_spread_m = 0.05;      // across the merged rail piece
  double min_plane_extent_m = 0.05;     // a merged plane narrower than this (sqrt of its middle eigenvalue) is a strip
  double outlier_distance_m = 0.15;     // an observation's centroid this far from its landmark: dropped
  double outlier_angle_deg = 10.0;      // or its own normal / direction this far from the landmark's
  // A plane landmark whose normal is within this angle (deg) of perpendicular to the track there
  // (the lining, walls, floor of a tunnel) keeps its normal exactly perpendicular to it: it then
  // says nothing about where along the track the keyframes are. What such planes seem to say
  // about it comes from the curvature inside their voxels seen from changing viewpoints and is
  // biased (measured in docs/REFINE.md). 0: every plane is free.
  double plane_parallel_angle_deg = 0.0;
  // Plane observations whose centroid is farther than this from the LiDAR are not used (0: all).
  // Far lining is seen at grazing incidence, where its relief (joint grooves, bolt pockets) hides a
  // different part of each voxel from each viewpoint; a forward-looking LiDAR always looks from
  // behind, so the error has one sign: at the true poses such observations pull their keyframes
  // towards the landmark by about 0.1 % of the range, and the refined run shrank along the track
  // by 0.17 % (docs/REFINE.md).
  double max_plane_range_m = 8.0;
  // Edges: an observation joins the edge landmark whose line passes within edge_match_distance_m
  // of its centre, within edge_match_angle_deg, overlapping it along the line; else it starts one.
  bool use_edges = true;
  double edge_match_distance_m = 0.05;
  double edge_match_angle_deg = 10.0;
  double max_edge_spread_m = 0.03;
  double edge_sigma_m = 0.03;
  // Weights: per-point sigma, effective points per observation (capped), thickness part weight.
  double plane_sigma_m = 0.03;
  double rail_sigma_m = 0.02;
  double max_effective_points = 20.0;
  double thickness_weight = 1.0;
  double huber_whitened = 3.0;        // Huber threshold on a LiDAR residual block's whitened norm
  // RTK fixes: the fix's covariance times this squared (RTK errors are time-correlated; 1 keeps them).
  double gnss_sigma_scale = 1.0;
  // The share of each fix's variance that is time-correlated (first-order Gauss-Markov with time
  // constant gnss_correlation_s), estimated as an error state per fix; 0: fixes independent.
  double gnss_correlated_fraction = 0.5;
  double gnss_correlation_s = 20.0;
  double gnss_max_dt_s = 0.06;        // a fix further than this from every keyframe is not used
  // Weak priors on the first keyframe's pose that keep the gauge defined however few fixes there are.
  double first_pose_sigma_m = 10.0, first_pose_sigma_rad = 0.05;
  // The biases at the first keyframe: zero with the IMU's turn-on
  // spread. At rest the accelerometer cannot tell a horizontal bias from a tilt (f = -R^T g + b),
  // and on a straight track at constant speed it still cannot; without this prior the tilt is
  // free, and a tilt error dt makes an along-track acceleration error g dt (0.5 mrad: 1.6 m in
  // 25 s). The prior's sigma sets how well the tilt is known: 2e-3 m/s^2 is 0.2 mrad.
  double first_accel_bias_sigma_m_s2 = 2e-3, first_gyro_bias_sigma_rad_s = 5e-6;
  // Without fixes: the first keyframe is held at its odometry pose (allow_unanchored).
  bool anchored = true;
  double unanchored_sigma_m = 0.001, unanchored_sigma_rad = 1e-4;
  // Wheel odometer as a speed factor with an estimated scale (prior 1 +- wheel_scale_sigma).
  bool use_wheel_odometer = false;
  double wheel_sigma_m_s = 0.05;
  double wheel_scale_sigma = 0.02;
  double wheel_min_speed_m_s = 0.5;   // slower keyframes get no wheel factor (slip, quantisation)
  // Marginal position covariance for every n-th keyframe (interpolated between); 0: none.
  int uncertainty_every = 1;
  // Before each outer round after the first, the clusters are re-de-skewed with the current
  // estimate of each keyframe's velocity and gyro bias (refine/deskew_correction.h).
  bool redeskew = true;
};

// Residuals of one factor kind at the solution.
struct FactorResiduals {
  std::string kind;
  std::size_t blocks = 0;
  double cost = 0.0;            // Ceres cost (0.5 sum of squares, robust loss applied)
  double rms_whitened = 0.0;    // RMS of the whitened residual components
  double rms_metric = 0.0;      // planes, rails: centroid distance, m; gnss: position, m; else 0
};

struct RoundSummary {
  std::size_t plane_landmarks = 0, rail_landmarks = 0, edge_landmarks = 0;
  std::size_t parallel_plane_landmarks = 0;  // held parallel to the track (plane_parallel_angle_deg)
  std::size_t plane_observations = 0, rail_observations = 0, edge_observations = 0, rejected_observations = 0;
  std::size_t far_plane_observations = 0;  // beyond max_plane_range_m, not used
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double time_s = 0.0;
  double time_residuals_s = 0.0, time_jacobians_s = 0.0, time_linear_solver_s = 0.0;  // Ceres' own split
  double time_association_s = 0.0;  // re-de-skew and landmark association, before the solve
  double time_setup_s = 0.0;        // the problem's build: IMU preintegration, residual blocks
  double time_preprocess_s = 0.0;   // Ceres' preprocessor (ordering, the Schur structure)
  std::string termination;
};

struct RefineResult {
  std::vector<ImuState> keyframes;
  // Marginal covariance of each keyframe's position (world frame), m^2; empty when not computed.
  std::vector<Eigen::Matrix3d> position_covariance;
  std::vector<RoundSummary> rounds;
  std::vector<FactorResiduals> residuals;  // at the solution
  double cost_before = 0.0, cost_after = 0.0;
  // Map consistency: median over the final plane landmarks of the merged cluster's thickness
  // (sqrt of the smallest surface eigenvalue), with the odometry's and with the refined poses.
  double plane_spread_before_m = 0.0, plane_spread_after_m = 0.0;
  double wheel_scale = 1.0;
  std::size_t gnss_fixes_used = 0;
  double solve_time_s = 0.0, uncertainty_time_s = 0.0;
  std::string uncertainty_note;   // why position_covariance is empty, when it is
  int uncertainty_bandwidth = 0;  // of the keyframes' information once the landmarks are eliminated
};

}  // namespace metroloc::refine
