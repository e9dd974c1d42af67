#include "odometry_run.h"
#include "lio_output_writer.h"
#include "segment_start.h"

#include <cmath>
#include <cstdlib>
#include <fstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "formats/ingest/reader.h"
#include "formats/odometry/feature_records.h"
#include "common/rig_imu_noise.h"
#include "formats/rig.h"
#include "formats/rig_pose.h"
#include "formats/trajectory/tum.h"
#include "odometry/imu_rate_trajectory.h"
#include "odometry/lio_estimator.h"
#include "odometry/start_alignment.h"
#include "stagekit/json_io.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {

using odometry::LioConfig;

LioConfig lioConfigOf(const Config& c, const Rig& rig) {
  LioConfig k;
  k.window_frames = c.getInt("window_frames");
  k.features.plane_voxel_m = c.getDouble("plane_voxel_m");
  k.features.min_plane_points = c.getInt("min_plane_points");
  k.features.max_plane_thickness_m = c.getDouble("max_plane_thickness_m");
  k.features.max_planes = c.getInt("max_planes");
  k.features.line_voxel_m = c.getDouble("line_voxel_m");
  k.features.max_line_spread_m = c.getDouble("max_line_spread_m");
  k.features.map_voxel_max_points = c.getDouble("map_voxel_max_points");
  k.use_rails = c.getBool("use_rails");
  k.use_edges = c.getBool("use_edges");
  k.plane_sigma_m = c.getDouble("plane_sigma_m");
  k.max_effective_points = c.getDouble("max_effective_points");
  k.plane_thickness_weight = c.getDouble("plane_thickness_weight");
  k.line_sigma_offset_m = c.getDouble("line_sigma_offset_m");
  k.line_sigma_angle_rad = c.getDouble("line_sigma_angle_rad");
  k.line_match_angle_deg = c.getDouble("line_match_angle_deg");
  k.line_match_distance_m = c.getDouble("line_match_distance_m");
  k.plane_match_angle_deg = c.getDouble("plane_match_angle_deg");
  k.plane_match_distance_m = c.getDouble("plane_match_distance_m");
  k.plane_parallel_angle_deg = c.getDouble("plane_parallel_angle_deg");
  k.max_iterations = c.getInt("max_iterations");
  k.match_rounds = c.getInt("match_rounds");
  k.map_radius_m = c.getDouble("map_radius_m");
  k.degenerate_position_information = c.getDouble("degenerate_position_information");
  k.degenerate_rotation_information = c.getDouble("degenerate_rotation_information");
  k.lidar_sigma_floor_m = c.getDouble("lidar_sigma_floor_m");
  k.lidar_sigma_floor_rad = c.getDouble("lidar_sigma_floor_rad");
  k.prior_decay = c.getDouble("prior_decay");
  k.lidar_constrains_tilt = c.getBool("lidar_constrains_tilt");
  k.features.range_noise_m = c.getDouble("range_noise_m");
  auto positive = [](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(std::string("odometry.") + key + ": must be > 0");
  };
  positive(k.window_frames, "window_frames");
  positive(k.features.plane_voxel_m, "plane_voxel_m");
  positive(k.features.line_voxel_m, "line_voxel_m");
  positive(k.plane_sigma_m, "plane_sigma_m");
  positive(k.line_sigma_offset_m, "line_sigma_offset_m");
  positive(k.line_sigma_angle_rad, "line_sigma_angle_rad");
  if (k.features.range_noise_m < 0) k.features.range_noise_m = rig.lidar.range_noise_m.value_or(0.02);
  return k;
}

double medianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

imu::ImuMeasurement measurementOf(const ImuSample& s) {
  imu::ImuMeasurement m;
  m.t_s = s.t_s;
  m.gyro_rad_s = Eigen::Vector3d(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
  m.accel_m_s2 = Eigen::Vector3d(s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]);
  return m;
}

