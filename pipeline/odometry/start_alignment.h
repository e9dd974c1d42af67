#pragma once
// The start of a run: the vehicle stands still outdoors with an RTK fix, then drives off along
// the track. From that, the odometry's frame and first state:
//  - origin: the mean antenna position of the fixes at rest (geodetic, WGS 84): the local ENU
//    frame's origin and the run's georeference;
//  - roll and pitch: from the mean specific force at rest (gravity);
//  - heading: the direction of the RTK track over the first metres of motion (a line fitted to
//    the fixes, pointing the way the vehicle went): a tactical IMU cannot find north by itself
//    (its gyro bias, 0.5-1 deg/h, is not small against the Earth's 15 deg/h);
//  - gyro bias: the mean rate at rest less the Earth's rotation; accelerometer bias: only its
//    component along gravity is observable at rest;
//  - the IMU's position: the antenna's less the lever arm.
// Without usable fixes the frame is gravity-aligned at the IMU's start with heading 0, and says so.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "imu/imu_types.h"
#include "odometry/lio_estimator.h"

namespace metroloc::odometry {

struct GnssObservation {
  double t_s = 0.0;
  double lat_deg = 0.0, lon_deg = 0.0, h_m = 0.0;  // WGS 84, ellipsoidal
  int status = -1;                                 // NavSatStatus: < 0 no fix
  double horizontal_sigma_m = 0.0;                 // from the fix's covariance
};

struct StartAlignmentConfig {
  double max_fix_sigma_m = 0.1;         // fixes less precise than this are not RTK: unused
  double motion_threshold_m = 0.15;     // the vehicle moves once the antenna is this far from its first fix
  double rest_margin_s = 2.0;           // rest ends this long before that (a jerk-limited start creeps)
  double max_rest_s = 10.0;             // IMU averaging at rest uses at most this long
  double heading_min_m = 3.0;           // heading fit: fixes this far ...
  double heading_max_m = 40.0;          // ... to this far from the rest position
  int heading_min_fixes = 10;
  // White noise of the gyro and accelerometer: they set how well the rest determines the gyro bias
  // (ARW / sqrt(T)) and the tilt.
  double gyro_noise_rad_s_sqrt_hz = 4.363e-5;
  double accel_noise_m_s2_sqrt_hz = 1.167e-3;
  double gyro_bias_prior_rad_s = 5e-6;  // turn-on bias spread, for when the rest is long
};

struct StartAlignment {
  bool georeferenced = false;
  double lat_deg = 0.0, lon_deg = 0.0, h_m = 0.0;  // the ENU origin
  std::string heading_source;                      // "rtk_track" | "none"
  double heading_deg = 0.0;                        // of the IMU x axis, ENU yaw (0 east, 90 north)
  double heading_sigma_deg = 0.0;
  double rest_end_s = 0.0;                         // the vehicle is at rest until here
  int rest_fixes = 0, heading_fixes = 0;
  ImuState state;                                  // at the requested time
  StateSigmas sigmas;
};

// `imu`: the raw samples of (at least) the rest period; `t_state_s`: the time of the first state
// (must lie in the rest period). Throws std::runtime_error with the reason when the start cannot
// be aligned (no rest at the start, t_state_s after the vehicle moved, too few IMU samples).
StartAlignment alignStart(const std::vector<imu::ImuMeasurement>& imu, const std::vector<GnssObservation>& fixes,
                          const Eigen::Vector3d& lever_arm_imu_m, double t_state_s, const StartAlignmentConfig& config);

// The start of a segment of a run (docs/ODOMETRY.md, "Segments"): a given state (from another pass
// over the run) carried by strapdown propagation with `imu` (raw readings, biases held at the
// state's) from its time to t_s, the segment's first LiDAR frame end. `g_world` is the gravity
// there. Over the fraction of a second this spans the Earth's rate is left in (7e-5 rad/s x 0.1 s).
// Throws std::runtime_error when t_s is before the state or `imu` does not reach t_s.
ImuState carryStateForward(const ImuState& state, const std::vector<imu::ImuMeasurement>& imu, double t_s,
                           const Eigen::Vector3d& g_world);

}  // namespace metroloc::odometry
