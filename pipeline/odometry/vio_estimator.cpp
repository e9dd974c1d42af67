#include "odometry/vio_estimator.h"
#include "vision/step_clock.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <deque>
#include <limits>
#include <optional>
#include <unordered_map>

#include <Eigen/Eigenvalues>

#include "imu/imu_factor.h"  // makePoseManifold
#include "imu/imu_preintegrator.h"
#include "imu/imu_propagator.h"
#include "lidar/deskew.h"
#include "odometry/imu_slice.h"
#include "odometry/line_landmark.h"
#include "odometry/odometry_costs.h"
#include "odometry/state_blocks.h"
#include "odometry/state_prior.h"
#include "odometry/vio_costs.h"
#include "odometry/window_prior.h"

namespace metroloc::odometry {

namespace {

using Clock = vision::StepClock;
using vision::msSince;
using vision::threadCpuMs;
constexpr std::size_t kNoImage = std::numeric_limits<std::size_t>::max();
constexpr int kMinFeaturesConstrained = 10;

struct VFrame : StateBlocks {
  std::size_t index = kNoImage;
  std::unique_ptr<imu::ImuPreintegrator> pre;  // from the previous frame to this one
  Eigen::Vector3d g_world = Eigen::Vector3d(0, 0, -9.80665);
  std::vector<imu::ImuMeasurement> imu;        // Earth rate removed, from the previous frame
  VioDiagnostics diag;
};

struct Observation {
  VFrame* frame;
  Eigen::Vector2d xy;
  double lidar_depth_m;  // NaN: none
};

struct Feature {
  std::vector<Observation> obs;  // obs[0] is the anchor
  double inverse_depth = 0.0;
  bool initialised = false;
  bool lidar = false;  // anchored with a LiDAR depth (and its prior)
  double lidar_inverse_depth = 0.0, lidar_sqrt_information = 0.0;
};

struct SegmentObservation {
  VFrame* frame;
  Eigen::Vector2d start_xy, end_xy;  // undistorted normalised endpoints
};

struct LineLandmark {
  std::vector<SegmentObservation> obs;  // obs[0] is the anchor
  double line[kLineParameters] = {0, 0, 0, 1, 0};  // in the anchor's camera frame (line_landmark.h)
  bool initialised = false;
  bool lidar = false;  // anchored with LiDAR depths along the segment (and a prior on them)
  Eigen::Vector2d lidar_inverse_depth = Eigen::Vector2d::Zero(), lidar_sqrt_information = Eigen::Vector2d::Zero();
};

}  // namespace

struct VioEstimator::Impl {
  VioConfig config;
  imu::ImuNoise noise;
  imu::EarthModel earth;
  vision::PinholeCamera camera;
  Eigen::Isometry3d T_imu_camera, T_imu_lidar;
  std::vector<imu::ImuMeasurement> imu;  // raw, from the oldest window state on
  std::deque<std::unique_ptr<VFrame>> window;
  MarginalPrior prior;
  std::unordered_map<std::uint64_t, Feature> features;
  std::unordered_map<std::uint64_t, LineLandmark> lines;
  vision::LidarDepthImage depthImage;
  bool depthImageCurrent = false;  // depthImage holds the LiDAR points of the newest image
  std::vector<Eigen::Vector3f> lidarWorld;  // the latest de-skewed LiDAR frame, world frame
  double lidarTime = -std::numeric_limits<double>::infinity();
  // Time spent de-skewing LiDAR frames since the last image: counted in the next image's times.
  double pendingLidarMs = 0.0, pendingLidarCpuMs = 0.0;
  VioDiagnostics lastDiag;
  std::optional<LidarPoseConstraint> posePrior;  // for the next image (fused mode)

  Impl(const VioConfig& c, const imu::ImuNoise& n, const imu::EarthModel& e, const vision::PinholeCamera& cam,
       const Eigen::Isometry3d& Tc, const Eigen::Isometry3d& Tl)
      : config(c), noise(n), earth(e), camera(cam), T_imu_camera(Tc), T_imu_lidar(Tl), depthImage(c.depth, cam) {}

