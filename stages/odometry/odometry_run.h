#pragma once
// The odometry stage's work: reads the ingested run, feeds the estimator frame by frame, writes
// the outputs into the stage folder. LIO mode in odometry_run.cpp, VIO mode in vio_run.cpp.
#include <filesystem>

#include "formats/ingest/reader.h"
#include "formats/rig.h"
#include "imu/imu_types.h"
#include "odometry/start_alignment.h"
#include "stagekit/stage.h"

namespace metroloc {

void runLidarInertialOdometry(StageContext& ctx);
void runVisualInertialOdometry(StageContext& ctx);

// Shared by the modes.
imu::ImuMeasurement measurementOf(const ImuSample& s);
// The start state at t_state_s: origin and heading from the RTK fixes, attitude and gyro bias from
// the IMU at rest (warns when not georeferenced). InputError naming imu.bin when it fails.
odometry::StartAlignment alignRunStart(StageContext& ctx, const IngestReader& in, const Rig& rig, double t_state_s);
void writeGeorefJson(const std::filesystem::path& file, const odometry::StartAlignment& start);

}  // namespace metroloc
