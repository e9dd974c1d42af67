// VIO mode of the odometry stage (the paper's MetroVIO column): images tracked, LiDAR frames as
// depth, the visual-inertial sliding window; the same outputs as LIO mode (frames.tum at the image
// times) plus vio_diagnostics.json.
#include <malloc.h>

#include <cmath>
#include <fstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "common/rig_imu_noise.h"
#include "formats/odometry/feature_records.h"
#include "formats/rig_pose.h"
#include "formats/trajectory/tum.h"
#include "odometry/imu_rate_trajectory.h"
#include "odometry/vio_estimator.h"
#include "odometry_run.h"
#include "stagekit/json_io.h"
#include "stagekit/errors.h"
#include "vision/line_tracker.h"
#include "vision/point_tracker.h"

namespace fs = std::filesystem;

namespace metroloc {

odometry::VioConfig vioConfigOf(const Config& c) {
  odometry::VioConfig k;
  k.window_frames = c.getInt("vio.window_frames");
  k.pixel_sigma_px = c.getDouble("vio.pixel_sigma_px");
  k.cauchy_whitened = c.getDouble("vio.cauchy_whitened");
  k.use_lidar_depth = c.getBool("vio.use_lidar_depth");
  k.lidar_depth_sigma_m = c.getDouble("vio.lidar_depth_sigma_m");
  k.lidar_depth_sigma_rel = c.getDouble("vio.lidar_depth_sigma_rel");
  k.min_triangulation_deg = c.getDouble("vio.min_triangulation_deg");
  k.outlier_px = c.getDouble("vio.outlier_px");
  k.max_iterations = c.getInt("vio.max_iterations");
  k.depth.search_radius_px = c.getDouble("vio.depth_search_radius_px");
  k.depth.min_points = c.getInt("vio.depth_min_points");
  k.depth.max_plane_rms_m = c.getDouble("vio.depth_max_plane_rms_m");
  k.lidar_point_stride = c.getInt("vio.lidar_point_stride");
  k.use_lines = c.getBool("vio.lines.enabled");
  k.line_min_triangulation_deg = c.getDouble("vio.lines.min_triangulation_deg");
  k.line_outlier_px = c.getDouble("vio.lines.outlier_px");
  k.line_lidar_depth = c.getBool("vio.lines.lidar_depth");
  k.line_depth_samples = c.getInt("vio.lines.depth_samples");
  k.line_depth_max_rms_m = c.getDouble("vio.lines.depth_max_rms_m");
  if (k.line_depth_samples < 3) throw ConfigError("odometry.vio.lines.depth_samples: must be >= 3");
  if (k.lidar_point_stride < 1) throw ConfigError("odometry.vio.lidar_point_stride: must be >= 1");
  auto positive = [](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(std::string("odometry.vio.") + key + ": must be > 0");
  };
  positive(k.window_frames - 1, "window_frames (at least 2)");
  positive(k.pixel_sigma_px, "pixel_sigma_px");
  positive(k.lidar_depth_sigma_m, "lidar_depth_sigma_m");
  positive(k.outlier_px, "outlier_px");
  positive(k.max_iterations, "max_iterations");
  positive(k.depth.search_radius_px, "depth_search_radius_px");
  positive(k.line_min_triangulation_deg, "lines.min_triangulation_deg");
  positive(k.line_outlier_px, "lines.outlier_px");
  positive(k.line_depth_max_rms_m, "lines.depth_max_rms_m");
  return k;
}

std::optional<vision::LineTrackerConfig> lineTrackerConfigOf(const Config& c) {
  if (!c.getBool("vio.lines.enabled")) return std::nullopt;
  vision::LineTrackerConfig k;
  k.max_lines = c.getInt("vio.lines.max_lines");
  k.min_missing_to_detect = c.getInt("vio.lines.min_missing_to_detect");
  k.min_length_px = c.getDouble("vio.lines.min_length_px");
  k.lsd_scale = c.getDouble("vio.lines.lsd_scale");
  k.klt_window_px = c.getInt("vio.klt_window_px");
  if (k.max_lines <= 0) throw ConfigError("odometry.vio.lines.max_lines: must be > 0");
  if (!(k.min_length_px > 0)) throw ConfigError("odometry.vio.lines.min_length_px: must be > 0");
  if (!(k.lsd_scale > 0) || k.lsd_scale > 1) throw ConfigError("odometry.vio.lines.lsd_scale: must be in (0, 1]");
  return k;
}

vision::PointTrackerConfig trackerConfigOf(const Config& c) {
  vision::PointTrackerConfig k;
  k.max_points = c.getInt("vio.max_points");
  k.min_distance_px = c.getDouble("vio.min_distance_px");
  k.min_tracked = c.getInt("vio.min_tracked");
  k.ransac_threshold_px = c.getDouble("vio.ransac_threshold_px");
  k.max_backtrack_error_px = c.getDouble("vio.max_backtrack_error_px");
  k.min_missing_to_detect = c.getInt("vio.min_missing_to_detect");
  k.klt_window_px = c.getInt("vio.klt_window_px");
  if (k.klt_window_px < 5) throw ConfigError("odometry.vio.klt_window_px: must be >= 5");
  k.equalize = c.getBool("vio.equalize");
  if (k.max_points <= 0) throw ConfigError("odometry.vio.max_points: must be > 0");
  if (!(k.min_distance_px > 0)) throw ConfigError("odometry.vio.min_distance_px: must be > 0");
  return k;
}

vision::PinholeCamera pinholeOf(const CameraRig& cam) {
  vision::PinholeCamera camera;
  camera.width_px = cam.width, camera.height_px = cam.height;
  camera.fx = cam.intrinsics.fx, camera.fy = cam.intrinsics.fy, camera.cx = cam.intrinsics.cx, camera.cy = cam.intrinsics.cy;
  camera.k1 = cam.distortion[0], camera.k2 = cam.distortion[1], camera.p1 = cam.distortion[2], camera.p2 = cam.distortion[3];
  return camera;
}

void warnUntrackedImage(StageContext& ctx, const TrackedImage& image, std::size_t& untracked) {
  if (untracked++ == 0) ctx.warn(image.problem + ", skipped (and any others like it)");
}

void keepImageBuffersOnHeap() {
  // Image-sized buffers (OpenCV's per-call temporaries: corner detection, pyramids, CLAHE) are above
  // glibc's default mmap threshold, so every image would map fresh pages and fault them in; on
  // this VM that cost 30 ms per 2 MB buffer (measured, docs/BENCHMARKS.md). Keep them on the heap.
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
}

void writeVioDiagnostics(const fs::path& file, const std::vector<odometry::VioDiagnostics>& diag,
                         const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& biases) {
  nlohmann::json d;
  auto col = [&](const char* name, auto get) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t i = 0; i < diag.size(); ++i) a.push_back(get(diag[i], i));
    d[name] = std::move(a);
  };
  using D = odometry::VioDiagnostics;
  auto vec3 = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
  col("t_s", [](const D& x, std::size_t) { return x.t_s; });
  col("image_index", [](const D& x, std::size_t) { return x.image_index; });
  col("tracked", [](const D& x, std::size_t) { return x.tracked; });
  col("detected", [](const D& x, std::size_t) { return x.detected; });
  col("lost_flow", [](const D& x, std::size_t) { return x.lost_flow; });
  col("lost_backtrack", [](const D& x, std::size_t) { return x.lost_backtrack; });
  col("lost_ransac", [](const D& x, std::size_t) { return x.lost_ransac; });
  col("too_few_tracked", [](const D& x, std::size_t) { return x.too_few_tracked; });
  col("depth_associated", [](const D& x, std::size_t) { return x.depth_associated; });
  col("features_used", [](const D& x, std::size_t) { return x.features_used; });
  col("features_lidar_depth", [](const D& x, std::size_t) { return x.features_lidar_depth; });
  col("reprojection_factors", [](const D& x, std::size_t) { return x.reprojection_factors; });
  col("outliers_removed", [](const D& x, std::size_t) { return x.outliers_removed; });
  col("reprojection_rms_px", [](const D& x, std::size_t) { return x.reprojection_rms_px; });
  col("lines_tracked", [](const D& x, std::size_t) { return x.lines_tracked; });
  col("lines_detected", [](const D& x, std::size_t) { return x.lines_detected; });
  col("lines_used", [](const D& x, std::size_t) { return x.lines_used; });
  col("line_factors", [](const D& x, std::size_t) { return x.line_factors; });
  col("line_outliers_removed", [](const D& x, std::size_t) { return x.line_outliers_removed; });
  col("line_residual_rms_px", [](const D& x, std::size_t) { return x.line_residual_rms_px; });
  col("visually_constrained", [](const D& x, std::size_t) { return x.visually_constrained; });
  col("iterations", [](const D& x, std::size_t) { return x.iterations; });
  col("accel_bias_m_s2", [&](const D&, std::size_t i) { return vec3(biases[i].first); });
  col("gyro_bias_rad_s", [&](const D&, std::size_t i) { return vec3(biases[i].second); });
  col("time_track_ms", [](const D& x, std::size_t) { return x.time_track_ms; });
  col("time_track_lines_ms", [](const D& x, std::size_t) { return x.time_track_lines_ms; });
  col("time_depth_ms", [](const D& x, std::size_t) { return x.time_depth_ms; });
  col("time_solve_ms", [](const D& x, std::size_t) { return x.time_solve_ms; });
  col("time_marginalize_ms", [](const D& x, std::size_t) { return x.time_marginalize_ms; });
  col("time_total_ms", [](const D& x, std::size_t) { return x.time_total_ms; });
  col("cpu_track_ms", [](const D& x, std::size_t) { return x.cpu_track_ms; });
  col("cpu_depth_ms", [](const D& x, std::size_t) { return x.cpu_depth_ms; });
  col("cpu_solve_ms", [](const D& x, std::size_t) { return x.cpu_solve_ms; });
  col("cpu_total_ms", [](const D& x, std::size_t) { return x.cpu_total_ms; });
  writeJsonFile(file, {{"frames", diag.size()}, {"columns", d}});
}

