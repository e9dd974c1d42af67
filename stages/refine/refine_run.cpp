#include "refine_run.h"

#include <cmath>
#include <fstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "formats/ingest/reader.h"
#include "formats/odometry/feature_records.h"
#include "common/rig_imu_noise.h"
#include "formats/rig.h"
#include "formats/trajectory/tum.h"
#include "georef/georeference.h"
#include "imu/earth_model.h"
#include "refine/batch_refiner.h"
#include "refine/landmark_association.h"
#include "stagekit/errors.h"
#include "stagekit/json_io.h"

namespace fs = std::filesystem;

namespace metroloc {

namespace {

using refine::ImuState;

refine::RefineConfig refineConfig(const Config& c) {
  refine::RefineConfig k;
  k.outer_rounds = c.getInt("outer_rounds");
  k.max_iterations = c.getInt("max_iterations");
  k.function_tolerance = c.getDouble("function_tolerance");
  k.initial_trust_region_radius = c.getDouble("initial_trust_region_radius");
  k.linear_solver = c.getString("linear_solver");
  if (k.linear_solver != "sparse_schur" && k.linear_solver != "sparse_normal_cholesky")
    throw ConfigError("refine.linear_solver: '" + k.linear_solver + "': expected sparse_schur or sparse_normal_cholesky");
  k.plane_voxel_m = c.getDouble("plane_voxel_m");
  k.rail_voxel_m = c.getDouble("rail_voxel_m");
  k.min_observations = c.getInt("min_observations");
  k.max_landmark_span_keyframes = c.getInt("max_landmark_span_keyframes");
  k.max_plane_thickness_m = c.getDouble("max_plane_thickness_m");
  k.max_rail_spread_m = c.getDouble("max_rail_spread_m");
  k.min_plane_extent_m = c.getDouble("min_plane_extent_m");
  k.outlier_distance_m = c.getDouble("outlier_distance_m");
  k.outlier_angle_deg = c.getDouble("outlier_angle_deg");
  k.plane_parallel_angle_deg = c.getDouble("plane_parallel_angle_deg");
  k.max_plane_range_m = c.getDouble("max_plane_range_m");
  if (k.max_plane_range_m < 0) throw ConfigError("refine.max_plane_range_m: must be >= 0 (0: every plane observation)");
  if (k.plane_parallel_angle_deg < 0 || k.plane_parallel_angle_deg >= 90)
    throw ConfigError("refine.plane_parallel_angle_deg: must be in [0, 90)");
  k.plane_sigma_m = c.getDouble("plane_sigma_m");
  k.rail_sigma_m = c.getDouble("rail_sigma_m");
  k.max_effective_points = c.getDouble("max_effective_points");
  k.thickness_weight = c.getDouble("thickness_weight");
  k.huber_whitened = c.getDouble("huber_whitened");
  k.gnss_sigma_scale = c.getDouble("gnss_sigma_scale");
  k.gnss_correlated_fraction = c.getDouble("gnss_correlated_fraction");
  if (k.gnss_correlated_fraction < 0 || k.gnss_correlated_fraction > 0.95)
    throw ConfigError("refine.gnss_correlated_fraction: must be in [0, 0.95]");
  k.gnss_correlation_s = c.getDouble("gnss_correlation_s");
  k.use_wheel_odometer = c.getBool("use_wheel_odometer");
  k.wheel_sigma_m_s = c.getDouble("wheel_sigma_m_s");
  k.wheel_scale_sigma = c.getDouble("wheel_scale_sigma");
  k.uncertainty_every = c.getInt("uncertainty_every");
  k.redeskew = c.getBool("redeskew");
  k.use_edges = c.getBool("use_edges");
  k.first_accel_bias_sigma_m_s2 = c.getDouble("accel_bias_prior_sigma_m_s2");
  k.first_gyro_bias_sigma_rad_s = c.getDouble("gyro_bias_prior_sigma_rad_s");
  k.edge_match_distance_m = c.getDouble("edge_match_distance_m");
  k.edge_match_angle_deg = c.getDouble("edge_match_angle_deg");
  k.max_edge_spread_m = c.getDouble("max_edge_spread_m");
  k.edge_sigma_m = c.getDouble("edge_sigma_m");
  auto positive = [](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(std::string("refine.") + key + ": must be > 0");
  };
  positive(k.outer_rounds, "outer_rounds");
  positive(k.max_iterations, "max_iterations");
  positive(k.function_tolerance, "function_tolerance");
  positive(k.initial_trust_region_radius, "initial_trust_region_radius");
  positive(k.plane_voxel_m, "plane_voxel_m");
  positive(k.rail_voxel_m, "rail_voxel_m");
  positive(k.plane_sigma_m, "plane_sigma_m");
  positive(k.rail_sigma_m, "rail_sigma_m");
  positive(k.edge_sigma_m, "edge_sigma_m");
  positive(k.edge_match_distance_m, "edge_match_distance_m");
  positive(k.max_effective_points, "max_effective_points");
  positive(k.huber_whitened, "huber_whitened");
  positive(k.gnss_sigma_scale, "gnss_sigma_scale");
  positive(k.gnss_correlation_s, "gnss_correlation_s");
  positive(k.first_accel_bias_sigma_m_s2, "accel_bias_prior_sigma_m_s2");
  positive(k.first_gyro_bias_sigma_rad_s, "gyro_bias_prior_sigma_rad_s");
  positive(k.wheel_sigma_m_s, "wheel_sigma_m_s");
  positive(k.wheel_scale_sigma, "wheel_scale_sigma");
  if (k.min_observations < 2) throw ConfigError("refine.min_observations: must be >= 2");
  if (k.uncertainty_every < 0) throw ConfigError("refine.uncertainty_every: must be >= 0");
  return k;
}


lidar::PointCluster clusterOf(const FeatureRecord& r) {
  lidar::PointCluster c;
  c.n = r.n;
  c.sum = Eigen::Vector3d(r.sum[0], r.sum[1], r.sum[2]);
  const double* s = r.sum_outer;
  c.sum_outer << s[0], s[1], s[2], s[1], s[3], s[4], s[2], s[4], s[5];
  const double* m = r.noise_outer;
  c.noise_outer << m[0], m[1], m[2], m[1], m[3], m[4], m[2], m[4], m[5];
  c.sum_age_s = r.sum_age_s;
  return c;
}

// The odometry's state at each LiDAR frame: pose from frames.tum, velocity by central differences,
// biases from diagnostics.json.
std::vector<ImuState> odometryStates(const fs::path& dir) {
  const fs::path framesFile = dir / "frames.tum", diagFile = dir / "diagnostics.json";
  const PoseTrajectory frames = readTumTrajectory(framesFile);
  const auto diag = readJsonFile(diagFile);
  const auto& cols = diag.at("columns");
  for (const char* key : {"t_s", "accel_bias_m_s2", "gyro_bias_rad_s"})
    if (!cols.contains(key)) throw InputError(diagFile.string() + ": columns." + key + ": missing");
  const auto &t = cols["t_s"], &ba = cols["accel_bias_m_s2"], &bg = cols["gyro_bias_rad_s"];
  const std::size_t n = frames.stamps_s.size();
  if (t.empty() && n > 0 && fs::exists(dir / "vio_diagnostics.json"))
    throw InputError(diagFile.string() + ": frames: 0 LiDAR frames (odometry.mode=vio); the refinement needs the LiDAR "
                     "features: run metroloc-odometry with odometry.mode=lio or fused");
  if (t.size() != n || ba.size() != n || bg.size() != n)
    throw InputError(diagFile.string() + ": columns: " + std::to_string(t.size()) + " frames, frames.tum has " +
                     std::to_string(n));
  if (n < 2) throw InputError(framesFile.string() + ": fewer than two LiDAR frames");
  std::vector<ImuState> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    s[i].t_s = frames.stamps_s[i];
    if (std::abs(t[i].get<double>() - s[i].t_s) > 1e-6)
      throw InputError(diagFile.string() + ": columns.t_s[" + std::to_string(i) + "]: does not match frames.tum");
    s[i].T_world_imu = frames.T_world_body[i];
    for (int a = 0; a < 3; ++a) s[i].accel_bias[a] = ba[i][a].get<double>(), s[i].gyro_bias[a] = bg[i][a].get<double>();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 < n ? i + 1 : n - 1;
    s[i].v_world = (s[b].T_world_imu.translation() - s[a].T_world_imu.translation()) / (s[b].t_s - s[a].t_s);
  }
  return s;
}

// Along-track (horizontal direction of travel), cross-track (horizontal, left) and vertical.
Eigen::Matrix3d trackAxes(const ImuState& s) {
  Eigen::Vector3d f(s.v_world.x(), s.v_world.y(), 0.0);
  if (f.norm() < 0.1) f = Eigen::Vector3d(s.T_world_imu.linear()(0, 0), s.T_world_imu.linear()(1, 0), 0.0);
  if (f.norm() < 1e-9) f = Eigen::Vector3d::UnitX();
  f.normalize();
  Eigen::Matrix3d A;
  A.row(0) = f.transpose();
  A.row(1) = Eigen::Vector3d(-f.y(), f.x(), 0.0).transpose();
  A.row(2) = Eigen::Vector3d::UnitZ().transpose();
  return A;
}

}  // namespace