  double sqrtInfoReprojection() const { return camera.fx / config.pixel_sigma_px; }

  // IMU propagation from a window state over raw measurements up to t1 (Earth rate removed).
  std::vector<imu::ImuMeasurement> propagate(const VFrame& from, double t1, std::unique_ptr<imu::ImuPropagator>& prop,
                                             Eigen::Vector3d& g) const {
    const ImuState s = from.state();
    std::vector<imu::ImuMeasurement> slice = imuSlice(imu, from.t_s, t1);
    removeEarthRate(slice, earth, s.T_world_imu.linear(), s.v_world);
    g = earth.gravity_world(s.T_world_imu.translation());
    imu::NavState nav;
    nav.t_s = from.t_s;
    nav.R_world_imu = s.T_world_imu.linear();
    nav.p_world_imu = s.T_world_imu.translation();
    nav.v_world = s.v_world;
    prop = std::make_unique<imu::ImuPropagator>(nav, s.accel_bias, s.gyro_bias, g);
    for (const auto& m : slice) prop->integrate(m);
    return slice;
  }

  // Depth of the newest frame's tracked points from the latest LiDAR frame.
  std::vector<double> associateDepth(const VFrame& f, const vision::TrackedFrame& tf) {
    std::vector<double> depth(tf.points.size(), std::numeric_limits<double>::quiet_NaN());
    depthImageCurrent = false;
    if (!config.use_lidar_depth || lidarWorld.empty() || f.t_s - lidarTime > config.lidar_max_age_s) return depth;
    depthImageCurrent = true;
    const Eigen::Isometry3f T_camera_world = (f.T() * T_imu_camera).inverse().cast<float>();
    thread_local std::vector<Eigen::Vector3f> pc;
    pc.resize(lidarWorld.size());
    for (std::size_t i = 0; i < lidarWorld.size(); ++i) pc[i] = T_camera_world * lidarWorld[i];
    depthImage.setPoints(pc);
    for (std::size_t i = 0; i < tf.points.size(); ++i) {
      const vision::PointDepth d = depthImage.depthAt(tf.points[i].uv_px, tf.points[i].xy_normalised);
      if (d.valid()) depth[i] = d.depth_m;
    }
    return depth;
  }

  // Inverse depth of a feature without LiDAR depth from its anchor and newest views; false when
  // they are too close in angle.
  bool triangulate(Feature& ft) const {
    const Observation& a = ft.obs.front();
    const Observation& b = ft.obs.back();
    const Eigen::Isometry3d Ta = a.frame->T() * T_imu_camera, Tb = b.frame->T() * T_imu_camera;
    const Eigen::Vector3d ra = Ta.linear() * Eigen::Vector3d(a.xy.x(), a.xy.y(), 1.0);
    const Eigen::Vector3d rb = Tb.linear() * Eigen::Vector3d(b.xy.x(), b.xy.y(), 1.0);
    const double angle = std::acos(std::clamp(ra.normalized().dot(rb.normalized()), -1.0, 1.0));
    if (angle < config.min_triangulation_deg * M_PI / 180.0) return false;
    // Closest points of the two rays: ca + s ra ~ cb + t rb; s is the anchor's camera z.
    const Eigen::Vector3d d = Tb.translation() - Ta.translation();
    Eigen::Matrix2d A;
    A << ra.dot(ra), -ra.dot(rb), ra.dot(rb), -rb.dot(rb);
    const Eigen::Vector2d st = A.colPivHouseholderQr().solve(Eigen::Vector2d(ra.dot(d), rb.dot(d)));
    if (!(st[0] > config.min_depth_m) || st[0] > config.max_depth_m || !(st[1] > 0)) return false;
    ft.inverse_depth = 1.0 / st[0];
    return true;
  }

  bool usable(Feature& ft) {
    if (ft.obs.size() < 2) return false;
    if (!ft.initialised) {
      if (ft.lidar) {
        ft.inverse_depth = ft.lidar_inverse_depth;
        ft.initialised = true;
      } else {
        ft.initialised = triangulate(ft);
      }
    }
    return ft.initialised;
  }

