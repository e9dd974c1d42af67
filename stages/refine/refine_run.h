#pragma once
// The refine stage's work: reads the odometry and the ingested sensors, builds the batch problem,
// solves it and writes the stage folder.
#include "stagekit/stage.h"

namespace metroloc {

void runRefinement(StageContext& ctx);

}  // namespace metroloc
