// metroloc-export: the map of the run. Reads RUN/refine/ (trajectory.tum, georef.json) and
// RUN/ingest/ (every LiDAR point, rig.yaml), and odometry/rail_points.bin when there; writes
// RUN/export/: tiles/<tile>.las .drc .vdb and map.json (docs/EXPORT.md, docs/RUN_FOLDER.md).
#include "export_run.h"
#include "stagekit/stage.h"

using namespace metroloc;

int main(int argc, char** argv) {
  const StageSpec spec{"export",
                       "Voxelized, outlier-filtered, georeferenced map in tiles: LAS 1.4, Draco, OpenVDB",
                       "refine/ (trajectory.tum, georef.json), ingest/ (LiDAR points, rig.yaml), odometry/rail_points.bin if present",
                       "export/: map.json tiles/<tile>.las tiles/<tile>.drc tiles/<tile>.vdb"};
  return runStage(argc, argv, spec, [](StageContext& ctx) { runExport(ctx); });
}
