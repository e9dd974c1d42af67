#pragma once
// The odometry stage's work: reads the ingested run, feeds the estimator frame by frame, writes
// the outputs into the stage folder. LIO mode in odometry_run.cpp, VIO mode in vio_run.cpp, fused
// mode (both, and the IMU-centric fusion) in fused_run.cpp.
#include <filesystem>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "formats/ingest/reader.h"
#include "formats/rig.h"
#include "imu/imu_types.h"
#include "odometry/lio_estimator.h"
#include "odometry/vio_estimator.h"
#include "odometry/start_alignment.h"
#include "stagekit/stage.h"
#include "tracked_image_stream.h"
#include "vision/line_tracker.h"
#include "vision/pinhole_camera.h"
#include "vision/point_tracker.h"

namespace metroloc {

void runLidarInertialOdometry(StageContext& ctx);
void runVisualInertialOdometry(StageContext& ctx);
void runFusedOdometry(StageContext& ctx);

// Shared by the modes.
imu::ImuMeasurement measurementOf(const ImuSample& s);
// The upper median (0 for none).
double medianOf(std::vector<double> v);
// The start state at t_state_s: origin and heading from the RTK fixes, attitude and gyro bias from
// the IMU at rest (warns when not georeferenced). InputError naming imu.bin when it fails.
odometry::StartAlignment alignRunStart(StageContext& ctx, const IngestReader& in, const Rig& rig, double t_state_s);
void writeGeorefJson(const std::filesystem::path& file, const odometry::StartAlignment& start);
// The odometry keys (ConfigError naming a bad one); range noise < 0 takes rig.yaml's.
odometry::LioConfig lioConfigOf(const Config& c, const Rig& rig);
odometry::VioConfig vioConfigOf(const Config& c);
vision::PointTrackerConfig trackerConfigOf(const Config& c);
// The line tracker's keys (odometry.vio.lines); nullopt when lines are off.
std::optional<vision::LineTrackerConfig> lineTrackerConfigOf(const Config& c);
vision::PinholeCamera pinholeOf(const CameraRig& cam);
// The first time an image could not be decoded or tracked, a warning (image.problem); counts them.
void warnUntrackedImage(StageContext& ctx, const TrackedImage& image, std::size_t& untracked);
// glibc keeps image-sized buffers on the heap (OpenCV's temporaries; docs/BENCHMARKS.md).
void keepImageBuffersOnHeap();
// vio_diagnostics.json: a column per VioDiagnostics field, the biases of each state.
void writeVioDiagnostics(const std::filesystem::path& file, const std::vector<odometry::VioDiagnostics>& diag,
                         const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& biases);

}  // namespace metroloc
