// metroloc-odometry: the MetroLoc front end over a whole run. Reads RUN/ingest/ (never truth/),
// writes RUN/odometry/: trajectory.tum (IMU rate), frames.tum (LiDAR frame ends), georef.json,
// diagnostics.json, rail_points.bin, features.bin (docs/RUN_FOLDER.md, formats/README.md).
#include "odometry_run.h"
#include "stagekit/errors.h"
#include "stagekit/stage.h"

using namespace metroloc;

int main(int argc, char** argv) {
  const StageSpec spec{"odometry",
                       "IMU-centric odometry: LiDAR-inertial (MetroLIO, mode lio: rail, edge and plane features) or visual-inertial (MetroVIO, mode vio: tracked points with LiDAR depth) in a sliding window, or both fused IMU-centrically (MetroLoc, mode fused)",
                       "ingest/ (imu, lidar, camera in vio and fused mode, gnss for the start's origin and heading), ingest/rig.yaml",
                       "odometry/: trajectory.tum frames.tum georef.json diagnostics.json rail_points.bin features.bin (vio, fused: vio_diagnostics.json; fused: lio_frames.tum)"};
  return runStage(argc, argv, spec, [](StageContext& ctx) {
    const std::string mode = ctx.stageConfig().getString("mode");
    if (mode != "lio" && mode != "vio" && mode != "fused")
      throw ConfigError("odometry.mode: '" + mode + "' is not one of lio, vio, fused");
    const Config& c = ctx.stageConfig();
    if (mode != "lio" && (c.getDouble("segment.start_s") != 0 || c.getDouble("segment.end_s") != 0 ||
                          !c.getString("segment.start_state").empty()))
      throw ConfigError("odometry.segment: only mode lio runs in segments (mode is '" + mode + "')");
    ctx.requireStage("ingest");
    if (mode == "vio")
      runVisualInertialOdometry(ctx);
    else if (mode == "fused")
      runFusedOdometry(ctx);
    else
      runLidarInertialOdometry(ctx);
  });
}
