#include "export_run.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <type_traits>
#include <unordered_map>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "export_colour.h"
#include "export_tile_writer.h"
#include "formats/ingest/reader.h"
#include "formats/odometry/feature_records.h"
#include "formats/rig.h"
#include "formats/rig_pose.h"
#include "formats/trajectory/tum.h"
#include "mapping/huge_page_array.h"
#include "mapping/tiled_accumulator.h"
#include "mapping/trajectory_sampler.h"
#include "stagekit/json_io.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {

namespace {

using Clock = std::chrono::steady_clock;

struct ExportConfig {
  double leaf_m, tile_length_m, tile_overlap_m, max_range_m, min_range_m, max_pose_gap_s;
  std::string crs, geoid;
  std::set<std::string> formats;
  mapping::OutlierFilterConfig filter;
  bool classify_rails;
  double draco_max_error_m;
  int draco_compression_level;
  double vdb_point_voxel_m;
  bool camera_colour;
  mapping::ColourOptions colour;
  double page_cache_mb;
};

ExportConfig exportConfig(const Config& c) {
  ExportConfig k;
  k.leaf_m = c.getDouble("voxel_leaf_m");
  k.tile_length_m = c.getDouble("tile_length_m");
  k.tile_overlap_m = c.getDouble("tile_overlap_m");
  k.max_range_m = c.getDouble("max_range_m");
  k.min_range_m = c.getDouble("min_range_m");
  k.max_pose_gap_s = c.getDouble("max_pose_gap_s");
  k.crs = c.getString("crs");
  k.geoid = c.getString("geoid");
  for (const auto& f : c.node("formats")) {
    const std::string name = f.as<std::string>();
    if (name != "las" && name != "draco" && name != "vdb")
      throw ConfigError("export.formats: '" + name + "' is not one of las, draco, vdb");
    k.formats.insert(name);
  }
  k.filter.radius_m = c.getDouble("filter_radius_m");
  k.filter.radius_min_neighbors = c.getInt("radius_min_neighbors");
  k.filter.statistical_k = c.getInt("statistical_k");
  k.filter.statistical_std_ratio = c.getDouble("statistical_std_ratio");
  k.classify_rails = c.getBool("classify_rails");
  k.draco_max_error_m = c.getDouble("draco_max_error_m");
  k.draco_compression_level = c.getInt("draco_compression_level");
  k.vdb_point_voxel_m = c.getDouble("vdb_point_voxel_m");
  k.camera_colour = c.getBool("camera_colour");
  k.colour.block_px = c.getInt("colour_block_px");
  k.colour.depth_tolerance_m = c.getDouble("colour_depth_tolerance_m");
  k.page_cache_mb = c.getDouble("page_cache_mb");
  if (!(k.page_cache_mb >= 0)) throw ConfigError("export.page_cache_mb: must be >= 0");
  if (k.colour.block_px < 1) throw ConfigError("export.colour_block_px: must be >= 1");
  if (!(k.colour.depth_tolerance_m >= 0)) throw ConfigError("export.colour_depth_tolerance_m: must be >= 0");
  auto positive = [](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(std::string("export.") + key + ": must be > 0");
  };
  positive(k.leaf_m, "voxel_leaf_m");
  positive(k.tile_length_m, "tile_length_m");
  positive(k.max_range_m, "max_range_m");
  positive(k.max_pose_gap_s, "max_pose_gap_s");
  positive(k.filter.radius_m, "filter_radius_m");
  positive(k.filter.statistical_std_ratio, "statistical_std_ratio");
  positive(k.draco_max_error_m, "draco_max_error_m");
  positive(k.vdb_point_voxel_m, "vdb_point_voxel_m");
  if (!(k.tile_overlap_m >= 0) || !(k.tile_overlap_m < 0.5 * k.tile_length_m))
    throw ConfigError("export.tile_overlap_m: must be >= 0 and below half of export.tile_length_m");
  if (k.tile_overlap_m < k.filter.radius_m)
    throw ConfigError("export.tile_overlap_m: must be at least export.filter_radius_m (the filters see across tile borders)");
  if (k.filter.radius_min_neighbors < 0) throw ConfigError("export.radius_min_neighbors: must be >= 0");
  if (k.filter.statistical_k < 0 || k.filter.statistical_k > 64) throw ConfigError("export.statistical_k: must be 0..64");
  if (k.draco_compression_level < 0 || k.draco_compression_level > 10) throw ConfigError("export.draco_compression_level: must be 0..10");
  if (!(k.min_range_m >= 0) || !(k.min_range_m < k.max_range_m)) throw ConfigError("export.min_range_m: must be >= 0 and below max_range_m");
  return k;
}

georef::GeodeticPoint readOrigin(const fs::path& file) {
  const nlohmann::json j = readJsonFile(file);
  if (j.contains("frame") && j["frame"] != "ENU") throw InputError(file.string() + ": frame: not \"ENU\"");
  return {jsonNumber(j, "lat_deg", file), jsonNumber(j, "lon_deg", file), jsonNumber(j, "h_m", file)};
}

// The world pose of the LiDAR over one frame, sampled every step_s, each point's pose linear
// between two samples (the rotation over a millisecond is far below the range noise).
class FramePoses {
 public:
  static constexpr double kStep = 0.0005;
  bool prepare(const mapping::TrajectorySampler& traj, const Eigen::Isometry3d& T_imu_lidar, double t0, double t1,
               double max_gap_s) {
    t0_ = t0;
    const int k = std::max(2, static_cast<int>(std::ceil((t1 - t0) / kStep)) + 1);
    R_.resize(k), p_.resize(k), ok_.resize(k);
    bool any = false;
    for (int i = 0; i < k; ++i) {
      const auto T = traj.at(t0 + i * kStep, max_gap_s);
      ok_[i] = T.has_value();
      if (T) {
        const Eigen::Isometry3d W = *T * T_imu_lidar;
        R_[i] = W.linear(), p_[i] = W.translation();
        any = true;
      }
    }
    return any;
  }
  // False where the trajectory has no pose.
  bool world(double t, const Eigen::Vector3d& x, Eigen::Vector3d& out) const {
    const double f = (t - t0_) / kStep;
    int i = static_cast<int>(std::floor(f));
    i = std::clamp(i, 0, static_cast<int>(R_.size()) - 2);
    const double a = std::clamp(f - i, 0.0, 1.0);
    if (!ok_[i] || !ok_[i + 1]) return false;
    out = (1.0 - a) * (R_[i] * x + p_[i]) + a * (R_[i + 1] * x + p_[i + 1]);
    return true;
  }