odometry::StartAlignment alignRunStart(StageContext& ctx, const IngestReader& in, const Rig& rig, double t_state_s) {
  const fs::path ingestDir = in.dir();
  const auto imuAll = in.imu();
  // The start: origin and heading from the RTK fixes, attitude and gyro bias from the IMU at rest.
  std::vector<odometry::GnssObservation> fixes;
  if (in.hasGnss())
    for (const auto& g : in.gnss()) {
      const double sh = std::sqrt(std::max(0.0, 0.5 * (g.covariance_enu_m2[0] + g.covariance_enu_m2[4])));
      fixes.push_back({g.t_s, g.lat_deg, g.lon_deg, g.h_m, g.status, g.covariance_type == 0 ? 0.0 : sh});
    }
  std::vector<imu::ImuMeasurement> restImu;
  for (const auto& s : in.imuBetween(imuAll.front().t_s, imuAll.front().t_s + 15.0)) restImu.push_back(measurementOf(s));
  const Eigen::Vector3d lever = rig.gnss ? Eigen::Vector3d(rig.gnss->lever_arm_m[0], rig.gnss->lever_arm_m[1],
                                                           rig.gnss->lever_arm_m[2])
                                         : Eigen::Vector3d::Zero();
  odometry::StartAlignment start;
  try {
    odometry::StartAlignmentConfig sc;
    const imu::ImuNoise noise = imuNoiseOf(rig);
    sc.gyro_noise_rad_s_sqrt_hz = noise.gyro_noise_rad_s_sqrt_hz;
    sc.accel_noise_m_s2_sqrt_hz = noise.accel_noise_m_s2_sqrt_hz;
    start = odometry::alignStart(restImu, fixes, lever, t_state_s, sc);
  } catch (const std::runtime_error& e) {
    throw InputError((ingestDir / "imu.bin").string() + ": start alignment: " + e.what());
  }
  if (!start.georeferenced) ctx.warn("no RTK fix at rest at the start: the odometry frame is not georeferenced");
  if (start.heading_source == "none") ctx.warn("no RTK track at the start: heading 0 (not north-referenced)");
  return start;
}

void writeGeorefJson(const fs::path& file, const odometry::StartAlignment& start) {
  nlohmann::json g = {{"lat_deg", start.lat_deg},
                      {"lon_deg", start.lon_deg},
                      {"h_m", start.h_m},
                      {"georeferenced", start.georeferenced},
                      {"frame", "ENU"},
                      {"origin_source", start.georeferenced ? "rtk_rest_mean" : "none"},
                      {"heading_source", start.heading_source},
                      {"heading_deg", start.heading_deg},
                      {"heading_sigma_deg", start.heading_sigma_deg},
                      {"rest_fixes", start.rest_fixes},
                      {"heading_fixes", start.heading_fixes}};
  writeJsonFile(file, g);
}

namespace {

// A segment's start (docs/ODOMETRY.md, "Segments"): the state file's state carried by the IMU to
// the segment's first frame end, at most a second (it is written for the segment's start time).
odometry::StartAlignment segmentStart(StageContext& ctx, const IngestReader& in, const OdometrySegment& segment,
                                      double t_first_frame_end_s) {
  const fs::path& file = segment.start_state;
  ctx.readInput(fs::absolute(file));
  odometry::StartAlignment start = readStartState(file);
  const double dt = t_first_frame_end_s - start.state.t_s;
  if (dt < 0 || dt > 1.0)
    throw InputError(file.string() + ": t_s: " + std::to_string(start.state.t_s) + " is " + std::to_string(dt) +
                     " s before the segment's first LiDAR frame end (" + std::to_string(t_first_frame_end_s) +
                     "): expected 0 to 1 s (the state at odometry.segment.start_s)");
  std::vector<imu::ImuMeasurement> imu;
  for (const auto& s : in.imuBetween(start.state.t_s - 0.05, t_first_frame_end_s + 0.05)) imu.push_back(measurementOf(s));
  const imu::EarthModel earth(start.lat_deg, start.lon_deg, start.h_m, start.georeferenced, true);
  try {
    start.state = odometry::carryStateForward(start.state, imu, t_first_frame_end_s,
                                              earth.gravity_world(start.state.T_world_imu.translation()));
  } catch (const std::runtime_error& e) {
    throw InputError((in.dir() / "imu.bin").string() + ": the segment's start state: " + e.what());
  }
  ctx.count("segment_start_t_s", start.state.t_s);
  return start;
}

}  // namespace

