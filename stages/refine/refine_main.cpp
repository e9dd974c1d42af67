// metroloc-refine: the full-batch refinement of a whole run, anchored by the RTK start. Reads
// RUN/odometry/ (frames.tum, diagnostics.json, georef.json, features.bin) and RUN/ingest/ (imu,
// gnss, wheel, rig.yaml); writes RUN/refine/: trajectory.tum (IMU rate), keyframes.tum,
// georef.json, uncertainty.json, report.json (docs/RUN_FOLDER.md, docs/REFINE.md).
#include "refine_run.h"
#include "stagekit/stage.h"

using namespace metroloc;

int main(int argc, char** argv) {
  const StageSpec spec{"refine",
                       "full-batch Ceres refinement: keyframes, IMU factors, plane and rail landmarks, RTK fixes",
                       "odometry/ (frames.tum diagnostics.json georef.json features.bin), ingest/ (imu gnss wheel rig.yaml)",
                       "refine/: trajectory.tum keyframes.tum georef.json uncertainty.json report.json"};
  return runStage(argc, argv, spec, [](StageContext& ctx) {
    runRefinement(ctx);  // checks the config, then its inputs
  });
}
