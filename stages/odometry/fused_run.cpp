// Fused mode of the odometry stage (the paper's MetroLoc column): LIO and VIO run side by side on
// the same recording, each with its own window; the IMU odometry (odometry/imu_centric_fuser.h)
// takes their relative-pose constraints between the states at the LiDAR frame ends, and its IMU
// prediction goes back to both (each as odometry.fused.feedback_scale_lio / _vio allows) as the
// prior of their next frame. The outputs are the LIO mode's files with the fused states
// (trajectory.tum at IMU rate, frames.tum at the LiDAR frame ends), diagnostics.json with the
// sensors that constrained each frame, vio_diagnostics.json, and lio_frames.tum (the LIO's own
// poses inside the run).
#include <chrono>
#include <cmath>
#include <deque>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "common/rig_imu_noise.h"
#include "formats/rig_pose.h"
#include "lio_output_writer.h"
#include "odometry/imu_centric_fuser.h"
#include "odometry/standstill_detector.h"
#include "odometry_run.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {

namespace {

using odometry::ImuCentricFuser;
using odometry::Matrix6d;

struct FusedStageConfig {
  odometry::FusedConfig fuser;
  bool feedback = true;
  double feedback_scale_lio = 0.1, feedback_scale_vio = 0.1;  // the prediction's information, scaled
  double vio_wait_s = 1.0;
  int lio_span_states = 1;
  int vio_restart_after = 10;  // consecutive gated VIO constraints before the VIO restarts (0: never)
  // Zero-motion constraints between consecutive states where the vehicle stood still (wheel
  // odometer and IMU, odometry/standstill_detector.h): sigmas of the relative pose.
  bool standstill = true;
  odometry::StandstillConfig standstill_detector;
  double standstill_sigma_m = 0.001, standstill_sigma_rad = 0.0001;
};

FusedStageConfig fusedConfigOf(const Config& c) {
  FusedStageConfig k;
  k.fuser.window_states = c.getInt("fused.window_states");
  k.fuser.max_iterations = c.getInt("fused.max_iterations");
  const std::string solver = c.getString("fused.solver");
  if (solver != "dense" && solver != "ceres") throw ConfigError("odometry.fused.solver: '" + solver + "' is not dense or ceres");
  k.fuser.dense_solver = solver == "dense";
  k.fuser.initial_trust_region = c.getDouble("fused.initial_trust_region");
  k.fuser.lio_relative_variance_share = c.getDouble("fused.lio_relative_variance_share");
  k.fuser.lio_sigma_floor_m = c.getDouble("fused.lio_sigma_floor_m");
  k.fuser.lio_sigma_floor_rad = c.getDouble("fused.lio_sigma_floor_rad");
  const std::string lioModel = c.getString("fused.lio_relative_model");
  if (lioModel != "share" && lioModel != "correlated")
    throw ConfigError("odometry.fused.lio_relative_model: '" + lioModel + "' is not share or correlated");
  k.fuser.lio_correlated_errors = lioModel == "correlated";
  k.fuser.vio_sigma_m = c.getDouble("fused.vio_sigma_m");
  k.fuser.vio_sigma_per_m = c.getDouble("fused.vio_sigma_per_m");
  k.fuser.vio_sigma_rad = c.getDouble("fused.vio_sigma_rad");
  k.fuser.prediction_velocity_sigma_m_s = c.getDouble("fused.prediction_velocity_sigma_m_s");
  k.fuser.vio_gate_chi2 = c.getDouble("fused.vio_gate_chi2");
  k.fuser.hold_gauge = c.getBool("fused.hold_gauge");
  k.feedback = c.getBool("fused.feedback");
  k.feedback_scale_lio = c.getDouble("fused.feedback_scale_lio");
  k.feedback_scale_vio = c.getDouble("fused.feedback_scale_vio");
  for (const auto& [v, key] : {std::pair{k.feedback_scale_lio, "feedback_scale_lio"}, std::pair{k.feedback_scale_vio, "feedback_scale_vio"}})
    if (!(v >= 0 && v <= 1)) throw ConfigError(std::string("odometry.fused.") + key + ": must be in [0, 1]");
  k.vio_wait_s = c.getDouble("fused.vio_wait_s");
  k.lio_span_states = c.getInt("fused.lio_span_states");
  k.vio_restart_after = c.getInt("fused.vio_restart_after");
  if (k.vio_restart_after < 0) throw ConfigError("odometry.fused.vio_restart_after: must be >= 0 (0: never)");
  k.standstill = c.getBool("fused.standstill");
  k.standstill_detector.wheel_speed_m_s = c.getDouble("fused.standstill_wheel_speed_m_s");
  k.standstill_detector.imu_variance_ratio = c.getDouble("fused.standstill_imu_variance_ratio");
  k.standstill_sigma_m = c.getDouble("fused.standstill_sigma_m");
  k.standstill_sigma_rad = c.getDouble("fused.standstill_sigma_rad");
  k.fuser.standstill_velocity_sigma_m_s = c.getDouble("fused.standstill_velocity_sigma_m_s");
  auto positive = [](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(std::string("odometry.fused.") + key + ": must be > 0");
  };
  positive(k.fuser.window_states - 1, "window_states (at least 2)");
  positive(k.fuser.max_iterations, "max_iterations");
  positive(k.fuser.initial_trust_region, "initial_trust_region");
  positive(k.fuser.lio_relative_variance_share, "lio_relative_variance_share");
  positive(k.fuser.lio_sigma_floor_m, "lio_sigma_floor_m");
  positive(k.fuser.lio_sigma_floor_rad, "lio_sigma_floor_rad");
  positive(k.fuser.vio_sigma_m, "vio_sigma_m");
  positive(k.fuser.vio_sigma_rad, "vio_sigma_rad");
  positive(k.fuser.prediction_velocity_sigma_m_s, "prediction_velocity_sigma_m_s");
  positive(k.vio_wait_s, "vio_wait_s");
  positive(k.lio_span_states, "lio_span_states");
  positive(k.standstill_detector.wheel_speed_m_s, "standstill_wheel_speed_m_s");
  positive(k.standstill_detector.imu_variance_ratio, "standstill_imu_variance_ratio");
  positive(k.standstill_sigma_m, "standstill_sigma_m");
  positive(k.standstill_sigma_rad, "standstill_sigma_rad");
  positive(k.fuser.standstill_velocity_sigma_m_s, "standstill_velocity_sigma_m_s");
  if (k.fuser.vio_sigma_per_m < 0) throw ConfigError("odometry.fused.vio_sigma_per_m: must be >= 0");
  if (!(k.fuser.vio_gate_chi2 >= 0)) throw ConfigError("odometry.fused.vio_gate_chi2: must be >= 0 (0: no gate)");
  return k;
}

struct VioPose {
  double t_s;
  Eigen::Isometry3d T_world_imu;
  bool visual;  // visually constrained
};

// The VIO's pose at t_s between two of its final states, both visually constrained; nullopt if none.
std::optional<Eigen::Isometry3d> vioPoseAt(const std::deque<VioPose>& poses, double t_s) {
  for (std::size_t k = 1; k < poses.size(); ++k) {
    const VioPose& a = poses[k - 1];
    const VioPose& b = poses[k];
    if (b.t_s < t_s) continue;
    if (a.t_s > t_s || !a.visual || !b.visual) return std::nullopt;
    const double s = b.t_s > a.t_s ? (t_s - a.t_s) / (b.t_s - a.t_s) : 0.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::Quaterniond(a.T_world_imu.linear()).slerp(s, Eigen::Quaterniond(b.T_world_imu.linear())).toRotationMatrix();
    T.translation() = a.T_world_imu.translation() + s * (b.T_world_imu.translation() - a.T_world_imu.translation());
    return T;
  }
  return std::nullopt;
}

std::string sensorsName(std::uint8_t bits) {
  std::string s = "imu";
  if (bits & odometry::kSensorLio) s += "+lio";
  if (bits & odometry::kSensorVio) s += "+vio";
  return s;
}

// Stretches of consecutive frames (times) whose sensor bits lack `bit`: [first, last] times.
nlohmann::json gapsWithout(const std::vector<double>& t, const std::vector<std::uint8_t>& bits, std::uint8_t bit) {
  nlohmann::json gaps = nlohmann::json::array();
  for (std::size_t i = 1; i < t.size(); ++i) {  // the first frame is the start (no constraint ends there)
    if (bits[i] & bit) continue;
    std::size_t j = i;
    while (j + 1 < t.size() && !(bits[j + 1] & bit)) ++j;
    gaps.push_back({t[i], t[j]});
    i = j;
  }
  return gaps;
}

// A pose prior for an estimator from the fuser's prediction: the predicted motion from the newest
// fused state, applied to the estimator's own pose at that state's time (each estimator keeps its
// own world frame; they drift apart), with the prediction's covariance.
odometry::LidarPoseConstraint priorFrom(const odometry::ImuPrediction& p, const Eigen::Isometry3d& T_fused_ref,
                                        const Eigen::Isometry3d& T_estimator_ref, double scale) {
  const Eigen::Isometry3d D = T_estimator_ref * T_fused_ref.inverse();
  odometry::LidarPoseConstraint c;
  c.T_world_imu = D * p.state.T_world_imu;
  Matrix6d R = Matrix6d::Zero();
  R.topLeftCorner<3, 3>() = D.linear();
  R.bottomRightCorner<3, 3>() = D.linear();
  const Matrix6d cov = R * p.covariance * R.transpose() + 1e-10 * Matrix6d::Identity();
  c.information = cov.ldlt().solve(Matrix6d::Identity());
  c.information = (0.5 * scale) * (c.information + c.information.transpose()).eval();
  return c;
}

}  // namespace