  // The line of a feature from its anchor and newest views, when their viewing planes are far
  // enough apart in angle and the anchor's endpoints lie in front of it within the depth range.
  bool triangulate(LineLandmark& lf) const {
    const SegmentObservation& a = lf.obs.front();
    const SegmentObservation& b = lf.obs.back();
    const Eigen::Isometry3d T_a_b = (a.frame->T() * T_imu_camera).inverse() * (b.frame->T() * T_imu_camera);
    Eigen::Vector3d n, d;
    const double angle =
        triangulateLine(a.start_xy, a.end_xy, b.start_xy, b.end_xy, T_a_b.linear(), T_a_b.translation(), n, d);
    if (angle < config.line_min_triangulation_deg * M_PI / 180.0) return false;
    lineOfPluecker(n, d, lf.line);
    return inDepthRange(lf);
  }

  bool inDepthRange(const LineLandmark& lf) const {
    Eigen::Vector3d n, d;
    plueckerOfLine(lf.line, n, d);
    const SegmentObservation& a = lf.obs.front();
    for (const Eigen::Vector2d& xy : {a.start_xy, a.end_xy}) {
      const double z = depthOnLine(n, d, xy);
      if (!(z > config.min_depth_m) || z > config.max_depth_m) return false;
    }
    return true;
  }