void runRefinement(StageContext& ctx) {
  const Config& c = ctx.stageConfig();
  const fs::path ingestDir = ctx.runDir() / "ingest", odoDir = ctx.runDir() / "odometry";
  refine::RefineConfig config = refineConfig(c);
  config.threads = ctx.threads();
  ctx.requireStage("ingest");
  ctx.requireStage("odometry");
  const Rig rig = readRigFile(ingestDir / "rig.yaml");
  const IngestReader in(ingestDir);

  // The odometry's states, its georeference and features.
  const std::vector<ImuState> states = odometryStates(odoDir);
  const fs::path georefFile = odoDir / "georef.json";
  const auto georef = readJsonFile(georefFile);
  for (const char* key : {"lat_deg", "lon_deg", "h_m"})
    if (!georef.contains(key) || !georef[key].is_number()) throw InputError(georefFile.string() + ": " + key + ": missing");
  const georef::GeodeticPoint origin{georef["lat_deg"].get<double>(), georef["lon_deg"].get<double>(),
                                     georef["h_m"].get<double>()};
  const bool georeferenced = georef.value("georeferenced", true);
  const fs::path featuresFile = odoDir / "features.bin";
  if (!fs::exists(featuresFile))
    throw InputError(featuresFile.string() + ": missing (the odometry ran with odometry.write_features=false)");
  const auto featureFrames = readFeatureFile(featuresFile);
  if (featureFrames.size() != states.size())
    throw InputError(featuresFile.string() + ": " + std::to_string(featureFrames.size()) + " frames, frames.tum has " +
                     std::to_string(states.size()));

  // RTK fixes in the odometry's ENU frame.
  refine::RefineInput input;
  const fs::path gnssFile = ingestDir / "gnss.bin";
  const double maxFixSigma = c.getDouble("gnss_max_fix_sigma_m");
  if (in.hasGnss() && georeferenced) {
    const georef::Georeference geo(origin);
    for (const auto& g : in.gnss()) {
      if (g.status < 0 || !std::isfinite(g.lat_deg) || !std::isfinite(g.lon_deg) || !std::isfinite(g.h_m)) continue;
      refine::GnssPosition p;
      p.t_s = g.t_s;
      p.p_world_antenna = geo.enuFromGeodetic({g.lat_deg, g.lon_deg, g.h_m});
      for (int i = 0; i < 9; ++i) p.covariance_m2(i / 3, i % 3) = g.covariance_enu_m2[i];
      if (g.covariance_type == 0) continue;  // unknown precision: not an RTK fix to anchor on
      p.covariance_m2 = 0.5 * (p.covariance_m2 + p.covariance_m2.transpose()).eval();
      if (std::sqrt(0.5 * (p.covariance_m2(0, 0) + p.covariance_m2(1, 1))) > maxFixSigma) continue;
      if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(p.covariance_m2).eigenvalues().minCoeff() <= 0) continue;
      input.gnss.push_back(p);
    }
  }
  const bool allowUnanchored = c.getBool("allow_unanchored");
  if (input.gnss.empty()) {
    if (!allowUnanchored)
      throw InputError(gnssFile.string() + ": no RTK fix (status >= 0, sigma <= refine.gnss_max_fix_sigma_m = " +
                       std::to_string(maxFixSigma) +
                       " m" + (georeferenced ? "" : ", and odometry/georef.json is not georeferenced") +
                       "): the refinement has no anchor (set refine.allow_unanchored=true to refine in the odometry's frame)");
    config.anchored = false;
    ctx.warn("no RTK fix: refined unanchored, in the odometry's frame (refine.allow_unanchored)");
  }
  input.lever_arm_imu_m = rig.gnss ? Eigen::Vector3d(rig.gnss->lever_arm_m[0], rig.gnss->lever_arm_m[1],
                                                     rig.gnss->lever_arm_m[2])
                                   : Eigen::Vector3d::Zero();
  input.noise = imuNoiseOf(rig);
  const auto& lidarAt = rig.lidar.T_imu_lidar.translation_m;
  input.lidar_origin_imu_m = Eigen::Vector3d(lidarAt[0], lidarAt[1], lidarAt[2]);
  if (config.use_wheel_odometer) {
    if (!in.hasWheel())
      throw InputError((ingestDir / "wheel.bin").string() + ": no wheel speeds, but refine.use_wheel_odometer is set");
    for (const auto& w : in.wheel()) input.wheel.push_back({w.t_s, w.speed_m_s});
  }

  // Keyframes and their features.
  const auto keys = refine::selectKeyframes(states, c.getDouble("keyframe_min_distance_m"),
                                            c.getDouble("keyframe_max_interval_s"));
  for (const auto k : keys) {
    input.keyframes.push_back(states[k]);
    refine::FrameFeatures f;
    f.t_s = states[k].t_s;
    const FeatureFrameHeader& h = featureFrames[k].header;
    f.deskew = {Eigen::Vector3d(h.deskew_v_imu_m_s), Eigen::Vector3d(h.deskew_gyro_bias_rad_s)};
    for (const auto& r : featureFrames[k].records) {
      if (r.n < 3) continue;
      if (r.kind == 0) f.planes.push_back(clusterOf(r));
      else if (r.kind == 1 || r.kind == 2) f.rails[r.kind - 1].push_back(clusterOf(r));
      else if (r.kind == 3) f.edges.push_back(clusterOf(r));
    }
    input.features.push_back(std::move(f));
  }
  const double t0 = input.keyframes.front().t_s - 0.05, t1 = input.keyframes.back().t_s + 0.05;
  for (const auto& s : in.imuBetween(t0, t1)) {
    imu::ImuMeasurement m;
    m.t_s = s.t_s;
    m.gyro_rad_s = Eigen::Vector3d(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
    m.accel_m_s2 = Eigen::Vector3d(s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]);
    input.imu.push_back(m);
  }
  if (input.imu.empty() || input.imu.front().t_s > input.keyframes.front().t_s ||
      input.imu.back().t_s < input.keyframes.back().t_s)
    throw InputError((ingestDir / "imu.bin").string() + ": the IMU readings do not cover the odometry's frames");

  // Solve.
  const imu::EarthModel earth(origin.lat_deg, origin.lon_deg, origin.h_m, georeferenced, true);
  // Progress in iterations (the ETA is an upper bound: a round stops when it converges).
  const std::size_t perRound = static_cast<std::size_t>(config.max_iterations);
  Progress progress = ctx.progress("iterations", static_cast<std::size_t>(config.outer_rounds) * perRound);
  const refine::RefineResult r = refine::refineBatch(
      input, config, earth,
      [&](int i, const refine::RoundSummary&) { progress.update(static_cast<std::size_t>(i + 1) * perRound); },
      [&](int i, int it) { progress.update(static_cast<std::size_t>(i) * perRound + std::min<std::size_t>(it, perRound)); });
  progress.finish();

  // Outputs.
  PoseTrajectory kf, rate;
  for (const auto& s : r.keyframes) kf.stamps_s.push_back(s.t_s), kf.T_world_body.push_back(s.T_world_imu);
  for (const auto& p : refine::refinedImuRatePoses(r.keyframes, input.imu, earth))
    rate.stamps_s.push_back(p.t_s), rate.T_world_body.push_back(p.T_world_imu);
  writeTumTrajectoryFile(ctx.out() / "keyframes.tum", kf);
  writeTumTrajectoryFile(ctx.out() / "trajectory.tum", rate);

  nlohmann::json g = georef;
  g["frame"] = "ENU";
  g["anchored"] = config.anchored;
  g["anchor"] = config.anchored ? "rtk_fixes" : "odometry_first_pose";
  g["gnss_fixes_used"] = r.gnss_fixes_used;
  writeJsonFile(ctx.out() / "georef.json", g);

  nlohmann::json u = nlohmann::json::object();
  {
    nlohmann::json ts = nlohmann::json::array(), along = nlohmann::json::array(), cross = nlohmann::json::array(),
                   vert = nlohmann::json::array();
    for (std::size_t k = 0; k < r.position_covariance.size(); ++k) {
      const Eigen::Matrix3d A = trackAxes(r.keyframes[k]);
      const Eigen::Matrix3d C = A * r.position_covariance[k] * A.transpose();
      ts.push_back(r.keyframes[k].t_s);
      along.push_back(std::sqrt(std::max(0.0, C(0, 0))));
      cross.push_back(std::sqrt(std::max(0.0, C(1, 1))));
      vert.push_back(std::sqrt(std::max(0.0, C(2, 2))));
    }
    u = {{"keyframes", r.position_covariance.size()},
         {"frame", "track: along = horizontal direction of travel, cross = horizontal to the left, vertical = up"},
         {"available", !r.position_covariance.empty()},
         {"method", "landmarks eliminated (Schur complement), banded Cholesky of the keyframes' information, Takahashi selected inversion"},
         {"bandwidth", r.uncertainty_bandwidth},
         {"columns", {{"t_s", ts}, {"sigma_along_m", along}, {"sigma_cross_m", cross}, {"sigma_vertical_m", vert}}}};
  }
  if (!r.uncertainty_note.empty()) u["note"] = r.uncertainty_note;
  writeJsonFile(ctx.out() / "uncertainty.json", u);

  nlohmann::json rounds = nlohmann::json::array();
  for (const auto& s : r.rounds)
    rounds.push_back({{"plane_landmarks", s.plane_landmarks},
                      {"rail_landmarks", s.rail_landmarks},
                      {"plane_observations", s.plane_observations},
                      {"rail_observations", s.rail_observations},
                      {"edge_landmarks", s.edge_landmarks},
                      {"parallel_plane_landmarks", s.parallel_plane_landmarks},
                      {"edge_observations", s.edge_observations},
                      {"rejected_observations", s.rejected_observations},
                      {"far_plane_observations", s.far_plane_observations},
                      {"iterations", s.iterations},
                      {"initial_cost", s.initial_cost},
                      {"final_cost", s.final_cost},
                      {"time_s", s.time_s},
                      {"time_residuals_s", s.time_residuals_s},
                      {"time_jacobians_s", s.time_jacobians_s},
                      {"time_linear_solver_s", s.time_linear_solver_s},
                      {"time_association_s", s.time_association_s},
                      {"time_setup_s", s.time_setup_s},
                      {"time_preprocess_s", s.time_preprocess_s},
                      {"termination", s.termination}});
  nlohmann::json residuals = nlohmann::json::object();
  for (const auto& f : r.residuals)
    residuals[f.kind] = {{"blocks", f.blocks}, {"cost", f.cost}, {"rms_whitened", f.rms_whitened}, {"rms_metric", f.rms_metric}};
  const auto& last = r.rounds.back();
  nlohmann::json report = {
      {"keyframes", r.keyframes.size()},
      {"odometry_frames", states.size()},
      {"anchored", config.anchored},
      {"gnss_fixes_used", r.gnss_fixes_used},
      {"cost_before", r.cost_before},
      {"cost_after", r.cost_after},
      {"residuals", residuals},
      {"landmarks", {{"planes", last.plane_landmarks}, {"rails", last.rail_landmarks}, {"edges", last.edge_landmarks},
                     {"edge_observations", last.edge_observations},
                     {"plane_observations", last.plane_observations}, {"rail_observations", last.rail_observations}}},
      {"iterations", [&] {
         int n = 0;
         for (const auto& s : r.rounds) n += s.iterations;
         return n;
       }()},
      {"rounds", rounds},
      {"map_consistency", {{"median_plane_thickness_before_m", r.plane_spread_before_m},
                           {"median_plane_thickness_after_m", r.plane_spread_after_m}}},
      {"wheel_scale", config.use_wheel_odometer ? nlohmann::json(r.wheel_scale) : nlohmann::json(nullptr)},
      {"time_s", {{"solve", r.solve_time_s}, {"uncertainty", r.uncertainty_time_s}}}};
  writeJsonFile(ctx.out() / "report.json", report);

  ctx.count("keyframes", static_cast<double>(r.keyframes.size()));
  ctx.count("plane_landmarks", static_cast<double>(last.plane_landmarks));
  ctx.count("rail_landmarks", static_cast<double>(last.rail_landmarks));
  ctx.count("gnss_fixes_used", static_cast<double>(r.gnss_fixes_used));
  ctx.count("cost_before", r.cost_before);
  ctx.count("cost_after", r.cost_after);
  if (config.uncertainty_every > 0 && r.position_covariance.empty())
    ctx.warn("the marginal covariance could not be computed (" + r.uncertainty_note + "): uncertainty.json is empty");
}

}  // namespace metroloc