 private:
  double t0_ = 0;
  std::vector<Eigen::Matrix3d> R_;
  std::vector<Eigen::Vector3d> p_;
  std::vector<bool> ok_;
};


}  // namespace

void runExport(StageContext& ctx) {
  const ExportConfig cfg = exportConfig(ctx.stageConfig());
  mapping::PageCache::setLimit(static_cast<std::size_t>(cfg.page_cache_mb * 1024 * 1024));
  const fs::path ingestDir = ctx.requireStage("ingest");
  const fs::path refineDir = ctx.requireStage("refine");
  const fs::path trajFile = refineDir / "trajectory.tum", georefFile = refineDir / "georef.json";
  for (const auto& f : {trajFile, georefFile})
    if (!fs::is_regular_file(f)) throw InputError(f.string() + ": missing (refine's output)");
  ctx.readInput("refine/trajectory.tum");
  ctx.readInput("refine/georef.json");
  ctx.readInput("ingest/rig.yaml");

  // The frame: refine's ENU, its georeferencing, the CRS asked for.
  const georef::GeodeticPoint origin = readOrigin(georefFile);
  georef::GeoreferenceOptions gopt;
  try {
    gopt.crs = georef::parseProjectedCrsSpec(cfg.crs);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("export.crs: ") + e.what());
  }
  gopt.vertical.geoid = cfg.geoid;
  std::optional<georef::Georeference> geo;
  try {
    geo.emplace(origin, gopt);
  } catch (const georef::GeoidUnavailable& e) {
    throw ConfigError(std::string("export.geoid: ") + e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(georefFile.string() + ": origin with export.crs '" + cfg.crs + "': " + e.what());
  }

  const Rig rig = readRigFile(ingestDir / "rig.yaml");
  const Eigen::Isometry3d T_imu_lidar = isometryOf(rig.lidar.T_imu_lidar);
  const IngestReader in(ingestDir);
  const PoseTrajectory traj = readTumTrajectory(trajFile);
  std::optional<mapping::TrajectorySampler> sampler;
  try {
    sampler.emplace(traj.stamps_s, traj.T_world_body);
  } catch (const std::invalid_argument& e) {
    throw InputError(trajFile.string() + ": " + e.what());
  }

  // Rail points found by the odometry (never the truth's labels).
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> rails;
  const fs::path railFile = ctx.runDir() / "odometry" / "rail_points.bin";
  if (cfg.classify_rails && fs::is_regular_file(railFile)) {
    ctx.readInput("odometry/rail_points.bin");
    for (auto& f : readRailPointsFile(railFile)) {
      std::sort(f.indices.begin(), f.indices.end());
      rails[f.frame_index] = std::move(f.indices);
    }
  }

  // Camera colour when the rig has a camera and ingest/ its images.
  std::optional<ExportColour> colour;
  if (cfg.camera_colour && rig.camera && in.hasCamera() && !in.cameraImages().empty()) {
    ctx.readInput("ingest/camera_index.bin");
    ctx.readInput("ingest/camera.bin");
    colour.emplace(rig, in, cfg.colour);
  }

  const auto frames = in.lidarFrames();
  if (frames.empty()) throw InputError((ingestDir / "lidar_index.bin").string() + ": no LiDAR frames");
  mapping::TiledAccumulator acc(cfg.leaf_m, cfg.tile_length_m, cfg.tile_overlap_m, sampler->length());
  spdlog::info("export: {} LiDAR frames, trajectory {:.1f} m, {} tiles of {} m", frames.size(), sampler->length(),
               acc.tileCount(), cfg.tile_length_m);

  fs::create_directories(ctx.out() / "tiles");
  TileWriterConfig tw;
  tw.tiles_dir = ctx.out() / "tiles";
  tw.formats = cfg.formats;
  tw.leaf_m = cfg.leaf_m;
  tw.filter = cfg.filter;
  tw.draco_max_error_m = cfg.draco_max_error_m;
  tw.draco_compression_level = cfg.draco_compression_level;
  tw.vdb_point_voxel_m = cfg.vdb_point_voxel_m;
  tw.gps_time = gpsTimeBaseFor(frames.front().t_start_s);
  tw.crs_spec = cfg.crs;
  tw.colour = colour.has_value();
  TileTotals totals;
  nlohmann::json tiles = nlohmann::json::array();
  std::size_t peak_open_bytes = 0, peak_open_tiles = 0;
  auto write = [&](std::vector<mapping::FinishedTile>&& done) {
    for (auto& t : done) {
      tiles.push_back(writeTile(t, acc.tileCount(), *geo, tw, totals));
      spdlog::debug("export: {} written: {} points", tiles.back()["name"].get<std::string>(), tiles.back()["points"].get<std::size_t>());
    }
  };

  std::uint64_t read = 0, beyond_range = 0, no_pose = 0, added = 0, rail_points = 0;
  double accumulate_s = 0, colour_s = 0, voxelize_s = 0;  // voxelize: the grids' add and take
  auto timed = [&voxelize_s](auto&& f) {
    const auto t = Clock::now();
    auto done = [&] { voxelize_s += std::chrono::duration<double>(Clock::now() - t).count(); };
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      done();
    } else {
      auto r = f();
      done();
      return r;
    }
  };
  const double min_r2 = cfg.min_range_m * cfg.min_range_m, max_r2 = cfg.max_range_m * cfg.max_range_m;
  FramePoses poses;
  std::vector<mapping::PointSample> batch;
  Progress progress = ctx.progress("frames", frames.size());
  std::size_t released = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    const auto pts = in.lidarPoints(i);
    read += pts.size();
    if (pts.empty()) continue;
    const auto t_start = Clock::now();
    const double t0 = f.t_start_s + std::min(0.0f, f.t_point_min_s), t1 = f.t_start_s + std::max(f.t_point_max_s, 0.0f);
    if (!poses.prepare(*sampler, T_imu_lidar, t0, t1, cfg.max_pose_gap_s)) {
      no_pose += pts.size();
      continue;
    }
    // Chainage of a point: the vehicle's at mid-frame plus the point's offset along the path.
    const double t_mid = 0.5 * (t0 + t1);
    const double s_mid = sampler->chainageAt(t_mid);
    const Eigen::Vector3d c_mid = sampler->positionAtChainage(s_mid), dir = sampler->directionAtChainage(s_mid);
    const auto rit = rails.find(static_cast<std::uint32_t>(i));
    const std::vector<std::uint32_t>* rail = rit == rails.end() ? nullptr : &rit->second;
    std::size_t next_rail = 0;
    batch.clear();
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const LidarPoint& q = pts[k];
      const Eigen::Vector3d x(q.x_m, q.y_m, q.z_m);
      const double r2 = x.squaredNorm();
      if (r2 > max_r2 || r2 < min_r2) {
        ++beyond_range;
        continue;
      }
      const double t = f.t_start_s + q.t_s;
      Eigen::Vector3d w;
      if (!poses.world(t, x, w)) {
        ++no_pose;
        continue;
      }
      bool is_rail = false;
      if (rail) {
        while (next_rail < rail->size() && (*rail)[next_rail] < k) ++next_rail;
        is_rail = next_rail < rail->size() && (*rail)[next_rail] == k;
        rail_points += is_rail;
      }
      batch.push_back({w, t, q.intensity, static_cast<float>(s_mid + (w - c_mid).dot(dir)), is_rail});
    }
    if (colour) {
      const auto t_colour = Clock::now();
      colour->colourSweep(t0, t1, *sampler, cfg.max_pose_gap_s, batch);
      colour_s += std::chrono::duration<double>(Clock::now() - t_colour).count();
    }
    timed([&] { acc.add(batch); });
    added += batch.size();
    accumulate_s += std::chrono::duration<double>(Clock::now() - t_start).count();
    peak_open_bytes = std::max(peak_open_bytes, acc.openMemoryBytes());
    peak_open_tiles = std::max(peak_open_tiles, acc.openTiles());
    // Tiles the vehicle has left for good: no later point can come back beyond the range.
    const double s_vehicle = sampler->chainageAt(f.t_start_s);
    write(timed([&] { return acc.finishBelow(s_vehicle - cfg.max_range_m - 1.0); }));
    if (i % 50 == 49) {
      in.releaseLidarPoints(released, i);
      released = i;
    }
    progress.update(i + 1);
  }
  write(timed([&] { return acc.finishAll(); }));
  progress.finish();

  if (acc.latePoints() > 0)
    ctx.warn(std::to_string(acc.latePoints()) + " points came for tiles already written (the vehicle went back further than export.max_range_m) and were dropped");
  if (no_pose > 0) ctx.warn(std::to_string(no_pose) + " LiDAR points at times without a refined pose were dropped");
  if (totals.written == 0) ctx.warn("the map is empty");

  const auto& crs = geo->crs();
  nlohmann::json doc = {
      {"schema", "metroloc.export_map/1"},
      {"frame", {{"origin", {{"lat_deg", origin.lat_deg}, {"lon_deg", origin.lon_deg}, {"h_m", origin.h_m}}},
                 {"enu", "east-north-up at the origin (refine/georef.json), WGS 84, ellipsoidal height"}}},
      {"crs", {{"spec", cfg.crs}, {"name", crs.name}, {"wkt", geo->wkt()},
               {"epsg", crs.epsg ? nlohmann::json(*crs.epsg) : nlohmann::json(nullptr)},
               {"geoid", cfg.geoid}, {"heights", cfg.geoid.empty() ? "ellipsoidal" : "geoid"}}},
      {"gps_time", {{"adjusted_standard", tw.gps_time.adjusted_standard}, {"offset_s", tw.gps_time.offset_s},
                    {"description", tw.gps_time.description}}},
      {"voxel_leaf_m", cfg.leaf_m},
      {"tile_length_m", cfg.tile_length_m},
      {"tile_overlap_m", cfg.tile_overlap_m},
      {"chainage_m", {0.0, sampler->length()}},
      {"formats", cfg.formats},
      {"colour", colour ? nlohmann::json{{"source", "camera"},
                                         {"description", "mean colour of the camera images of each point's sweep that see it (depth buffer of the sweep's LiDAR points); a voxel the mean of its coloured points; voxels no camera saw have none (LAS RGB 0, 0, 0; every colour seen is at least 1 of 65535)"},
                                         {"images_used", colour->imagesUsed()},
                                         {"images_unreadable", colour->imagesUnreadable()},
                                         {"images_without_pose", colour->imagesWithoutPose()},
                                         {"points_coloured", colour->pointsColoured()}}
                        : nlohmann::json{{"source", nullptr},
                                         {"description", cfg.camera_colour ? "no camera in ingest/rig.yaml or no images" : "off (export.camera_colour false)"}}},
      {"counts", {{"points_read", read}, {"points_out_of_range", beyond_range}, {"points_without_pose", no_pose},
                  {"points_accumulated", added}, {"rail_points", rail_points}, {"points_late", acc.latePoints()},
                  {"voxels", totals.voxels}, {"removed_radius", totals.removed_radius},
                  {"removed_statistical", totals.removed_statistical}, {"points_written", totals.written},
                  {"coloured_points", totals.coloured},
                  {"core_points", totals.core}}},
      {"tiles", tiles}};
  writeJsonFile(ctx.out() / "map.json", doc);

  ctx.count("points_read", double(read));
  ctx.count("points_out_of_range", double(beyond_range));
  ctx.count("points_without_pose", double(no_pose));
  ctx.count("points_accumulated", double(added));
  ctx.count("rail_points", double(rail_points));
  ctx.count("voxels", double(totals.voxels));
  ctx.count("removed_radius", double(totals.removed_radius));
  ctx.count("removed_statistical", double(totals.removed_statistical));
  ctx.count("points_written", double(totals.written));
  ctx.count("coloured_points", double(totals.coloured));
  if (colour) {
    ctx.count("camera_images_used", double(colour->imagesUsed()));
    ctx.count("lidar_points_coloured", double(colour->pointsColoured()));
    if (colour->imagesUnreadable() > 0)
      ctx.warn(std::to_string(colour->imagesUnreadable()) + " camera images could not be decoded or were not of the rig's size and were skipped");
  }
  ctx.count("core_points", double(totals.core));
  ctx.count("tiles", double(tiles.size()));
  ctx.count("peak_open_tiles", double(peak_open_tiles));
  ctx.count("peak_open_voxel_bytes", double(peak_open_bytes));
  ctx.count("time_accumulate_s", accumulate_s);
  ctx.count("time_colour_s", colour_s);
  ctx.count("time_voxelize_s", voxelize_s);
  ctx.count("time_filter_s", totals.filter_s);
  ctx.count("time_georef_s", totals.georef_s);
  ctx.count("time_write_s", totals.write_s);
}

}  // namespace metroloc
