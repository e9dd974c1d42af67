#pragma once
// The full-batch refinement of a whole run: one nonlinear least-squares problem over every
// keyframe state (pose, velocity, accelerometer and gyroscope biases), solved with Ceres
// (Levenberg-Marquardt, SPARSE_NORMAL_CHOLESKY on SuiteSparse CHOLMOD, multi-threaded):
//   - IMU preintegration factors between consecutive keyframes (equation 2; Earth rate and
//     Coriolis removed with the current attitude and velocity, WGS 84 normal gravity);
//   - plane and rail landmarks tied to every keyframe that saw them, in the point-cluster form
//     (refine/landmark_factors.h), under a Huber loss;
//   - the RTK fixes as antenna position priors with their covariance, through the lever arm;
//   - optionally the wheel odometer as a forward-speed factor with an estimated scale;
//   - weak priors on the first keyframe that keep the gauge defined (or, unanchored, a firm one).
// Outer rounds alternate re-associating the landmarks from the current trajectory and solving.
// Memory is the clusters' statistics (no raw points), linear in the run's length.
#include <functional>
#include <vector>

#include "imu/earth_model.h"
#include "odometry/imu_rate_trajectory.h"
#include "refine/refine_problem.h"

namespace metroloc::refine {

// `onRound(round, summary)` after each outer round, `onIteration(round, iteration)` after each
// Levenberg-Marquardt iteration (progress). Throws std::invalid_argument for inconsistent input
// (no keyframes, features not one per keyframe, IMU not covering them). With config.redeskew the
// input's clusters are re-de-skewed in place with the refined motion (FrameFeatures::deskew says
// with which).
RefineResult refineBatch(RefineInput& input, const RefineConfig& config, const imu::EarthModel& earth,
                         const std::function<void(int, const RoundSummary&)>& onRound = {},
                         const std::function<void(int, int)>& onIteration = {});

// The refined trajectory at IMU rate: strapdown between consecutive refined keyframes, joined to
// pass through each (odometry/imu_rate_trajectory.h).
std::vector<odometry::TimedPose> refinedImuRatePoses(const std::vector<ImuState>& keyframes,
                                                     const std::vector<imu::ImuMeasurement>& imu,
                                                     const imu::EarthModel& earth);

}  // namespace metroloc::refine