void runFusedOdometry(StageContext& ctx) {
  keepImageBuffersOnHeap();
  const fs::path ingestDir = ctx.runDir() / "ingest";
  const Rig rig = readRigFile(ingestDir / "rig.yaml");
  const IngestReader in(ingestDir);
  const Config& cfg = ctx.stageConfig();
  const odometry::LioConfig lioCfg = lioConfigOf(cfg, rig);
  const odometry::VioConfig vioCfg = vioConfigOf(cfg);
  const vision::PointTrackerConfig trackCfg = trackerConfigOf(cfg);
  const FusedStageConfig fusedCfg = fusedConfigOf(cfg);
  if (!rig.camera) throw InputError((ingestDir / "rig.yaml").string() + ": camera: missing (odometry.mode fused needs a camera)");
  const auto frames = in.lidarFrames();
  const auto images = in.cameraImages();
  const auto imuAll = in.imu();
  if (frames.empty()) throw InputError((ingestDir / "lidar_index.bin").string() + ": no LiDAR frames");
  if (imuAll.size() < 2) throw InputError((ingestDir / "imu.bin").string() + ": fewer than two IMU samples");
  if (images.empty()) ctx.warn((ingestDir / "camera_index.bin").string() + ": no camera images: the VIO constrains nothing");
  // Standstill: the wheel speeds, in time order (the IMU readings are taken per interval).
  std::vector<odometry::WheelSample> wheel;
  if (fusedCfg.standstill) {
    if (in.hasWheel()) {
      for (const auto& w : in.wheel()) wheel.push_back({w.t_s, w.speed_m_s});
    } else {
      ctx.warn((ingestDir / "wheel.bin").string() + ": no wheel speeds: no standstill constraints (odometry.fused.standstill)");
    }
  }

  std::size_t first = 0;
  while (first < frames.size() && frames[first].t_start_s < imuAll.front().t_s) ++first;
  if (first >= frames.size()) throw InputError((ingestDir / "lidar_index.bin").string() + ": no LiDAR frame after the first IMU sample");
  const auto frameEnd = [&](std::size_t i) { return frames[i].t_start_s + frames[i].sweep_s; };
  const odometry::StartAlignment start = alignRunStart(ctx, in, rig, frameEnd(first));
  const imu::EarthModel earth(start.lat_deg, start.lon_deg, start.h_m, start.georeferenced, true);
  const imu::ImuNoise noise = imuNoiseOf(rig);

  odometry::LioEstimator lio(lioCfg, noise, earth, isometryOf(rig.lidar.T_imu_lidar));
  lio.initialize(start.state, start.sigmas);
  const vision::PinholeCamera camera = pinholeOf(*rig.camera);
  odometry::VioEstimator vio(vioCfg, noise, earth, camera, isometryOf(rig.camera->T_imu_camera),
                             isometryOf(rig.lidar.T_imu_lidar));
  vision::PointTracker tracker(trackCfg, camera);
  const std::optional<vision::LineTrackerConfig> lineCfg = lineTrackerConfigOf(cfg);
  std::unique_ptr<vision::LineTracker> lineTracker;
  if (lineCfg) lineTracker = std::make_unique<vision::LineTracker>(*lineCfg, camera);
  cv::setNumThreads(ctx.threads());
  // The VIO starts at the first image after the start (the vehicle is at rest there).
  std::size_t nextImage = 0;
  while (nextImage < images.size() && images[nextImage].t_s < start.state.t_s) ++nextImage;
  const bool vioActive = nextImage < images.size();
  if (vioActive) {
    odometry::ImuState s = start.state;
    s.t_s = images[nextImage].t_s;
    vio.initialize(s, start.sigmas);
  }
  ImuCentricFuser fuser(fusedCfg.fuser, noise, earth);
  const odometry::StandstillDetector standstill(fusedCfg.standstill_detector, noise);
  fuser.initialize(start.state, start.sigmas);
  LioOutputWriter writer(ctx.out(), cfg.getBool("write_features"), earth);

  // LIO outputs not yet fused (their fused state replaces theirs when it leaves the fuser's window).
  std::deque<odometry::LioOutput> lioPending;   // given to the fuser, waiting for its final state
  std::deque<odometry::LioOutput> lioUnfused;   // not yet given to the fuser
  std::deque<VioPose> vioPoses;
  std::vector<odometry::VioDiagnostics> vioDiag;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> vioBiases;
  std::optional<odometry::LioOutput> prevLio;  // the LIO output of the fuser's newest state (no features)
  std::deque<std::pair<odometry::ImuState, odometry::LidarPoseConstraint>> lioFused;  // the last ones given
  std::vector<double> fusedT, fusedSolveMs, predictMs;
  std::vector<std::uint8_t> fusedBits;
  nlohmann::json sensorsCol = nlohmann::json::array(), solveCol = nlohmann::json::array();
  nlohmann::json vioChi2Col = nlohmann::json::array(), standstillCol = nlohmann::json::array();
  std::size_t vioRejected = 0;
  double streamTime = start.state.t_s;
  int vioRejectedInARow = 0;           // fused states in a row whose VIO constraint the gate dropped
  std::vector<double> vioRestarts;     // times the VIO was restarted from the fused state

  auto writeFused = [&](std::vector<odometry::FusedOutput>&& outs) {
    for (auto& f : outs) {
      while (!lioPending.empty() && lioPending.front().state.t_s < f.state.t_s - 1e-6) lioPending.pop_front();
      if (lioPending.empty() || std::abs(lioPending.front().state.t_s - f.state.t_s) > 1e-6) continue;
      odometry::LioOutput o = std::move(lioPending.front());
      lioPending.pop_front();
      o.state = f.state;
      o.imu_from_previous = std::move(f.imu_from_previous);
      const bool frame = isLidarFrame(o);
      const std::size_t fi = o.diagnostics.frame_index;
      writer.add(std::move(o), fi < frames.size() ? frames[fi].t_start_s : 0.0);
      if (!frame) continue;
      fusedT.push_back(f.state.t_s);
      fusedBits.push_back(f.diagnostics.sensors);
      fusedSolveMs.push_back(f.diagnostics.time_solve_ms + f.diagnostics.time_marginalize_ms);
      sensorsCol.push_back(sensorsName(f.diagnostics.sensors));
      solveCol.push_back(f.diagnostics.time_solve_ms + f.diagnostics.time_marginalize_ms);
      vioChi2Col.push_back(f.diagnostics.vio_chi2);
      standstillCol.push_back((f.diagnostics.sensors & odometry::kSensorStandstill) != 0);
      vioRejected += f.diagnostics.vio_rejected;
    }
  };

  // Gives the fuser the LIO states whose VIO constraint is known (or will not come).
  auto fuseReady = [&](bool end) {
    while (!lioUnfused.empty()) {
      odometry::LioOutput& o = lioUnfused.front();
      const double t = o.state.t_s;
      const bool vioCovered = !vioPoses.empty() && vioPoses.back().t_s >= t;
      if (!end && !vioCovered && streamTime < t + fusedCfg.vio_wait_s) break;
      if (!prevLio) {  // the start: the fuser's first state
        prevLio = odometry::LioOutput{};
        prevLio->state = o.state, prevLio->lidar = o.lidar;
        lioFused.emplace_back(o.state, o.lidar);
        lioPending.push_back(std::move(o));
        lioUnfused.pop_front();
        continue;
      }
      std::vector<odometry::RelativePoseConstraint> cs;
      const double t0 = prevLio->state.t_s;
      // The LIO's motion from each of its last `lio_span_states` states (registered to the same map).
      for (const auto& [s, lidar] : lioFused)
        if (lidar.information.squaredNorm() > 0 && o.lidar.information.squaredNorm() > 0)
          cs.push_back(odometry::relativeFromAbsolute(odometry::kSensorLio, s.t_s, s.T_world_imu, lidar.information, t,
                                                      o.state.T_world_imu, o.lidar.information,
                                                      fusedCfg.fuser.lio_relative_variance_share,
                                                      fusedCfg.fuser.lio_sigma_floor_m,
                                                      fusedCfg.fuser.lio_sigma_floor_rad,
                                                      fusedCfg.fuser.lio_correlated_errors));
      const auto va = vioPoseAt(vioPoses, t0), vb = vioPoseAt(vioPoses, t);
      if (va && vb) {
        const double dist = (vb->translation() - va->translation()).norm();
        cs.push_back(odometry::relativeWithSigmas(odometry::kSensorVio, t0, *va, t, *vb,
                                                  fusedCfg.fuser.vio_sigma_m + fusedCfg.fuser.vio_sigma_per_m * dist,
                                                  fusedCfg.fuser.vio_sigma_rad));
      }
      // The interval's IMU readings, with a margin (the detector takes exactly [t0, t]).
      std::vector<imu::ImuMeasurement> imuOfInterval;
      if (!wheel.empty())
        for (const auto& s : in.imuBetween(t0 - 0.01, t + 0.01)) imuOfInterval.push_back(measurementOf(s));
      const bool still = !wheel.empty() && standstill.stillOver(wheel, imuOfInterval, t0, t);
      if (still)
        cs.push_back(odometry::relativeWithSigmas(odometry::kSensorStandstill, t0, Eigen::Isometry3d::Identity(), t,
                                                  Eigen::Isometry3d::Identity(), fusedCfg.standstill_sigma_m,
                                                  fusedCfg.standstill_sigma_rad));
      prevLio->state = o.state, prevLio->lidar = o.lidar;
      lioFused.emplace_back(o.state, o.lidar);
      while (static_cast<int>(lioFused.size()) > fusedCfg.lio_span_states) lioFused.pop_front();
      lioPending.push_back(std::move(o));
      lioUnfused.pop_front();
      writeFused(fuser.addState(t, cs, still));
      const odometry::FusedDiagnostics nd = fuser.newestDiagnostics();
      if (nd.vio_rejected > 0)
        ++vioRejectedInARow;
      else if (nd.sensors & odometry::kSensorVio)
        vioRejectedInARow = 0;
      while (vioPoses.size() > 2 && vioPoses[1].t_s < t) vioPoses.pop_front();
    }
  };

  auto timedPrediction = [&](double t) {
    const auto t0 = std::chrono::steady_clock::now();
    odometry::ImuPrediction p = fuser.predict(t);
    predictMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    return p;
  };

  // The LIO's own poses inside the fused run, at its LiDAR frames (lio_frames.tum): without the
  // LIO's feedback (feedback_scale_lio 0) the LIO alone's frames.tum, bit for bit.
  PoseTrajectory lioFrames;
  auto keepLioPose = [&](const odometry::LioOutput& o) {
    if (!isLidarFrame(o)) return;
    lioFrames.stamps_s.push_back(o.state.t_s);
    lioFrames.T_world_body.push_back(o.state.T_world_imu);
  };

  std::size_t nextImu = 0;
  while (nextImu < imuAll.size() && imuAll[nextImu].t_s < start.state.t_s - 0.05) ++nextImu;
  auto feedImu = [&](double t) {
    while (nextImu < imuAll.size() && imuAll[nextImu].t_s <= t + 0.02) {
      const imu::ImuMeasurement m = measurementOf(imuAll[nextImu++]);
      lio.addImu(m);
      if (vioActive) vio.addImu(m);
      fuser.addImu(m);
    }
    return nextImu > 0 && imuAll[nextImu - 1].t_s >= t;
  };

  // Decoding and tracking run ahead on their own thread (tracked_image_stream.h), beside the LIO,
  // the VIO window and the fuser here.
  TrackedImageStream stream(in, camera, tracker, lineTracker.get(), nextImage);
  Progress progress = ctx.progress("frames", frames.size() - first);
  std::vector<Eigen::Vector3f> xyz;
  std::vector<float> trel;
  std::size_t undecodable = 0, lost = 0;
  std::size_t i = first;
  while (i < frames.size()) {
    const double tFrame = frameEnd(i);
    if (i > first && tFrame <= frameEnd(i - 1)) {
      ++i;
      continue;
    }
    if (nextImage < images.size() && images[nextImage].t_s < tFrame) {  // the image comes first
      const double t = images[nextImage].t_s;
      if (!feedImu(t)) break;
      if (fusedCfg.feedback && fusedCfg.feedback_scale_vio > 0 && prevLio) {
        const auto anchor = vioPoseAt(vioPoses, fuser.newest().t_s);
        if (anchor)
          vio.setPosePrior(priorFrom(timedPrediction(t), fuser.newest().T_world_imu, *anchor, fusedCfg.feedback_scale_vio));
      }
      // A VIO the gate has outvoted for vio_restart_after states in a row has left the track and
      // does not find it again by itself (exp3 seed 112: lost from 400 s to the end): it starts
      // again from the fused state, predicted to this image, with the start's sigmas.
      if (fusedCfg.vio_restart_after > 0 && vioRejectedInARow >= fusedCfg.vio_restart_after && prevLio) {
        for (auto& v : vio.flush()) {  // its last states are not trusted: no constraints from them
          vioPoses.push_back({v.state.t_s, v.state.T_world_imu, false});
          vioDiag.push_back(v.diagnostics);
          vioBiases.push_back({v.state.accel_bias, v.state.gyro_bias});
        }
        // No VIO constraint across the restart: its two sides are in different frames.
        vioPoses.push_back({std::nexttoward(t, -INFINITY), Eigen::Isometry3d::Identity(), false});
        odometry::ImuState s = fuser.predict(t).state;
        s.t_s = t;
        vio.initialize(s, start.sigmas);
        vioRestarts.push_back(t);
        vioRejectedInARow = 0;
      }
      TrackedImage image = stream.take(nextImage);
      ++nextImage;
      if (!image.frame) {
        warnUntrackedImage(ctx, image, undecodable);
        continue;
      }
      for (auto& v : vio.addImage(nextImage - 1, *image.frame, lineTracker ? &image.lines : nullptr)) {
        vioPoses.push_back({v.state.t_s, v.state.T_world_imu, v.diagnostics.visually_constrained});
        vioDiag.push_back(v.diagnostics);
        vioBiases.push_back({v.state.accel_bias, v.state.gyro_bias});
      }
      streamTime = t;
      fuseReady(false);
      continue;
    }
    if (!feedImu(tFrame)) break;
    const auto pts = in.lidarPoints(i);
    xyz.resize(pts.size());
    trel.resize(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      xyz[k] = Eigen::Vector3f(pts[k].x_m, pts[k].y_m, pts[k].z_m);
      trel[k] = pts[k].t_s;
    }
    if (vioActive && i > first) vio.addLidarFrame(frames[i].t_start_s, tFrame, xyz, trel);
    if (fusedCfg.feedback && fusedCfg.feedback_scale_lio > 0 && prevLio && i > first)
      lio.setPosePrior(priorFrom(timedPrediction(tFrame), fuser.newest().T_world_imu, prevLio->state.T_world_imu,
                                 fusedCfg.feedback_scale_lio));
    for (auto& o : lio.addFrame(i, frames[i].t_start_s, tFrame, xyz, trel)) {
      keepLioPose(o);
      lioUnfused.push_back(std::move(o));
    }
    if (i % 50 == 0 && i > first + 1) in.releaseLidarPoints(first, i - 1);
    const auto& d = lio.latestDiagnostics();
    if (i > first + 20 && d.plane_matches + d.line_matches == 0) ++lost;
    streamTime = tFrame;
    fuseReady(false);
    progress.update(i - first + 1);
    ++i;
  }
  for (auto& o : lio.flush()) {
    keepLioPose(o);
    lioUnfused.push_back(std::move(o));
  }
  for (auto& v : vio.flush()) {
    vioPoses.push_back({v.state.t_s, v.state.T_world_imu, v.diagnostics.visually_constrained});
    vioDiag.push_back(v.diagnostics);
    vioBiases.push_back({v.state.accel_bias, v.state.gyro_bias});
  }
  fuseReady(true);
  writeFused(fuser.flush());
  progress.finish();

  // Which sensors constrained each frame, and the stretches one of them did not.
  writer.addColumn("fused_sensors", sensorsCol);
  writer.addColumn("fused_time_ms", solveCol);
  writer.addColumn("fused_vio_chi2", vioChi2Col);
  writer.addColumn("fused_standstill", standstillCol);
  const nlohmann::json vioGaps = gapsWithout(fusedT, fusedBits, odometry::kSensorVio);
  const nlohmann::json lioGaps = gapsWithout(fusedT, fusedBits, odometry::kSensorLio);
  writer.addField("fused_gaps", {{"vio", vioGaps}, {"lio", lioGaps}});
  writer.addField("vio_restarts", vioRestarts);
  writer.finish(start);
  if (!lioFrames.stamps_s.empty()) writeTumTrajectoryFile(ctx.out() / "lio_frames.tum", lioFrames);
  writeVioDiagnostics(ctx.out() / "vio_diagnostics.json", vioDiag, vioBiases);

  std::size_t withLio = 0, withVio = 0, imuOnly = 0, still = 0;
  for (auto b : fusedBits) {
    withLio += (b & odometry::kSensorLio) != 0;
    withVio += (b & odometry::kSensorVio) != 0;
    still += (b & odometry::kSensorStandstill) != 0;
    imuOnly += (b & (odometry::kSensorLio | odometry::kSensorVio)) == 0;
  }
  ctx.count("frames", static_cast<double>(fusedBits.size()));
  ctx.count("frames_lio_constrained", static_cast<double>(withLio));
  ctx.count("frames_vio_constrained", static_cast<double>(withVio));
  ctx.count("frames_imu_only", static_cast<double>(imuOnly));
  ctx.count("frames_standstill", static_cast<double>(still));
  ctx.count("vio_constraints_rejected", static_cast<double>(vioRejected));
  ctx.count("vio_restarts", static_cast<double>(vioRestarts.size()));
  for (const double tr : vioRestarts)
    ctx.warn("VIO restarted at t = " + std::to_string(tr) + " s from the fused state: the LIO and the IMU had outvoted it for " +
             std::to_string(fusedCfg.vio_restart_after) + " states in a row (diagnostics.json vio_restarts)");
  ctx.count("frames_without_matches", static_cast<double>(lost));
  ctx.count("images", static_cast<double>(vioDiag.size()));
  ctx.count("median_fused_update_ms", medianOf(fusedSolveMs));
  ctx.count("median_imu_prediction_ms", medianOf(predictMs));
  if (undecodable > 0) ctx.count("images_skipped", static_cast<double>(undecodable));
  for (const auto& g : vioGaps) {
    const double a = g[0].get<double>(), b = g[1].get<double>();
    if (b - a >= 1.0)
      ctx.warn("no VIO constraint from t = " + std::to_string(a) + " to " + std::to_string(b) + " s (" +
               std::to_string(b - a) + " s): LIO and the IMU carried it (diagnostics.json fused_gaps)");
  }
  for (const auto& g : lioGaps) {
    const double a = g[0].get<double>(), b = g[1].get<double>();
    if (b - a >= 1.0)
      ctx.warn("no LIO constraint from t = " + std::to_string(a) + " to " + std::to_string(b) + " s: VIO and the IMU carried it");
  }
}

}  // namespace metroloc