  // A line from the LiDAR depths at `line_depth_samples` points along a segment of the newest
  // image: the 3-D points fitted by a line (rms at most line_depth_max_rms_m, the depths spread
  // over half the segment at least), moved into the segment's viewing plane. False without.
  bool lineFromDepth(const vision::TrackedLine& l, LineLandmark& lf) const {
    const int n = config.line_depth_samples;
    std::vector<Eigen::Vector3d> pts;
    double tMin = 1.0, tMax = 0.0;
    for (int k = 0; k < n; ++k) {
      const double t = (k + 0.5) / n;
      const Eigen::Vector2d uv = l.start_px + t * (l.end_px - l.start_px);
      const Eigen::Vector2d xy = l.start_normalised + t * (l.end_normalised - l.start_normalised);
      const vision::PointDepth d = depthImage.depthAt(uv, xy);
      if (!d.valid()) continue;
      pts.push_back(d.depth_m * Eigen::Vector3d(xy.x(), xy.y(), 1.0));
      tMin = std::min(tMin, t), tMax = std::max(tMax, t);
    }
    if (pts.size() < 3 || tMax - tMin < 0.5) return false;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : pts) c += p;
    c /= static_cast<double>(pts.size());
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) S += (p - c) * (p - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S / static_cast<double>(pts.size()));
    if (std::sqrt(std::max(0.0, es.eigenvalues()[0] + es.eigenvalues()[1])) > config.line_depth_max_rms_m) return false;
    const Eigen::Vector3d plane = Eigen::Vector3d(l.start_normalised.x(), l.start_normalised.y(), 1.0)
                                      .cross(Eigen::Vector3d(l.end_normalised.x(), l.end_normalised.y(), 1.0))
                                      .normalized();
    const Eigen::Vector3d cp = c - c.dot(plane) * plane;
    const Eigen::Vector3d dir = (es.eigenvectors().col(2) - es.eigenvectors().col(2).dot(plane) * plane).normalized();
    LineLandmark out;
    out.obs.push_back({nullptr, l.start_normalised, l.end_normalised});
    lineOfPluecker(cp.cross(dir), dir, out.line);
    if (!inDepthRange(out)) return false;
    Eigen::Vector3d nn, dd;
    plueckerOfLine(out.line, nn, dd);
    std::copy(out.line, out.line + kLineParameters, lf.line);
    const Eigen::Vector2d z(depthOnLine(nn, dd, l.start_normalised), depthOnLine(nn, dd, l.end_normalised));
    for (int i = 0; i < 2; ++i) {
      const double sigma = config.lidar_depth_sigma_m + config.lidar_depth_sigma_rel * z[i];
      lf.lidar_inverse_depth[i] = 1.0 / z[i];
      lf.lidar_sqrt_information[i] = z[i] * z[i] / sigma;
    }
    return true;
  }

  ceres::CostFunction* lineDepthPrior(const LineLandmark& lf) const {
    return makeLineDepthPriorCost(lf.obs[0].start_xy, lf.obs[0].end_xy, lf.lidar_inverse_depth,
                                  lf.lidar_sqrt_information);
  }

  bool usable(LineLandmark& lf) {
    if (lf.obs.size() < 2) return false;
    if (!lf.initialised) lf.initialised = triangulate(lf);
    return lf.initialised;
  }

  // The line factor of observation k (0: the anchor's own, over the line alone).
  ceres::CostFunction* lineCost(const LineLandmark& lf, std::size_t k) const {
    const SegmentObservation& o = lf.obs[k];
    return k == 0 ? makeAnchorLineCost(o.start_xy, o.end_xy, sqrtInfoReprojection())
                  : makeLineReprojectionCost(o.start_xy, o.end_xy, T_imu_camera, sqrtInfoReprojection());
  }

  std::vector<double*> lineBlocks(LineLandmark& lf, std::size_t k) const {
    if (k == 0) return {lf.line};
    return {lf.obs[0].frame->pose, lf.obs[k].frame->pose, lf.line};
  }

  ceres::CostFunction* reprojection(const Feature& ft, std::size_t k) const {
    return makeReprojectionCost(ft.obs[0].xy, ft.obs[k].xy, T_imu_camera, sqrtInfoReprojection());
  }

  static ceres::Solver::Options solverOptions(int iterations) {
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    options.max_num_iterations = iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    return options;
  }

  void solve(VFrame& newest) {
    ceres::Problem problem;
    // The landmarks are added first and Ceres's own Schur ordering is used: it takes an
    // independent set in the order the blocks were added (landmarks: few neighbours, eliminated),
    // so it does not depend on where the heap put them. An explicit ParameterBlockOrdering sorts
    // each group by address, which varied with the image thread's allocations: the same
    // recording gave different rounding, and after a few hundred metres different trajectories.
    std::vector<Feature*> used;
    for (auto& [id, ft] : features)
      if (usable(ft)) {
        used.push_back(&ft);
        problem.AddParameterBlock(&ft.inverse_depth, 1);
      }
    std::vector<LineLandmark*> usedLines;
    if (config.use_lines)
      for (auto& [id, lf] : lines)
        if (usable(lf)) {
          usedLines.push_back(&lf);
          problem.AddParameterBlock(lf.line, kLineParameters, makeLineManifold());
        }
    for (auto& f : window) {
      problem.AddParameterBlock(f->pose, 7, imu::makePoseManifold());
      problem.AddParameterBlock(f->sb, 9);
    }
    if (!prior.empty()) {
      std::vector<double*> blocks;
      for (const auto& b : prior.blocks) blocks.push_back(b.values);
      problem.AddResidualBlock(makeMarginalPriorCost(prior), nullptr, blocks);
    }
    for (std::size_t k = 1; k < window.size(); ++k) {
      VFrame& a = *window[k - 1];
      VFrame& b = *window[k];
      problem.AddResidualBlock(makeImuCost(b.pre.get(), b.g_world), nullptr, a.pose, a.sb, b.pose, b.sb);
    }
    if (posePrior)
      problem.AddResidualBlock(makePosePriorCost(posePrior->T_world_imu, sqrtInformation(posePrior->information)),
                               nullptr, newest.pose);
    int factors = 0;
    for (Feature* f : used) {
      Feature& ft = *f;
      for (std::size_t k = 1; k < ft.obs.size(); ++k, ++factors)
        problem.AddResidualBlock(reprojection(ft, k), new ceres::CauchyLoss(config.cauchy_whitened), ft.obs[0].frame->pose,
                                 ft.obs[k].frame->pose, &ft.inverse_depth);
      if (ft.lidar)
        problem.AddResidualBlock(makeInverseDepthPriorCost(ft.lidar_inverse_depth, ft.lidar_sqrt_information), nullptr,
                                 &ft.inverse_depth);
    }
    int lineFactors = 0;
    for (LineLandmark* l : usedLines) {
      LineLandmark& lf = *l;
      for (std::size_t k = 0; k < lf.obs.size(); ++k, ++lineFactors)
        problem.AddResidualBlock(lineCost(lf, k), new ceres::CauchyLoss(config.cauchy_whitened), lineBlocks(lf, k));
      if (lf.lidar) problem.AddResidualBlock(lineDepthPrior(lf), nullptr, lf.line);
    }
    ceres::Solver::Options options = solverOptions(config.max_iterations);
    if (used.empty() && usedLines.empty()) options.linear_solver_type = ceres::DENSE_QR;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    newest.diag.iterations = static_cast<int>(summary.iterations.size());
    newest.diag.features_used = static_cast<int>(used.size());
    newest.diag.reprojection_factors = factors;
    newest.diag.visually_constrained = static_cast<int>(used.size()) >= kMinFeaturesConstrained;
    int lidarUsed = 0;
    for (auto* ft : used) lidarUsed += ft->lidar;
    newest.diag.features_lidar_depth = lidarUsed;

    // Reprojection statistics and outlier removal.
    double sq = 0.0;
    int n = 0, removed = 0;
    const double pxPerWhitened = config.pixel_sigma_px;
    for (auto it = features.begin(); it != features.end();) {
      Feature& ft = it->second;
      if (!ft.initialised || ft.obs.size() < 2) {
        ++it;
        continue;
      }
      bool bad = !(ft.inverse_depth > 1.0 / config.max_depth_m) || ft.inverse_depth > 1.0 / config.min_depth_m;
      for (std::size_t k = 1; k < ft.obs.size() && !bad; ++k) {
        std::unique_ptr<ceres::CostFunction> c(reprojection(ft, k));
        const double* params[3] = {ft.obs[0].frame->pose, ft.obs[k].frame->pose, &ft.inverse_depth};
        double r[2];
        c->Evaluate(params, r, nullptr);
        const double e2 = (r[0] * r[0] + r[1] * r[1]) * pxPerWhitened * pxPerWhitened;
        sq += e2;
        ++n;
        if (e2 > config.outlier_px * config.outlier_px) bad = true;
      }
      if (bad) {
        ++removed;
        it = features.erase(it);  // its id starts a new feature when seen again
      } else {
        ++it;
      }
    }
    newest.diag.reprojection_rms_px = n > 0 ? std::sqrt(sq / n) : 0.0;
    newest.diag.outliers_removed = removed;
    newest.diag.lines_used = static_cast<int>(usedLines.size());
    newest.diag.line_factors = lineFactors;
    removeLineOutliers(newest.diag);
  }

  // Line features whose endpoints lie farther than line_outlier_px from their projected line in
  // some view, or that moved out of the depth range, are removed (their ids start anew).
  void removeLineOutliers(VioDiagnostics& diag) {
    double sq = 0.0;
    int n = 0, removed = 0;
    for (auto it = lines.begin(); it != lines.end();) {
      LineLandmark& lf = it->second;
      if (!lf.initialised || lf.obs.size() < 2) {
        ++it;
        continue;
      }
      bool bad = !inDepthRange(lf);
      for (std::size_t k = 0; k < lf.obs.size() && !bad; ++k) {
        std::unique_ptr<ceres::CostFunction> c(lineCost(lf, k));
        const std::vector<double*> blocks = lineBlocks(lf, k);
        double r[2];
        c->Evaluate(blocks.data(), r, nullptr);
        const double e0 = r[0] * config.pixel_sigma_px, e1 = r[1] * config.pixel_sigma_px;
        sq += e0 * e0 + e1 * e1;
        n += 2;
        if (std::max(std::abs(e0), std::abs(e1)) > config.line_outlier_px) bad = true;
      }
      if (bad) {
        ++removed;
        it = lines.erase(it);
      } else {
        ++it;
      }
    }
    diag.line_residual_rms_px = n > 0 ? std::sqrt(sq / n) : 0.0;
    diag.line_outliers_removed = removed;
  }

  VioOutput output(VFrame& f) {
    VioOutput o;
    o.state = f.state();
    o.diagnostics = f.diag;
    o.imu_from_previous = std::move(f.imu);
    return o;
  }

  // Marginalises the oldest state with the features anchored in it (VINS-Mono's MARGIN_OLD).
  std::vector<VioOutput> marginalizeIfFull() {
    std::vector<VioOutput> out;
    while (static_cast<int>(window.size()) > config.window_frames) {
      const auto t0 = Clock::now();
      VFrame& a = *window[0];
      VFrame& b = *window[1];
      std::vector<std::unique_ptr<ceres::CostFunction>> costs;
      std::vector<std::unique_ptr<ceres::LossFunction>> losses;
      std::vector<MarginalizationFactor> factors;
      std::vector<double*> drop = {a.pose, a.sb};
      if (!prior.empty()) {
        costs.emplace_back(makeMarginalPriorCost(prior));
        std::vector<double*> blocks;
        for (const auto& blk : prior.blocks) blocks.push_back(blk.values);
        factors.push_back({costs.back().get(), nullptr, blocks});
      }
      costs.emplace_back(makeImuCost(b.pre.get(), b.g_world));
      factors.push_back({costs.back().get(), nullptr, {a.pose, a.sb, b.pose, b.sb}});
      for (auto& [id, ft] : features) {
        if (ft.obs.front().frame != &a || !ft.initialised || ft.obs.size() < 2) continue;
        drop.push_back(&ft.inverse_depth);
        for (std::size_t k = 1; k < ft.obs.size(); ++k) {
          costs.emplace_back(reprojection(ft, k));
          losses.emplace_back(new ceres::CauchyLoss(config.cauchy_whitened));
          factors.push_back({costs.back().get(), losses.back().get(), {a.pose, ft.obs[k].frame->pose, &ft.inverse_depth}});
        }
        if (ft.lidar) {
          costs.emplace_back(makeInverseDepthPriorCost(ft.lidar_inverse_depth, ft.lidar_sqrt_information));
          factors.push_back({costs.back().get(), nullptr, {&ft.inverse_depth}});
        }
      }
      for (auto& [id, lf] : lines) {
        if (lf.obs.front().frame != &a || !lf.initialised || lf.obs.size() < 2) continue;
        drop.push_back(lf.line);
        for (std::size_t k = 0; k < lf.obs.size(); ++k) {
          costs.emplace_back(lineCost(lf, k));
          losses.emplace_back(new ceres::CauchyLoss(config.cauchy_whitened));
          factors.push_back({costs.back().get(), losses.back().get(), lineBlocks(lf, k)});
        }
        if (lf.lidar) {
          costs.emplace_back(lineDepthPrior(lf));
          factors.push_back({costs.back().get(), nullptr, {lf.line}});
        }
      }
      prior = marginalize(factors, drop);
      // Every feature anchored in the oldest frame leaves with it; seen again, it starts anew
      // (its observations so far are in the prior, not counted twice).
      for (auto it = features.begin(); it != features.end();)
        it = it->second.obs.front().frame == &a ? features.erase(it) : std::next(it);
      for (auto it = lines.begin(); it != lines.end();)
        it = it->second.obs.front().frame == &a ? lines.erase(it) : std::next(it);
      window[1]->diag.time_marginalize_ms += msSince(t0);
      out.push_back(output(a));
      window.pop_front();
    }
    // Raw IMU before the oldest state is no longer needed.
    const double tOld = window.front()->t_s;
    auto keep = std::lower_bound(imu.begin(), imu.end(), tOld,
                                 [](const imu::ImuMeasurement& m, double t) { return m.t_s < t; });
    if (keep != imu.begin()) imu.erase(imu.begin(), keep - 1);
    return out;
  }
};

