// metroloc-report: the run's report page. Reads RUN/evaluate/report.json (every figure printed),
// ingest/report.json, odometry/, refine/, export/ (map.json and the LAS tiles), truth/ when present
// and every stage's manifest.json; writes RUN/report/: index.html and its plots (PNG), made by
// scripts/report.py (docs/RUN_FOLDER.md).
#include "report_run.h"
#include "stagekit/stage.h"

using namespace metroloc;

int main(int argc, char** argv) {
  const StageSpec spec{"report",
                       "the run's report page: trajectories, errors, uncertainty, sensors, stages, map views",
                       "evaluate/report.json, ingest/report.json, odometry/, refine/, export/ (map.json, tiles), truth/ if present",
                       "report/: index.html and its plots (PNG)"};
  return runStage(argc, argv, spec, [](StageContext& ctx) { runReport(ctx); });
}
