#include "run_evaluation.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "evaluation/degeneracy_stretches.h"
#include "evaluation/enu_conversion.h"
#include "evaluation/error_statistics.h"
#include "evaluation/pose_interpolation.h"
#include "evaluation/uncertainty_consistency.h"
#include "formats/ingest/reader.h"
#include "formats/odometry/feature_records.h"
#include "formats/rig.h"
#include "formats/rig_pose.h"
#include "formats/trajectory/tum.h"
#include "map_tiles.h"
#include "run_files.h"
#include "sim/line_geometry.h"
#include "sim/scene/scene_window.h"
#include "simulate/scenario.h"
#include "simulate/scene_sensors.h"
#include "stagekit/errors.h"
#include "stagekit/stage.h"
#include "stagekit/version.h"

namespace fs = std::filesystem;

namespace metroloc {

namespace {

using json = nlohmann::ordered_json;
namespace ev = evaluation;

json unavailable(const std::string& reason) { return {{"available", false}, {"reason", reason}}; }

// Rounded for the report: 0.1 mm, 1 mm of chainage; keeps the series small.
double round_to(double v, double step) { return std::round(v / step) * step; }

json statisticsJson(const std::vector<double>& errors) {
  const ev::ErrorStatistics s = ev::computeStatistics(errors);
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std}, {"min", s.min},
          {"max", s.max},   {"sse", s.sse},   {"pairs", s.pairs}};
}

json apeJson(const ev::AbsoluteErrors& e) {
  json j = statisticsJson(e.translation_m);
  j["unit"] = "m";
  j["rotation_deg"] = statisticsJson(e.rotation_deg);
  return j;
}

json componentJson(const ev::ComponentSummary& c) { return {{"rmse_m", c.rmse_m}, {"max_abs_m", c.max_abs_m}}; }

json trackFrameJson(const ev::TrackFrameComparison& t) {
  json chainage = json::array(), along = json::array(), cross = json::array(), vertical = json::array();
  for (std::size_t k = 0; k < t.series.chainage_m.size(); ++k) {
    chainage.push_back(round_to(t.series.chainage_m[k], 1e-3));
    along.push_back(round_to(t.series.along_m[k], 1e-4));
    cross.push_back(round_to(t.series.cross_m[k], 1e-4));
    vertical.push_back(round_to(t.series.vertical_m[k], 1e-4));
  }
  return {{"along", componentJson(t.along)},
          {"cross", componentJson(t.cross)},
          {"vertical", componentJson(t.vertical)},
          {"series", {{"step_m", t.series.step_m}, {"chainage_m", chainage}, {"along_m", along}, {"cross_m", cross},
                      {"vertical_m", vertical}}}};
}