VioEstimator::VioEstimator(const VioConfig& config, const imu::ImuNoise& noise, const imu::EarthModel& earth,
                           const vision::PinholeCamera& camera, const Eigen::Isometry3d& T_imu_camera,
                           const Eigen::Isometry3d& T_imu_lidar)
    : impl_(new Impl(config, noise, earth, camera, T_imu_camera, T_imu_lidar)) {}

VioEstimator::~VioEstimator() = default;

void VioEstimator::initialize(const ImuState& start, const StateSigmas& s) {
  auto f = std::make_unique<VFrame>();
  f->setState(start);
  f->diag.t_s = start.t_s;
  impl_->window.clear();
  impl_->features.clear();
  impl_->lines.clear();
  impl_->lidarWorld.clear();  // in the frame of a window that is gone (a restart)
  impl_->lidarTime = -std::numeric_limits<double>::infinity();
  impl_->posePrior.reset();
  impl_->prior = marginalPriorOf(startPrior(*f, s), f->pose, f->sb);
  impl_->window.push_back(std::move(f));
}

void VioEstimator::addImu(const imu::ImuMeasurement& m) {
  if (!impl_->imu.empty() && m.t_s <= impl_->imu.back().t_s) return;
  impl_->imu.push_back(m);
}

void VioEstimator::addLidarFrame(double t_start_s, double t_end_s, const std::vector<Eigen::Vector3f>& points_lidar,
                                 const std::vector<float>& t_rel_s) {
  Impl& I = *impl_;
  if (!I.config.use_lidar_depth || points_lidar.empty()) return;
  const auto t0 = Clock::now();
  const double cpu0 = threadCpuMs();
  // The latest window state at or before the sweep's start (else the oldest).
  const VFrame* base = I.window.front().get();
  for (const auto& f : I.window)
    if (f->t_s <= t_start_s) base = f.get();
  if (I.imu.empty() || I.imu.back().t_s < t_end_s || I.imu.front().t_s > base->t_s) return;
  std::unique_ptr<imu::ImuPropagator> prop;
  Eigen::Vector3d g;
  I.propagate(*base, t_end_s, prop, g);
  const std::size_t stride = static_cast<std::size_t>(std::max(1, I.config.lidar_point_stride));
  std::vector<Eigen::Vector3f> pts;
  std::vector<float> trel;
  pts.reserve(points_lidar.size() / stride + 1);
  trel.reserve(points_lidar.size() / stride + 1);
  for (std::size_t i = 0; i < points_lidar.size(); i += stride) {
    pts.push_back(points_lidar[i]);
    trel.push_back(t_rel_s[i]);
  }
  lidar::deskewPoints(*prop, I.T_imu_lidar, t_start_s, t_end_s, trel, pts, {I.config.deskew_step_s});
  const Eigen::Isometry3f T_world_lidar = (prop->stateAt(t_end_s).T_world_imu() * I.T_imu_lidar).cast<float>();
  I.lidarWorld.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) I.lidarWorld[i] = T_world_lidar * pts[i];
  I.lidarTime = t_end_s;
  I.pendingLidarMs += msSince(t0);
  I.pendingLidarCpuMs += threadCpuMs() - cpu0;
}

