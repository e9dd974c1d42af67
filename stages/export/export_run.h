#pragma once
// The export stage's work: every LiDAR point through the refined trajectory at its own time into
// tiles of voxels by chainage, each tile filtered, georeferenced and written when the vehicle has
// left it; then map.json.
#include "stagekit/stage.h"

namespace metroloc {

void runExport(StageContext& ctx);

}  // namespace metroloc
