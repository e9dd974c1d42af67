#include "standalone_evaluation.h"

#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "evaluation/absolute_pose_error.h"
#include "evaluation/association.h"
#include "evaluation/error_statistics.h"
#include "evaluation/kitti_drift.h"
#include "stagekit/errors.h"
#include "stagekit/version.h"

namespace metroloc {

namespace {

using json = nlohmann::ordered_json;
namespace ev = evaluation;

json statisticsJson(const ev::ErrorStatistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std}, {"min", s.min},
          {"max", s.max},   {"sse", s.sse},   {"pairs", s.pairs}};
}

const char* alignmentName(ev::Alignment a) {
  switch (a) {
    case ev::Alignment::kNone: return "none";
    case ev::Alignment::kSE3: return "se3";
    case ev::Alignment::kSim3: return "sim3";
  }
  return "?";
}

json fileJson(const std::filesystem::path& file, TrajectoryFormat format, const PoseTrajectory& t) {
  return {{"file", file.string()}, {"format", trajectoryFormatName(format)}, {"poses", t.size()}};
}

std::vector<Eigen::Isometry3d> select(const PoseTrajectory& t, const std::vector<std::size_t>& index) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(index.size());
  for (std::size_t i : index) out.push_back(t.T_world_body[i]);
  return out;
}

}  // namespace

nlohmann::ordered_json evaluateTrajectoryFiles(const StandaloneEvaluationOptions& o) {
  const TrajectoryFormat est_format = o.est_format ? *o.est_format : detectTrajectoryFormat(o.est_file);
  const TrajectoryFormat ref_format = o.ref_format ? *o.ref_format : detectTrajectoryFormat(o.ref_file);
  const PoseTrajectory est = readTrajectory(o.est_file, est_format);
  const PoseTrajectory ref = readTrajectory(o.ref_file, ref_format);
  spdlog::info("{}: {} poses ({}); {}: {} poses ({})", o.est_file.string(), est.size(), trajectoryFormatName(est_format),
               o.ref_file.string(), ref.size(), trajectoryFormatName(ref_format));

  // Pair the poses.
  json association;
  ev::Association pairs;
  if (est.hasStamps() && ref.hasStamps()) {
    pairs = ev::associateByTime(ref.stamps_s, est.stamps_s, o.max_diff_s);
    association = {{"method", "timestamp"}, {"max_diff_s", o.max_diff_s}};
    if (pairs.size() == 0) {
      throw InputError(fmt::format("{}: no pose within {} s of a pose of {}", o.est_file.string(), o.max_diff_s,
                                   o.ref_file.string()));
    }
  } else if (!est.hasStamps() && !ref.hasStamps()) {
    if (est.size() != ref.size()) {
      throw InputError(o.est_file.string() + ": " + std::to_string(est.size()) + " poses, but " + o.ref_file.string() +
                       " has " + std::to_string(ref.size()) + " (files without time are paired by index)");
    }
    pairs = ev::associateByIndex(ref.size(), est.size());
    association = {{"method", "index"}};
  } else {
    throw ConfigError("cannot pair " + o.est_file.string() + " with " + o.ref_file.string() +
                      ": one has timestamps and the other (KITTI) has none");
  }
  association["pairs"] = pairs.size();
  const std::vector<Eigen::Isometry3d> T_ref = select(ref, pairs.ref_index);
  const std::vector<Eigen::Isometry3d> T_est = select(est, pairs.est_index);

  // APE after alignment.
  ev::AbsoluteErrors ape;
  try {
    ape = ev::absolutePoseErrors(T_ref, T_est, o.alignment);
  } catch (const std::invalid_argument& e) {
    throw InputError(o.est_file.string() + ": cannot align to " + o.ref_file.string() + ": " + e.what());
  }
  json ape_json = statisticsJson(ev::computeStatistics(ape.translation_m));
  ape_json["unit"] = "m";
  ape_json["rotation_deg"] = statisticsJson(ev::computeStatistics(ape.rotation_deg));
  const auto& S = ape.alignment;
  json alignment = {{"method", alignmentName(o.alignment)},
                    {"rotation", {{S.R(0, 0), S.R(0, 1), S.R(0, 2)}, {S.R(1, 0), S.R(1, 1), S.R(1, 2)}, {S.R(2, 0), S.R(2, 1), S.R(2, 2)}}},
                    {"translation_m", {S.t.x(), S.t.y(), S.t.z()}},
                    {"scale", S.scale}};

  // RPE, not aligned.
  const ev::IndexPairs rpe_pairs = ev::consecutivePairs(T_ref, o.rpe_delta, o.rpe_unit);
  const bool metres = o.rpe_unit == ev::DeltaUnit::kMeters;
  if (rpe_pairs.empty()) {
    throw InputError(fmt::format("{}: no pose pairs {} {} apart among the {} paired poses (lower --rpe-delta)",
                                 o.ref_file.string(), o.rpe_delta, metres ? "m" : "frames", T_ref.size()));
  }
  const ev::RelativeErrors rpe = ev::relativePoseErrors(T_ref, T_est, rpe_pairs);
  json rpe_json = statisticsJson(ev::computeStatistics(rpe.translation_m));
  rpe_json["unit"] = "m";
  rpe_json["delta"] = o.rpe_delta;
  rpe_json["delta_unit"] = metres ? "m" : "frames";
  rpe_json["rotation_deg"] = statisticsJson(ev::computeStatistics(rpe.rotation_deg));

  json out = {{"schema", "metroloc.evaluate_standalone/1"},
              {"tool", {{"name", "metroloc-evaluate"}, {"version", toolVersion()}, {"git_revision", gitRevision()}}},
              {"estimate", fileJson(o.est_file, est_format, est)},
              {"reference", fileJson(o.ref_file, ref_format, ref)},
              {"association", association},
              {"alignment", alignment},
              {"ape", ape_json},
              {"rpe", rpe_json}};

  if (o.kitti_drift) {
    const ev::KittiDriftConfig config;
    const ev::KittiDrift drift = ev::kittiDrift(T_ref, T_est, config);
    json by_length = json::array();
    for (const auto& L : drift.by_length) {
      by_length.push_back({{"length_m", L.length_m}, {"segments", L.segments},
                           {"translation_percent", L.translation_percent}, {"rotation_deg_per_m", L.rotation_deg_per_m}});
    }
    out["kitti_drift"] = {{"segment_lengths_m", config.segment_lengths_m},
                          {"step_frames", config.step_frames},
                          {"segments", drift.segments},
                          {"translation_percent", drift.segments ? json(drift.translation_percent) : json(nullptr)},
                          {"rotation_deg_per_m", drift.segments ? json(drift.rotation_deg_per_m) : json(nullptr)},
                          {"by_length", by_length}};
    if (drift.segments == 0) spdlog::warn("KITTI drift: the reference is shorter than {} m: no segment", config.segment_lengths_m.front());
  }
  return out;
}

}  // namespace metroloc
