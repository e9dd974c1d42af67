#pragma once
// The IMU odometry of the fused mode (MetroLoc, section IV.A, equation 3): IMU-centric. A fixed-lag
// sliding window over IMU states (equation 1: T_world_imu, v_world, accelerometer and gyroscope
// biases) at the LiDAR frame ends, joined by IMU preintegration factors (equation 2), with a
// marginalization prior (E_m, odometry/window_prior.h). LIO and VIO are not trusted globally: each
// delivers relative-pose constraints (e_LIO, e_VIO) with covariances (W_ij) between two states,
// which correct the IMU's biases and drift; where neither delivers one, the IMU alone carries the
// states. predict() is the IMU propagation from the newest state (the IMU-rate pose), which the
// stage feeds back to LIO and VIO as their prior for the next frame (equation 8's e_imuodom).
#include <cstdint>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "imu/earth_model.h"
#include "imu/imu_types.h"
#include "odometry/lio_estimator.h"  // ImuState, StateSigmas, LidarPoseConstraint

namespace metroloc::odometry {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct FusedConfig {
  int window_states = 10;  // states (LiDAR frame ends) in the window: 1 s at 10 Hz
  int max_iterations = 6;
  // The window's solver: our own dense Levenberg-Marquardt (odometry/dense_window_solver.h), or
  // Ceres's (sparse normal Cholesky), which it replaced for speed (docs/BENCHMARKS.md).
  bool dense_solver = true;
  // Levenberg-Marquardt's first trust region: large, as the window starts at its last solution
  // and the new state's IMU prediction, where one Gauss-Newton step is right (Ceres's default is
  // 1e4: five or six damped steps; docs/ODOMETRY.md).
  double initial_trust_region = 1e10;
  // The LIO relative constraint's covariance: this share of the sum of the two frames' LiDAR pose
  // covariances (consecutive frames are registered to the same map, and most of their error is
  // that map's, common to both: it cancels in their relative motion), plus a floor (metres,
  // radians) for what the LiDAR's own information does not know.
  double lio_relative_variance_share = 0.01;
  double lio_sigma_floor_m = 0.0001;
  double lio_sigma_floor_rad = 0.00002;
  // Model the two frames' LiDAR errors as correlated by 1 - share but of unequal size
  // (relativeFromAbsolute), instead of the share of their sum alone.
  bool lio_correlated_errors = true;
  // The VIO's relative constraint: sigma = base + share of the distance travelled (translation,
  // each axis), and a rotation sigma per axis.
  double vio_sigma_m = 0.005;
  double vio_sigma_per_m = 0.01;
  double vio_sigma_rad = 0.002;
  // The prediction's uncertainty from the newest state's velocity, metres per second.
  double prediction_velocity_sigma_m_s = 0.02;
  // The VIO's consistency gate: a VIO constraint ending at the new state whose squared whitened
  // residual (6 degrees of freedom) at the window's solution exceeds this is dropped and the
  // window solved again without it (22.46: the chi-square 99.9 % point). The VIO's sigmas are a
  // model, not its own covariance: a VIO that has lost scale or left the track in the dark still
  // calls itself visually constrained, and the LIO and the IMU outvote it here. 0: no gate.
  double vio_gate_chi2 = 22.46;
  // A state added as standing still (addState's `standstill`: the stage's wheel odometer and IMU,
  // odometry/standstill_detector.h) gets a zero-velocity factor with this sigma, m/s: the
  // relative constraints between states 0.1 s apart cannot hold a slow creep (docs/ODOMETRY.md).
  double standstill_velocity_sigma_m_s = 0.002;
  // After each solve, move the window back rigidly (about the vertical) so that its oldest state
  // keeps its position and yaw, as VINS-Mono re-anchors its window. Nothing in the window observes
  // them but the marginal prior, whose pull can slide the whole window and make the fixed-lag
  // output jump (exp1 seed 112: 0.23 m in one update); but that pull also carries the smoother's
  // correction of the position from newer velocity information, which the demo runs gain from.
  // Off by default (docs/ODOMETRY.md "Window slides").
  bool hold_gauge = false;
};

// Which sensors constrained a state (besides the IMU, which always does).
// kSensorStandstill: the stage's zero-motion constraint where the vehicle stood still
// (odometry/standstill_detector.h).
enum SensorBits : std::uint8_t { kSensorLio = 1, kSensorVio = 2, kSensorStandstill = 4 };

// A relative-pose measurement between the states at t_from_s and t_to_s: T_from_to =
// T_world_from^-1 T_world_to, information in [translation in the from frame (1/m^2), rotation
// (right perturbation, in the to frame, 1/rad^2)] (odometry/relative_pose_factor.h).
struct RelativePoseConstraint {
  std::uint8_t sensor = 0;  // a SensorBits value
  double t_from_s = 0.0, t_to_s = 0.0;
  Eigen::Isometry3d T_from_to = Eigen::Isometry3d::Identity();
  Matrix6d information = Matrix6d::Zero();
};

// From two absolute poses with their information ([position world, rotation world left
// perturbation]; may be rank-deficient: degenerate directions carry none): their covariances
// C_i, C_j mapped to the relative motion, summed, scaled by `share`, plus the floor. With
// `correlated`, the two frames' errors are modelled as correlated by 1 - share but of unequal
// size, which adds (1 - share) (sqrt(C_j) - sqrt(C_i))^2: the exact covariance of the
// difference (in one dimension, s_i^2 + s_j^2 - 2 (1 - share) s_i s_j), which the share alone
// understates wherever the two frames are constrained differently well. The directions that
// either frame has no information in are marginalised out of the result (nearly parallel ones
// of the two frames as one).
RelativePoseConstraint relativeFromAbsolute(std::uint8_t sensor, double t_i_s, const Eigen::Isometry3d& T_world_i,
                                            const Matrix6d& information_i, double t_j_s,
                                            const Eigen::Isometry3d& T_world_j, const Matrix6d& information_j,
                                            double share, double floor_sigma_m, double floor_sigma_rad,
                                            bool correlated);
// From two poses with a fixed translation and rotation sigma per axis.
RelativePoseConstraint relativeWithSigmas(std::uint8_t sensor, double t_i_s, const Eigen::Isometry3d& T_world_i,
                                          double t_j_s, const Eigen::Isometry3d& T_world_j, double sigma_m,
                                          double sigma_rad);

struct FusedDiagnostics {
  double t_s = 0.0;
  std::uint8_t sensors = 0;  // SensorBits of the constraints that ended at this state (after the gate)
  int vio_rejected = 0;      // VIO constraints ending here that the consistency gate dropped
  double vio_chi2 = 0.0;     // the largest squared whitened residual of those VIO constraints
  int iterations = 0;
  double time_solve_ms = 0.0, time_marginalize_ms = 0.0;
};

struct FusedOutput {
  ImuState state;
  FusedDiagnostics diagnostics;
  std::vector<imu::ImuMeasurement> imu_from_previous;  // Earth rate removed, ends interpolated
};

// The IMU prediction of the state at a time, with the covariance of its pose ([position world,
// rotation world left perturbation]) relative to the newest window state.
struct ImuPrediction {
  ImuState state;
  Matrix6d covariance = Matrix6d::Zero();
  double t_from_s = 0.0;  // the newest window state's time
};

class ImuCentricFuser {
 public:
  ImuCentricFuser(const FusedConfig& config, const imu::ImuNoise& noise, const imu::EarthModel& earth);
  ~ImuCentricFuser();

  void initialize(const ImuState& start, const StateSigmas& sigmas);
  // Raw IMU readings in time order; they must reach each new state's time before it is added.
  void addImu(const imu::ImuMeasurement& m);
  // A new state at t_s (after the newest), predicted by the IMU, with the constraints that end at
  // it (each from a state still in the window; others are ignored). Solves the window; returns
  // the states that left it (zero or one).
  // `standstill`: the vehicle stood still from the newest state to this one; the new state gets a
  // zero-velocity factor (FusedConfig::standstill_velocity_sigma_m_s).
  std::vector<FusedOutput> addState(double t_s, const std::vector<RelativePoseConstraint>& constraints,
                                    bool standstill = false);
  std::vector<FusedOutput> flush();

  // The newest window state (after the last solve) and the IMU propagation from it to t_s.
  ImuState newest() const;
  // The newest state's diagnostics so far (its sensors after the gate, the VIO's chi-square).
  FusedDiagnostics newestDiagnostics() const;
  ImuPrediction predict(double t_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc::odometry