void runVisualInertialOdometry(StageContext& ctx) {
  keepImageBuffersOnHeap();
  const fs::path ingestDir = ctx.runDir() / "ingest";
  const Rig rig = readRigFile(ingestDir / "rig.yaml");
  const IngestReader in(ingestDir);
  const Config& cfg = ctx.stageConfig();
  const odometry::VioConfig config = vioConfigOf(cfg);
  const vision::PointTrackerConfig trackCfg = trackerConfigOf(cfg);
  if (!rig.camera) throw InputError((ingestDir / "rig.yaml").string() + ": camera: missing (odometry.mode vio needs a camera)");
  const auto images = in.cameraImages();
  const auto imuAll = in.imu();
  if (images.empty()) throw InputError((ingestDir / "camera_index.bin").string() + ": no camera images (odometry.mode vio)");
  if (imuAll.size() < 2) throw InputError((ingestDir / "imu.bin").string() + ": fewer than two IMU samples");
  const CameraRig& cam = *rig.camera;
  const vision::PinholeCamera camera = pinholeOf(cam);

  // The first image after the first IMU sample (times in ingest are IMU time: stamp + time offset).
  std::size_t first = 0;
  while (first < images.size() && images[first].t_s < imuAll.front().t_s + 0.05) ++first;
  if (first >= images.size()) throw InputError((ingestDir / "camera_index.bin").string() + ": no image after the first IMU sample");
  const odometry::StartAlignment start = alignRunStart(ctx, in, rig, images[first].t_s);
  const imu::EarthModel earth(start.lat_deg, start.lon_deg, start.h_m, start.georeferenced, true);
  odometry::VioEstimator vio(config, imuNoiseOf(rig), earth, camera, isometryOf(cam.T_imu_camera),
                             isometryOf(rig.lidar.T_imu_lidar));
  vio.initialize(start.state, start.sigmas);
  vision::PointTracker tracker(trackCfg, camera);
  const std::optional<vision::LineTrackerConfig> lineCfg = lineTrackerConfigOf(cfg);
  std::unique_ptr<vision::LineTracker> lineTracker;
  if (lineCfg) lineTracker = std::make_unique<vision::LineTracker>(*lineCfg, camera);
  cv::setNumThreads(ctx.threads());  // OpenCV's own parallel loops keep to the stage's --threads

  const auto frames = in.lidarFrames();
  std::size_t nextFrame = 0, nextImu = 0;
  while (nextImu < imuAll.size() && imuAll[nextImu].t_s < start.state.t_s - 0.05) ++nextImu;
  auto feedImu = [&](double t) {
    while (nextImu < imuAll.size() && imuAll[nextImu].t_s <= t + 0.02) vio.addImu(measurementOf(imuAll[nextImu++]));
    return nextImu > 0 && imuAll[nextImu - 1].t_s >= t;
  };

  PoseTrajectory imuRate, states;
  std::vector<odometry::VioDiagnostics> diag;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> biases;
  std::optional<odometry::ImuState> prev;
  auto emit = [&](std::vector<odometry::VioOutput>&& outs) {
    for (auto& o : outs) {
      if (prev) {
        for (const auto& p : odometry::imuRatePoses(*prev, o.state, o.imu_from_previous,
                                                    earth.gravity_world(prev->T_world_imu.translation()))) {
          imuRate.stamps_s.push_back(p.t_s);
          imuRate.T_world_body.push_back(p.T_world_imu);
        }
      } else {
        imuRate.stamps_s.push_back(o.state.t_s);
        imuRate.T_world_body.push_back(o.state.T_world_imu);
      }
      states.stamps_s.push_back(o.state.t_s);
      states.T_world_body.push_back(o.state.T_world_imu);
      diag.push_back(o.diagnostics);
      biases.push_back({o.state.accel_bias, o.state.gyro_bias});
      prev = o.state;
    }
  };

  // Decoding and tracking run ahead on their own thread (tracked_image_stream.h).
  TrackedImageStream stream(in, camera, tracker, lineTracker.get(), first);
  Progress progress = ctx.progress("images", images.size() - first);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> trel;
  std::size_t undecodable = 0;
  for (std::size_t i = first; i < images.size(); ++i) {
    const double t = images[i].t_s;
    // LiDAR frames that ended before this image: the depth source.
    while (nextFrame < frames.size() && frames[nextFrame].t_start_s + frames[nextFrame].sweep_s <= t) {
      const auto& fr = frames[nextFrame];
      const double tEnd = fr.t_start_s + fr.sweep_s;
      if (fr.t_start_s >= start.state.t_s && feedImu(tEnd)) {
        const auto pts = in.lidarPoints(nextFrame);
        xyz.resize(pts.size());
        trel.resize(pts.size());
        for (std::size_t k = 0; k < pts.size(); ++k) {
          xyz[k] = Eigen::Vector3f(pts[k].x_m, pts[k].y_m, pts[k].z_m);
          trel[k] = pts[k].t_s;
        }
        vio.addLidarFrame(fr.t_start_s, tEnd, xyz, trel);
        if (nextFrame % 50 == 0 && nextFrame > 0) in.releaseLidarPoints(0, nextFrame);
      }
      ++nextFrame;
    }
    if (!feedImu(t)) break;  // the IMU ends before this image
    TrackedImage image = stream.take(i);
    if (!image.frame) {
      warnUntrackedImage(ctx, image, undecodable);
      continue;
    }
    emit(vio.addImage(i, *image.frame, lineTracker ? &image.lines : nullptr));
    progress.update(i - first + 1);
  }
  emit(vio.flush());
  progress.finish();

  // The outputs of LIO mode: trajectory.tum, frames.tum (here at the image times), georef.json; no
  // LiDAR features (diagnostics.json with no LiDAR frames, empty rail_points.bin and features.bin).
  const fs::path out = ctx.out();
  writeTumTrajectoryFile(out / "trajectory.tum", imuRate);
  writeTumTrajectoryFile(out / "frames.tum", states);
  writeGeorefJson(out / "georef.json", start);
  {
    RailPointsWriter rails(out / "rail_points.bin");
    rails.close();
    if (cfg.getBool("write_features")) {
      FeatureFileWriter features(out / "features.bin");
      features.close();
    }
    nlohmann::json cols = nlohmann::json::object();
    for (const char* k : {"accel_bias_m_s2", "degenerate", "edge_lines", "frame_index", "gyro_bias_rad_s", "iterations",
                          "line_matches", "line_residual_rms_m", "map_plane_voxels", "plane_matches",
                          "plane_residual_rms_m", "plane_voxels", "planes", "points", "position_information",
                          "rail_left_found", "rail_left_length_m", "rail_lines", "rail_right_found",
                          "rail_right_length_m", "rotation_information", "t_s", "time_deskew_ms", "time_features_ms",
                          "time_match_ms", "time_solve_ms", "time_total_ms", "weakest_direction_world"})
      cols[k] = nlohmann::json::array();
    writeJsonFile(out / "diagnostics.json", {{"frames", 0}, {"columns", cols}});
  }
  writeVioDiagnostics(out / "vio_diagnostics.json", diag, biases);

  std::vector<double> total, cpu;
  std::size_t weak = 0, withDepth = 0;
  for (const auto& x : diag) {
    total.push_back(x.time_total_ms);
    cpu.push_back(x.cpu_total_ms);
    weak += !x.visually_constrained;
    withDepth += x.features_lidar_depth > 0;
  }
  ctx.count("images", static_cast<double>(diag.size()));
  ctx.count("images_not_visually_constrained", static_cast<double>(weak));
  ctx.count("images_with_lidar_depth", static_cast<double>(withDepth));
  ctx.count("median_image_time_ms", medianOf(total));
  ctx.count("median_image_cpu_ms", medianOf(cpu));
  if (undecodable > 0) ctx.count("images_skipped", static_cast<double>(undecodable));
  if (weak > 0)
    ctx.warn(std::to_string(weak) + " images had fewer than 10 usable features (the IMU carried them; see vio_diagnostics.json)");
}

}  // namespace metroloc