json alignmentJson(const ev::Similarity3& S) {
  const Eigen::Matrix3d& R = S.R;
  return {{"method", "se3"},
          {"rotation", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
          {"translation_m", {S.t.x(), S.t.y(), S.t.z()}}};
}

double pathLength_m(const PoseTrajectory& t) {
  double L = 0;
  for (std::size_t i = 1; i < t.size(); ++i) L += (t.T_world_body[i].translation() - t.T_world_body[i - 1].translation()).norm();
  return L;
}

json optionalNumber(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

// The truth of a simulated run: trajectory, origin, track centre line.
struct Truth {
  PoseTrajectory trajectory;
  ev::GeodeticOrigin origin;
  std::optional<ev::TrackChainage> track;
};

class RunEvaluation {
 public:
  RunEvaluation(StageContext& ctx, const RunEvaluationConfig& config) : ctx_(ctx), config_(config), run_(ctx.runDir()) {}

  json evaluate() {
    ctx_.requireStage("ingest");
    for (const char* s : {"odometry", "refine", "export"}) done_[s] = stageDone(s);
    json truth_json = loadTruth();

    json trajectories = json::object();
    trajectories["odometry"] = trajectory("odometry", "trajectory.tum");
    trajectories["odometry_frames"] = trajectory("odometry", "frames.tum");
    trajectories["refine"] = trajectory("refine", "trajectory.tum");

    json report = {{"schema", "metroloc.evaluate_report/1"},
                   {"tool", {{"name", "metroloc-evaluate"}, {"version", toolVersion()}, {"git_revision", gitRevision()}}},
                   {"run", fs::absolute(run_).lexically_normal().filename().string()},
                   {"truth", truth_json},
                   {"trajectories", trajectories},
                   {"map", map()},
                   {"rail_extraction", railExtraction()},
                   {"stages", stages()},
                   {"without_truth", withoutTruth()}};
    return report;
  }

 private:
  // Records a file read (relative to the run) in the manifest, once.
  void record(const fs::path& rel) {
    if (recorded_.insert(rel.lexically_normal().string()).second) ctx_.readInput(rel);
  }

  // A stage counts when its folder has a manifest (complete output); its manifest is then an input.
  bool stageDone(const std::string& stage) {
    if (!fs::is_regular_file(run_ / stage / "manifest.json")) return false;
    ctx_.requireStage(stage);
    return true;
  }
  std::string notRun(const std::string& stage) const {
    return "no " + stage + "/manifest.json: metroloc-" + stage + " has not run (or did not finish)";
  }
  // A file of a completed stage, recorded as an input when it exists.
  std::optional<fs::path> stageFile(const std::string& stage, const std::string& name) {
    const fs::path rel = fs::path(stage) / name;
    if (!done_[stage] || !fs::is_regular_file(run_ / rel)) return std::nullopt;
    record(rel);
    return run_ / rel;
  }

  json loadTruth() {
    const fs::path dir = run_ / "truth";
    if (!fs::is_directory(dir)) return unavailable("no truth/: not a simulated run");
    for (const char* f : {"trajectory.tum", "origin.json", "track.txt"})
      if (!fs::is_regular_file(dir / f)) return unavailable(std::string("truth/") + f + ": missing");
    for (const char* f : {"trajectory.tum", "origin.json", "track.txt"}) record(fs::path("truth") / f);
    Truth t;
    t.trajectory = readTumTrajectory(dir / "trajectory.tum");
    for (std::size_t i = 1; i < t.trajectory.size(); ++i)
      if (!(t.trajectory.stamps_s[i] > t.trajectory.stamps_s[i - 1]))
        throw InputError(fmt::format("{}: pose {}: time not increasing (the truth is at IMU rate)", (dir / "trajectory.tum").string(), i));
    t.origin = readGeorefFile(dir / "origin.json").origin;
    t.track.emplace(readTrackTable(dir / "track.txt"));
    truth_ = std::move(t);
    json j = {{"available", true},
              {"poses", truth_->trajectory.size()},
              {"origin", {{"lat_deg", truth_->origin.lat_deg}, {"lon_deg", truth_->origin.lon_deg}, {"h_m", truth_->origin.h_m}}},
              {"chainage_m", {truth_->track->firstChainage_m(), truth_->track->lastChainage_m()}}};
    if (fs::is_regular_file(dir / "summary.json")) {
      record("truth/summary.json");
      const nlohmann::json s = readJsonFile(dir / "summary.json");
      if (s.contains("scenario") && s["scenario"].is_string()) j["scenario"] = s["scenario"];
    }
    return j;
  }

  json trajectory(const std::string& stage, const std::string& name) {
    const std::string rel = stage + "/" + name;
    if (!done_[stage]) return unavailable(notRun(stage));
    const auto file = stageFile(stage, name);
    if (!file) return unavailable(rel + ": missing");
    const PoseTrajectory est = readTumTrajectory(*file);
    json j = {{"available", true}, {"file", rel}, {"poses", est.size()},
              {"t_first_s", est.stamps_s.front()}, {"t_last_s", est.stamps_s.back()}, {"path_length_m", pathLength_m(est)}};
    if (!truth_) {
      j["against_truth"] = unavailable("no truth (see truth.reason)");
      return j;
    }

    // Into the truth's ENU through geodetic coordinates, when the estimate is georeferenced.
    std::vector<Eigen::Isometry3d> T_est = est.T_world_body;
    std::string not_georeferenced;
    const auto georef_file = stageFile(stage, "georef.json");
    if (!georef_file) {
      not_georeferenced = stage + "/georef.json: missing";
    } else {
      const GeorefFile g = readGeorefFile(*georef_file);
      j["georef"] = {{"lat_deg", g.origin.lat_deg}, {"lon_deg", g.origin.lon_deg}, {"h_m", g.origin.h_m}, {"georeferenced", g.georeferenced}};
      if (!g.georeferenced) {
        not_georeferenced = stage + "/georef.json: georeferenced is false (no RTK at the start)";
      } else {
        T_est = ev::convertEnuPoses(g.origin, truth_->origin, est.T_world_body);
        const auto origin_in_truth = ev::convertEnuPositions(g.origin, truth_->origin, {Eigen::Vector3d::Zero()}).front();
        j["georef"]["origin_in_truth_enu_m"] = {origin_in_truth.x(), origin_in_truth.y(), origin_in_truth.z()};
        j["georef"]["axes_rotation_deg"] =
            Eigen::AngleAxisd(ev::enuRotation(g.origin, truth_->origin)).angle() * 180.0 / M_PI;
      }
    }

    ev::TruthComparison c;
    try {
      c = ev::compareWithTruth(truth_->trajectory.stamps_s, truth_->trajectory.T_world_body, est.stamps_s, T_est, *truth_->track,
                               config_.trajectory);
    } catch (const std::invalid_argument& e) {
      j["against_truth"] = unavailable(rel + ": " + e.what());
      return j;
    }
    json a = {{"available", true}, {"pairs", c.pairs}, {"pairing", "truth interpolated at each estimated pose's time"}};
    if (not_georeferenced.empty()) {
      a["georeferenced"] = {{"available", true}, {"ape", apeJson(c.georeferenced)}, {"track_frame", trackFrameJson(c.track_georeferenced)}};
      if (stage == "refine") a["georeferenced"]["uncertainty_consistency"] = uncertaintyConsistency(c);
    } else {
      a["georeferenced"] = unavailable(not_georeferenced);
    }
    a["se3_aligned"] = {{"alignment", alignmentJson(c.se3_aligned.alignment)}, {"ape", apeJson(c.se3_aligned)},
                        {"track_frame", trackFrameJson(c.track_se3_aligned)}};
    if (c.rpe_pairs) {
      json r = statisticsJson(c.rpe.translation_m);
      r["unit"] = "m";
      r["delta"] = config_.trajectory.rpe_delta_m;
      r["delta_unit"] = "m";
      r["rotation_deg"] = statisticsJson(c.rpe.rotation_deg);
      a["rpe"] = r;
    } else {
      a["rpe"] = unavailable(fmt::format("no pose pairs {} m apart", config_.trajectory.rpe_delta_m));
    }
    j["against_truth"] = a;
    ctx_.count("pairs." + stage + "." + name, static_cast<double>(c.pairs));
    return j;
  }

  json map() {
    if (!done_["export"]) return unavailable(notRun("export"));
    if (!truth_) return unavailable("no truth (see truth.reason)");
    for (const char* f : {"scenario.yaml", "summary.json"})
      if (!fs::is_regular_file(run_ / "truth" / f)) return unavailable(std::string("truth/") + f + ": missing (the scene cannot be rebuilt)");
    if (!fs::is_regular_file(run_ / "export" / "map.json")) return unavailable("export/map.json: missing");
    record("export/map.json");
    record("truth/scenario.yaml");
    record("ingest/rig.yaml");

    // The map in the truth's ENU.
    const ExportedMap map = readExportedMap(run_ / "export", truth_->origin);
    if (map.tiles.empty()) return unavailable("export/map.json: no LAS tile");
    for (const auto& t : map.tiles) record(fs::relative(t, run_));
    spdlog::info("map: {} points in {} tiles ({} overlap copies skipped)", map.p_enu.size(), map.tiles.size(), map.overlap_skipped);

    // The scene, rebuilt from the scenario the run was simulated from.
    const fs::path summary = run_ / "truth" / "summary.json";
    const double seed = jsonNumber(readJsonFile(summary), "seed", summary);
    const simulate::Scenario sc = simulate::loadScenario(configDir() / "scenarios", (run_ / "truth" / "scenario.yaml").string(), {},
                                                         static_cast<std::uint64_t>(seed));
    const sim::LineGeometry line(sc.line);
    sim::SceneWindow scene(simulate::sceneSpecOf(sc), line, simulate::sceneSeedOf(sc));

    // Where the LiDAR was: the true pose at the middle of each ingested frame.
    ev::LidarViews views;
    views.horizontal_fov_deg = sc.lidar.fov_h_deg;
    views.vertical_fov_deg = sc.lidar.fov_v_deg;
    views.min_range_m = sc.lidar.min_range_m;
    const Eigen::Isometry3d T_imu_lidar = isometryOf(readRigFile(run_ / "ingest" / "rig.yaml").lidar.T_imu_lidar);
    const ev::PoseInterpolator truth(truth_->trajectory.stamps_s, truth_->trajectory.T_world_body);
    const IngestReader ingest(run_ / "ingest");
    for (const auto& f : ingest.lidarFrames())
      if (const auto T = truth.at(f.t_start_s + 0.5 * f.sweep_s, config_.trajectory.max_truth_gap_s)) views.T_world_lidar.push_back(*T * T_imu_lidar);
    if (views.T_world_lidar.empty()) return unavailable("no LiDAR frame of ingest/ lies within the truth's time span");

    const ev::MapAccuracy a = ev::mapAccuracy(map.p_enu, scene, views, config_.map);
    ctx_.count("map_points", static_cast<double>(a.points));
    json by_label = json::object();
    for (int l = 0; l < sim::kSurfaceLabelCount; ++l) {
      const std::size_t v = a.visible_by_label[l], c = a.covered_by_label[l];
      by_label[sim::labelName(static_cast<sim::SurfaceLabel>(l))] = {
          {"visible_area_m2", v / config_.map.sample_density_per_m2}, {"completeness", v ? json(double(c) / double(v)) : json(nullptr)}};
    }
    return {{"available", true},
            {"tiles", map.tiles.size()},
            {"points", a.points},
            {"overlap_points_skipped", map.overlap_skipped},
            {"distance_m", {{"median", optionalNumber(a.median_m)}, {"p95", optionalNumber(a.p95_m)}, {"p99", optionalNumber(a.p99_m)},
                            {"max", optionalNumber(a.max_m)}, {"mean_within_search", a.mean_m},
                            {"search_radius_m", config_.map.search_radius_m}, {"points_beyond_search", a.points_beyond_search},
                            {"within_radius", {{"radius_m", config_.map.completeness_radius_m}, {"points", a.points_within_radius},
                                               {"share", a.points ? json(double(a.points_within_radius) / double(a.points)) : json(nullptr)}}},
                            {"histogram", {{"bin_m", config_.map.histogram_bin_m}, {"counts", a.histogram}}}}},
            {"completeness", {{"value", a.completeness}, {"radius_m", config_.map.completeness_radius_m},
                              {"visible_area_m2", a.visible_area_m2}, {"samples", a.samples}, {"visible_samples", a.visible_samples},
                              {"covered_samples", a.covered_samples}, {"views", a.views},
                              {"chainage_m", {a.chainage_begin_m, a.chainage_end_m}}, {"reach_m", config_.map.reach_m},
                              {"max_incidence_deg", config_.map.max_incidence_deg},
                              {"sample_density_per_m2", config_.map.sample_density_per_m2}, {"by_label", by_label}}}};
  }

  json railExtraction() {
    if (!truth_) return unavailable("no truth (see truth.reason)");
    if (!fs::is_regular_file(run_ / "truth" / "lidar_labels.bin")) return unavailable("truth/lidar_labels.bin: missing");
    if (!done_["odometry"]) return unavailable(notRun("odometry"));
    const auto rails_file = stageFile("odometry", "rail_points.bin");
    if (!rails_file) return unavailable("odometry/rail_points.bin: missing");
    record("truth/lidar_labels.bin");
    record("ingest/rig.yaml");
    const std::vector<RailPointsFrame> rails = readRailPointsFile(*rails_file);
    LidarLabelsFile labels(run_ / "truth" / "lidar_labels.bin");
    const IngestReader ingest(run_ / "ingest");
    const auto frames = ingest.lidarFrames();
    const Eigen::Isometry3d T_imu_lidar = isometryOf(readRigFile(run_ / "ingest" / "rig.yaml").lidar.T_imu_lidar);
    const ev::PoseInterpolator truth(truth_->trajectory.stamps_s, truth_->trajectory.T_world_body);
    const double gap_s = config_.trajectory.max_truth_gap_s;

    ev::RailExtractionScores scores;
    std::size_t no_labels = 0, dropped = 0, count_mismatch = 0, no_truth_pose = 0;
    for (std::size_t k = 0; k < rails.size(); ++k) {
      const RailPointsFrame& r = rails[k];
      if (r.frame_index >= frames.size())
        throw InputError(fmt::format("{}: frame {}: frame_index {} beyond ingest's {} LiDAR frames", rails_file->string(), k,
                                     r.frame_index, frames.size()));
      const LidarFrameEntry& f = frames[r.frame_index];
      // The simulator's frame of the same start time. Ingest keeps a frame's points in the
      // message's order and drops only NaN, zero, too-close and bad-time returns (none in a
      // simulated run, which drops its lost returns itself): with nothing dropped, point i of the
      // ingest frame is label i.
      const long long lf = labels.frameAt(f.t_start_s, config_.frame_time_tolerance_s);
      if (lf < 0) {
        ++no_labels;
        continue;
      }
      if (f.dropped_count != 0) {
        ++dropped;
        continue;
      }
      if (labels.count(static_cast<std::size_t>(lf)) != f.point_count) {
        ++count_mismatch;
        continue;
      }
      const std::vector<std::uint8_t> lab = labels.labels(static_cast<std::size_t>(lf));
      const auto T_end = truth.at(f.t_start_s + f.sweep_s, gap_s);
      if (!T_end) {
        ++no_truth_pose;
        continue;
      }
      const double vehicle_chainage_m = truth_->track->locate(T_end->translation()).chainage_m;
      // Own-track rail points in reach: rail-labelled points placed with the true pose at their time.
      const auto pts = ingest.lidarPoints(r.frame_index);
      std::vector<char> own_flag(lab.size(), 0);  // not vector<bool>: written from several threads
      tbb::parallel_for(std::size_t(0), lab.size(), [&](std::size_t i) {
        if (lab[i] != ev::kRailLabel) return;
        const auto T = truth.at(f.t_start_s + pts[i].t_s, gap_s);
        if (!T) return;
        const Eigen::Vector3d w = *T * (T_imu_lidar * Eigen::Vector3d(pts[i].x_m, pts[i].y_m, pts[i].z_m));
        own_flag[i] = ev::inOwnRailRegion(truth_->track->locate(w), vehicle_chainage_m, config_.own_rails);
      });
      const std::vector<bool> own(own_flag.begin(), own_flag.end());
      try {
        ev::addRailFrame(lab, r.indices, r.n_left, own, scores);
      } catch (const std::invalid_argument& e) {
        throw InputError(fmt::format("{}: frame {} (ingest frame {}): {}", rails_file->string(), k, r.frame_index, e.what()));
      }
    }
    ctx_.count("rail_frames_scored", static_cast<double>(scores.frames));
    return {{"available", true},
            {"frames", rails.size()},
            {"frames_scored", scores.frames},
            {"frames_skipped", {{"no_labels_at_that_time", no_labels}, {"ingest_dropped_points", dropped},
                                {"label_count_differs", count_mismatch}, {"no_truth_pose", no_truth_pose}}},
            {"both_rails_share", scores.bothRailsShare()},
            {"frames_both_rails", scores.frames_both_rails},
            {"precision", scores.precision()},
            {"recall_own_rails", scores.recallOwnRails()},
            {"recall_all_rail_labels", scores.recallAll()},
            {"own_rail_region", {{"reach_m", config_.own_rails.reach_m}, {"lateral_m", {config_.own_rails.lateral_min_m, config_.own_rails.lateral_max_m}},
                                 {"vertical_m", {-config_.own_rails.below_m, config_.own_rails.above_m}}}},
            {"points", {{"extracted", scores.extracted_points}, {"extracted_labelled_rail", scores.extracted_labelled_rail},
                        {"labelled_rail", scores.labelled_rail}, {"labelled_rail_extracted", scores.labelled_rail_extracted},
                        {"own_rail", scores.own_rail}, {"own_rail_extracted", scores.own_rail_extracted}}}};
  }

  // Time and memory of every stage that has run, from its manifest (simulate's is input/manifest.json).
  json stages() {
    json out = json::object();
    auto one = [&](const std::string& name, const fs::path& rel) {
      const fs::path file = run_ / rel;
      if (!fs::is_regular_file(file)) {
        out[name] = unavailable(rel.string() + ": missing");
        return;
      }
      const nlohmann::json m = readJsonFile(file);
      json s = {{"available", true},
                {"wall_s", jsonNumber(m, "wall_s", file)},
                {"cpu_s", jsonNumber(m, "cpu_s", file)},
                {"peak_rss_bytes", static_cast<std::uint64_t>(jsonNumber(m, "peak_rss_bytes", file))},
                {"threads", static_cast<int>(jsonNumber(m, "threads", file))}};
      if (m.contains("finished_utc") && m["finished_utc"].is_string()) s["finished_utc"] = m["finished_utc"];
      if (m.contains("warnings") && m["warnings"].is_array()) s["warnings"] = m["warnings"].size();
      out[name] = s;
    };
    one("simulate", "input/manifest.json");
    for (const char* s : {"ingest", "odometry", "refine", "export"}) one(s, fs::path(s) / "manifest.json");
    return out;
  }

  json withoutTruth() {
    json out = json::object();
    // Degeneracy stretches from the odometry's diagnostics.
    if (const auto file = stageFile("odometry", "diagnostics.json")) {
      const DegeneracyColumns c = readDegeneracyColumns(*file);
      const ev::DegeneracySummary d = ev::degeneracyStretches(c.t_s, c.degenerate);
      json stretches = json::array();
      for (const auto& s : d.stretches) stretches.push_back({{"t_begin_s", s.t_begin_s}, {"t_end_s", s.t_end_s}, {"frames", s.frames}});
      out["degeneracy"] = {{"available", true}, {"frames", d.frames}, {"degenerate_frames", d.degenerate_frames},
                           {"stretches_count", d.stretches.size()}, {"longest_s", d.longest_s}, {"total_s", d.total_s},
                           {"stretches", stretches}};
    } else {
      out["degeneracy"] = unavailable(done_["odometry"] ? "odometry/diagnostics.json: missing" : notRun("odometry"));
    }
    // Sensor gaps from ingest's report.
    const fs::path report = run_ / "ingest" / "report.json";
    if (fs::is_regular_file(report)) {
      record("ingest/report.json");
      const nlohmann::json r = readJsonFile(report);
      if (!r.contains("sensors") || !r["sensors"].is_object()) throw InputError(report.string() + ": sensors: missing");
      json gaps = json::object();
      for (const auto& [sensor, s] : r["sensors"].items()) {
        if (!s.is_object() || !s.contains("gaps") || !s["gaps"].is_object())
          throw InputError(report.string() + ": sensors." + sensor + ".gaps: missing");
        const auto& g = s["gaps"];
        json e = {{"count", static_cast<std::uint64_t>(jsonNumber(g, "count", report))},
                  {"longest_s", g.contains("longest_s") && g["longest_s"].is_number() ? json(g["longest_s"].get<double>()) : json(nullptr)},
                  {"events", g.contains("events") ? json(g["events"]) : json::array()}};
        gaps[sensor] = e;
      }
      json flags = r.contains("flags") ? json(r["flags"]) : json::array();
      out["sensor_gaps"] = {{"available", true}, {"sensors", gaps}, {"ingest_flags", flags}};
    } else {
      out["sensor_gaps"] = unavailable("ingest/report.json: missing");
    }
    // Refinement: passed through.
    if (const auto file = stageFile("refine", "report.json")) {
      out["refine_report"] = {{"available", true}, {"report", readJsonFile(*file)}};
    } else {
      out["refine_report"] = unavailable(done_["refine"] ? "refine/report.json: missing" : notRun("refine"));
    }
    if (const auto file = stageFile("refine", "uncertainty.json")) {
      out["refine_uncertainty"] = uncertainty(*file);
    } else {
      out["refine_uncertainty"] = unavailable(done_["refine"] ? "refine/uncertainty.json: missing" : notRun("refine"));
    }
    return out;
  }

  // The refinement's own sigmas against its true errors (evaluation/uncertainty_consistency.h).
  json uncertaintyConsistency(const ev::TruthComparison& c) {
    const auto file = stageFile("refine", "uncertainty.json");
    if (!file) return unavailable("refine/uncertainty.json: missing");
    const nlohmann::json doc = readJsonFile(*file);
    if (!doc.value("available", false)) return unavailable("refine/uncertainty.json: available is false");
    std::vector<double> col[4];
    const char* names[4] = {"t_s", "sigma_along_m", "sigma_cross_m", "sigma_vertical_m"};
    for (int k = 0; k < 4; ++k) {
      if (!doc.contains("columns") || !doc["columns"].contains(names[k]) || !doc["columns"][names[k]].is_array())
        throw InputError(file->string() + ": columns." + names[k] + ": missing or not an array");
      for (const auto& v : doc["columns"][names[k]]) {
        if (!v.is_number()) throw InputError(file->string() + ": columns." + names[k] + ": not a number");
        col[k].push_back(v.get<double>());
      }
    }
    ev::UncertaintyConsistency u;
    try {
      u = ev::uncertaintyConsistency(c.stamps_s, c.track_georeferenced.errors, col[0], col[1], col[2], col[3]);
    } catch (const std::invalid_argument& e) {
      throw InputError(file->string() + ": " + e.what());
    }
    auto axis = [](const ev::AxisConsistency& a) {
      return json{{"within_1_sigma", a.within_1_sigma}, {"within_2_sigma", a.within_2_sigma},
                  {"within_3_sigma", a.within_3_sigma}, {"normalised_rms", a.normalised_rms}};
    };
    return {{"available", true}, {"poses", u.poses}, {"along", axis(u.along)}, {"cross", axis(u.cross)}, {"vertical", axis(u.vertical)}};
  }

  // Per keyframe sigmas (columns, maybe under "columns"): median and largest of each.
  json uncertainty(const fs::path& file) {
    const nlohmann::json doc = readJsonFile(file);
    const nlohmann::json& c = doc.contains("columns") ? doc["columns"] : doc;
    json out = {{"available", true}};
    std::size_t keyframes = 0;
    for (const char* name : {"sigma_along_m", "sigma_cross_m", "sigma_vertical_m"}) {
      if (!c.is_object() || !c.contains(name) || !c[name].is_array()) throw InputError(file.string() + ": " + name + ": missing or not an array");
      std::vector<double> v;
      for (std::size_t i = 0; i < c[name].size(); ++i) {
        if (!c[name][i].is_number()) throw InputError(fmt::format("{}: {}[{}]: not a number", file.string(), name, i));
        v.push_back(c[name][i].get<double>());
      }
      keyframes = v.size();
      if (v.empty()) {
        out[name] = nullptr;
        continue;
      }
      const ev::ErrorStatistics s = ev::computeStatistics(v);
      out[name] = {{"median", s.median}, {"max", s.max}};
    }
    out["keyframes"] = keyframes;
    return out;
  }

  StageContext& ctx_;
  const RunEvaluationConfig& config_;
  fs::path run_;
  std::map<std::string, bool> done_;
  std::set<std::string> recorded_;
  std::optional<Truth> truth_;
};

std::string num(const json& j, const char* fmtstr) { return j.is_number() ? fmt::format(fmt::runtime(fmtstr), j.get<double>()) : "-"; }

}  // namespace

RunEvaluationConfig runEvaluationConfig(const Config& c) {
  RunEvaluationConfig k;
  k.map.completeness_radius_m = c.getDouble("completeness_radius_m");
  k.map.reach_m = c.getDouble("completeness_reach_m");
  k.map.max_incidence_deg = c.getDouble("completeness_max_incidence_deg");
  k.map.sample_density_per_m2 = c.getDouble("completeness_sample_density_per_m2");
  k.map.search_radius_m = c.getDouble("map_search_radius_m");
  k.trajectory.rpe_delta_m = c.getDouble("rpe_delta_m");
  k.trajectory.chainage_step_m = c.getDouble("chainage_step_m");
  k.own_rails.reach_m = c.getDouble("rail_reach_m");
  if (!(k.trajectory.rpe_delta_m > 0)) throw ConfigError("evaluate.rpe_delta_m: must be positive");
  if (!(k.trajectory.chainage_step_m > 0)) throw ConfigError("evaluate.chainage_step_m: must be positive");
  if (!(k.own_rails.reach_m > 0)) throw ConfigError("evaluate.rail_reach_m: must be positive");
  auto positive = [](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(std::string("evaluate.") + key + ": must be positive");
  };
  positive(k.map.completeness_radius_m, "completeness_radius_m");
  positive(k.map.reach_m, "completeness_reach_m");
  positive(k.map.sample_density_per_m2, "completeness_sample_density_per_m2");
  positive(k.map.search_radius_m, "map_search_radius_m");
  if (!(k.map.max_incidence_deg > 0 && k.map.max_incidence_deg <= 90))
    throw ConfigError("evaluate.completeness_max_incidence_deg: must be in (0, 90]");
  return k;
}

nlohmann::ordered_json evaluateRun(StageContext& ctx, const RunEvaluationConfig& config) {
  return RunEvaluation(ctx, config).evaluate();
}

std::string summaryTable(const nlohmann::ordered_json& r) {
  std::string s = fmt::format("metroloc-evaluate: {}{}\n", r["run"].get<std::string>(),
                              r["truth"]["available"].get<bool>() ? "" : " (no truth: " + r["truth"]["reason"].get<std::string>() + ")");
  s += fmt::format("{:<16} {:>7} {:>11} {:>11} {:>9} {:>10} {:>10} {:>10} {:>10}\n", "trajectory", "pairs", "APE geo m",
                   "APE se3 m", "rot deg", "RPE m", "along max", "cross max", "vert max");
  for (const auto& [name, t] : r["trajectories"].items()) {
    if (!t["available"].get<bool>()) {
      s += fmt::format("{:<16} {}\n", name, t["reason"].get<std::string>());
      continue;
    }
    const auto& a = t["against_truth"];
    if (!a["available"].get<bool>()) {
      s += fmt::format("{:<16} {:>7} poses, {:.1f} m of path; {}\n", name, t["poses"].get<std::size_t>(), t["path_length_m"].get<double>(),
                       a["reason"].get<std::string>());
      continue;
    }
    const bool geo = a["georeferenced"]["available"].get<bool>();
    const json& tf = geo ? a["georeferenced"]["track_frame"] : a["se3_aligned"]["track_frame"];
    s += fmt::format("{:<16} {:>7} {:>11} {:>11} {:>9} {:>10} {:>10} {:>10} {:>10}{}\n", name, a["pairs"].get<std::size_t>(),
                     geo ? num(a["georeferenced"]["ape"]["rmse"], "{:.4f}") : "-", num(a["se3_aligned"]["ape"]["rmse"], "{:.4f}"),
                     num((geo ? a["georeferenced"] : a["se3_aligned"])["ape"]["rotation_deg"]["rmse"], "{:.4f}"),
                     a["rpe"].contains("rmse") ? num(a["rpe"]["rmse"], "{:.4f}") : "-", num(tf["along"]["max_abs_m"], "{:.4f}"),
                     num(tf["cross"]["max_abs_m"], "{:.4f}"), num(tf["vertical"]["max_abs_m"], "{:.4f}"),
                     geo ? "" : " (track frame after SE(3))");
  }
  const auto& m = r["map"];
  if (m["available"].get<bool>()) {
    s += fmt::format("map: {} points; distance to the true surface median {} m, p95 {} m, p99 {} m; completeness {:.3f} "
                     "(within {:g} m, of {:.0f} m^2 the LiDAR could see)\n",
                     m["points"].get<std::size_t>(), num(m["distance_m"]["median"], "{:.4f}"), num(m["distance_m"]["p95"], "{:.4f}"),
                     num(m["distance_m"]["p99"], "{:.4f}"), m["completeness"]["value"].get<double>(),
                     m["completeness"]["radius_m"].get<double>(), m["completeness"]["visible_area_m2"].get<double>());
  } else {
    s += fmt::format("map: {}\n", m["reason"].get<std::string>());
  }
  const auto& rail = r["rail_extraction"];
  if (rail["available"].get<bool>()) {
    s += fmt::format("rails: both found in {:.1f} % of {} frames; precision {:.3f}, recall {:.3f} (own rails within {:g} m)\n",
                     100.0 * rail["both_rails_share"].get<double>(), rail["frames_scored"].get<std::size_t>(),
                     rail["precision"].get<double>(), rail["recall_own_rails"].get<double>(), rail["own_rail_region"]["reach_m"].get<double>());
  } else {
    s += fmt::format("rails: {}\n", rail["reason"].get<std::string>());
  }
  const auto& d = r["without_truth"]["degeneracy"];
  if (d["available"].get<bool>())
    s += fmt::format("degeneracy: {} of {} frames, {} stretches, longest {:.1f} s\n", d["degenerate_frames"].get<std::size_t>(),
                     d["frames"].get<std::size_t>(), d["stretches_count"].get<std::size_t>(), d["longest_s"].get<double>());
  s += fmt::format("{:<10} {:>9} {:>9} {:>10}\n", "stage", "wall s", "cpu s", "peak MB");
  for (const auto& [name, st] : r["stages"].items()) {
    if (!st["available"].get<bool>()) continue;
    s += fmt::format("{:<10} {:>9.1f} {:>9.1f} {:>10.0f}\n", name, st["wall_s"].get<double>(), st["cpu_s"].get<double>(),
                     st["peak_rss_bytes"].get<double>() / 1e6);
  }
  return s;
}

}  // namespace metroloc
