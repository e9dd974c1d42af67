#pragma once
// Standalone evaluation: one estimated trajectory file against one reference file, everything in
// one JSON object (output_schema/evaluate_standalone.schema.json).
#include <filesystem>
#include <optional>

#include <nlohmann/json_fwd.hpp>

#include "evaluation/relative_pose_error.h"
#include "evaluation/trajectory_alignment.h"
#include "formats/trajectory/pose_trajectory.h"

namespace metroloc {

struct StandaloneEvaluationOptions {
  std::filesystem::path est_file, ref_file;
  std::optional<TrajectoryFormat> est_format, ref_format;  // unset: detectTrajectoryFormat
  evaluation::Alignment alignment = evaluation::Alignment::kSE3;
  double rpe_delta = 1.0;
  evaluation::DeltaUnit rpe_unit = evaluation::DeltaUnit::kFrames;
  double max_diff_s = 0.01;  // evo's default association window
  bool kitti_drift = false;
};

// Reads both files, pairs their poses (by time within max_diff_s when both have time, by index
// when neither has), and computes APE, RPE and, if asked, the KITTI drift. Throws InputError on bad
// files or pairs that cannot be evaluated, ConfigError on an impossible combination of options.
nlohmann::ordered_json evaluateTrajectoryFiles(const StandaloneEvaluationOptions& options);

}  // namespace metroloc