void VioEstimator::setPosePrior(const LidarPoseConstraint& prior) { impl_->posePrior = prior; }

std::vector<VioOutput> VioEstimator::addImage(std::size_t image_index, const vision::TrackedFrame& tf,
                                              const vision::TrackedLineFrame* lf) {
  Impl& I = *impl_;
  const auto t0 = Clock::now();
  const double cpu0 = threadCpuMs();
  const double t = tf.t_s;
  VFrame& last = *I.window.back();
  const bool first = I.window.size() == 1 && !last.pre && last.index == kNoImage && std::abs(last.t_s - t) < 1e-6;
  VFrame* fp = &last;
  if (!first) {
    if (t <= last.t_s) return {};
    auto fresh = std::make_unique<VFrame>();
    std::unique_ptr<imu::ImuPropagator> prop;
    const ImuState s = last.state();
    fresh->imu = I.propagate(last, t, prop, fresh->g_world);
    fresh->pre = std::make_unique<imu::ImuPreintegrator>(s.accel_bias, s.gyro_bias, I.noise);
    for (const auto& m : fresh->imu) fresh->pre->integrate(m);
    const imu::NavState end = prop->stateAt(t);
    ImuState pred = s;
    pred.t_s = t;
    pred.T_world_imu = end.T_world_imu();
    pred.v_world = end.v_world;
    fresh->setState(pred);
    fp = fresh.get();
    I.window.push_back(std::move(fresh));
  }
  VFrame& f = *fp;
  f.index = image_index;
  f.t_s = t;
  f.diag = {};
  f.diag.t_s = t;
  f.diag.image_index = image_index;
  f.diag.tracked = tf.stats.tracked;
  f.diag.detected = tf.stats.detected;
  f.diag.lost_flow = tf.stats.lost_flow;
  f.diag.lost_backtrack = tf.stats.lost_backtrack;
  f.diag.lost_ransac = tf.stats.lost_ransac;
  f.diag.too_few_tracked = tf.stats.too_few_tracked;
  f.diag.time_track_ms = tf.stats.time_ms;
  double cpuTrack = tf.stats.cpu_ms;
  if (lf) {
    f.diag.lines_tracked = lf->stats.tracked;
    f.diag.lines_detected = lf->stats.detected;
    f.diag.time_track_lines_ms = lf->stats.time_ms;
    f.diag.time_track_ms += lf->stats.time_ms;
    cpuTrack += lf->stats.cpu_ms;
  }

  const auto tDepth = Clock::now();
  const double cpuDepth = threadCpuMs();
  const std::vector<double> depth = I.associateDepth(f, tf);
  f.diag.time_depth_ms = msSince(tDepth);
  f.diag.cpu_depth_ms = threadCpuMs() - cpuDepth + I.pendingLidarCpuMs;
  for (std::size_t i = 0; i < tf.points.size(); ++i) {
    const auto& p = tf.points[i];
    const bool hasDepth = depth[i] == depth[i];
    f.diag.depth_associated += hasDepth;
    Feature& ft = I.features[p.id];
    // A feature not yet initialised without LiDAR depth moves its anchor to the first view that has one.
    if (hasDepth && !ft.initialised && !ft.lidar) ft.obs.clear();
    if (ft.obs.empty() && hasDepth) {
      ft.lidar = true;
      ft.lidar_inverse_depth = 1.0 / depth[i];
      const double sigma = I.config.lidar_depth_sigma_m + I.config.lidar_depth_sigma_rel * depth[i];
      ft.lidar_sqrt_information = depth[i] * depth[i] / sigma;
    }
    ft.obs.push_back({&f, p.xy_normalised, depth[i]});
  }
  if (lf && I.config.use_lines) {
    for (const auto& l : lf->lines) {
      LineLandmark& line = I.lines[l.id];
      // As the points: a line not yet initialised moves its anchor to the first view with LiDAR depths.
      if (I.config.line_lidar_depth && I.depthImageCurrent && !line.initialised && I.lineFromDepth(l, line)) {
        line.obs.clear();
        line.lidar = line.initialised = true;
      }
      line.obs.push_back({&f, l.start_normalised, l.end_normalised});
    }
  }
  // Features no longer tracked keep their observations until their anchor leaves the window.

  const auto tSolve = Clock::now();
  const double cpuSolve = threadCpuMs();
  if (I.window.size() > 1) I.solve(f);
  I.posePrior.reset();
  f.diag.time_solve_ms = msSince(tSolve);
  f.diag.cpu_solve_ms = threadCpuMs() - cpuSolve;
  f.diag.cpu_track_ms = cpuTrack;
  repropagateIfBiasesMoved(I.window);
  std::vector<VioOutput> out = I.marginalizeIfFull();
  f.diag.time_depth_ms += I.pendingLidarMs;
  f.diag.time_total_ms = msSince(t0) + f.diag.time_track_ms + I.pendingLidarMs;
  f.diag.cpu_total_ms = threadCpuMs() - cpu0 + cpuTrack + I.pendingLidarCpuMs;
  I.pendingLidarMs = I.pendingLidarCpuMs = 0.0;
  I.lastDiag = f.diag;
  return out;
}

std::vector<VioOutput> VioEstimator::flush() {
  std::vector<VioOutput> out;
  for (auto& f : impl_->window) out.push_back(impl_->output(*f));
  impl_->window.clear();
  impl_->features.clear();
  impl_->lines.clear();
  return out;
}

ImuState VioEstimator::latest() const { return impl_->window.back()->state(); }

const VioDiagnostics& VioEstimator::latestDiagnostics() const { return impl_->lastDiag; }

}  // namespace metroloc::odometry