void runLidarInertialOdometry(StageContext& ctx) {
  const fs::path ingestDir = ctx.runDir() / "ingest";
  const Rig rig = readRigFile(ingestDir / "rig.yaml");
  const IngestReader in(ingestDir);
  const LioConfig config = lioConfigOf(ctx.stageConfig(), rig);
  const auto frames = in.lidarFrames();
  const auto imuAll = in.imu();
  if (frames.empty()) throw InputError((ingestDir / "lidar_index.bin").string() + ": no LiDAR frames");
  if (imuAll.size() < 2) throw InputError((ingestDir / "imu.bin").string() + ": fewer than two IMU samples");

  // The segment of the run (all of it unless odometry.segment says otherwise), and its first frame:
  // the first whose start follows the first IMU sample and the segment's start.
  const OdometrySegment segment = segmentOf(ctx.stageConfig(), ctx.runDir(), imuAll.front().t_s);
  const double firstStart = std::max(imuAll.front().t_s, segment.start_t_s);
  std::size_t first = 0;
  while (first < frames.size() && frames[first].t_start_s < firstStart) ++first;
  if (first >= frames.size())
    throw InputError((ingestDir / "lidar_index.bin").string() + ": no LiDAR frame after " +
                     (segment.start_state.empty() ? "the first IMU sample" : "odometry.segment.start_s"));
  const auto frameEnd = [&](std::size_t i) { return frames[i].t_start_s + frames[i].sweep_s; };
  const odometry::StartAlignment start =
      segment.start_state.empty() ? alignRunStart(ctx, in, rig, frameEnd(first)) : segmentStart(ctx, in, segment, frameEnd(first));

  const imu::EarthModel earth(start.lat_deg, start.lon_deg, start.h_m, start.georeferenced, true);
  odometry::LioEstimator lio(config, imuNoiseOf(rig), earth, isometryOf(rig.lidar.T_imu_lidar));
  lio.initialize(start.state, start.sigmas);
  LioOutputWriter writer(ctx.out(), ctx.stageConfig().getBool("write_features"), earth);

  std::size_t nextImu = 0;
  while (nextImu < imuAll.size() && imuAll[nextImu].t_s < start.state.t_s - 0.05) ++nextImu;
  std::vector<double> frameStart(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) frameStart[i] = frames[i].t_start_s;
  auto emit = [&](std::vector<odometry::LioOutput>&& outs) {
    for (auto& o : outs) {
      const std::size_t fi = o.diagnostics.frame_index;
      writer.add(std::move(o), fi < frames.size() ? frameStart[fi] : 0.0);
    }
  };

  Progress progress = ctx.progress("frames", frames.size() - first);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> trel;
  std::size_t lost = 0;
  for (std::size_t i = first; i < frames.size(); ++i) {
    const double tEnd = frameEnd(i);
    if (tEnd > segment.end_t_s) break;
    if (i > first && tEnd <= frameEnd(i - 1)) continue;
    while (nextImu < imuAll.size() && imuAll[nextImu].t_s <= tEnd + 0.02) lio.addImu(measurementOf(imuAll[nextImu++]));
    if (imuAll[nextImu - 1].t_s < tEnd) break;  // the IMU ends before this frame does
    const auto pts = in.lidarPoints(i);
    xyz.resize(pts.size());
    trel.resize(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      xyz[k] = Eigen::Vector3f(pts[k].x_m, pts[k].y_m, pts[k].z_m);
      trel[k] = pts[k].t_s;
    }
    emit(lio.addFrame(i, frames[i].t_start_s, tEnd, xyz, trel));
    if (i % 50 == 0 && i > first + 1) in.releaseLidarPoints(first, i - 1);
    const auto& d = lio.latestDiagnostics();
    if (i > first + 20 && d.plane_matches + d.line_matches == 0) ++lost;
    progress.update(i - first + 1);
  }
  emit(lio.flush());
  progress.finish();
  writer.finish(start);

  const auto& diag = writer.diagnostics();
  std::vector<double> total, degenerate;
  std::size_t both = 0, degen = 0;
  for (const auto& d : diag) {
    total.push_back(d.time_total_ms);
    both += d.rail_left_found && d.rail_right_found;
    degen += d.degenerate;
  }
  ctx.count("frames", static_cast<double>(diag.size()));
  ctx.count("frames_without_matches", static_cast<double>(lost));
  ctx.count("frames_degenerate", static_cast<double>(degen));
  ctx.count("frames_both_rails", static_cast<double>(both));
  ctx.count("median_frame_time_ms", medianOf(total));
  if (lost > 0) ctx.warn(std::to_string(lost) + " LiDAR frames found no map match (the IMU carried them)");
}

}  // namespace metroloc
