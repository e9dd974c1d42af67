#pragma once
// The report stage's body: checks its config, records its inputs and runs scripts/report.py into
// the stage's output folder.
#include <filesystem>
#include <string>
#include <vector>

#include "stagekit/stage.h"

namespace metroloc {

// The folder holding report.py: $METROLOC_SCRIPTS_DIR, else the source tree's scripts/.
std::filesystem::path reportScriptsDir();

// Runs argv[0] with argv (no shell) and waits; returns its exit status (128 + signal if killed).
int runProcess(const std::vector<std::string>& argv);

void runReport(StageContext& ctx);

}  // namespace metroloc
