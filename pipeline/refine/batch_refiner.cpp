#include "refine/batch_refiner.h"

#include "refine/deskew_correction.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <thread>

#include <ceres/ceres.h>
#include <tbb/parallel_for.h>

#include "imu/imu_factor.h"
#include "imu/imu_preintegrator.h"
#include "odometry/imu_slice.h"
#include "odometry/odometry_costs.h"
#include "odometry/state_blocks.h"
#include "refine/landmark_association.h"
#include "refine/landmark_factors.h"
#include "refine/marginal_covariance.h"
#include "refine/refine_costs.h"

namespace metroloc::refine {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

using odometry::StateBlocks;  // pose [p, q(x y z w)] and speed_bias [v, ba, bg], as the windows solve them

StateBlocks blocksOf(const ImuState& s) {
  StateBlocks b;
  b.setState(s);
  return b;
}

// A GNSS fix paired with the keyframe it constrains.
struct GnssLink {
  std::size_t fix, keyframe;
  double dt_s;
};

std::vector<GnssLink> linkFixes(const RefineInput& in, const RefineConfig& cfg) {
  std::vector<GnssLink> links;
  const auto& kf = in.keyframes;
  for (std::size_t g = 0; g < in.gnss.size(); ++g) {
    const double t = in.gnss[g].t_s;
    auto it = std::lower_bound(kf.begin(), kf.end(), t, [](const ImuState& s, double v) { return s.t_s < v; });
    std::size_t best = SIZE_MAX;
    double bestDt = 1e300;
    for (auto c : {it, it == kf.begin() ? it : it - 1}) {
      if (c == kf.end()) continue;
      const double dt = t - c->t_s;
      if (std::abs(dt) < std::abs(bestDt)) best = static_cast<std::size_t>(c - kf.begin()), bestDt = dt;
    }
    if (best == SIZE_MAX) continue;
    // Near a keyframe, or at rest (the velocity term then carries nothing and the keyframes are sparse).
    const bool atRest = kf[best].v_world.norm() < 0.05 && std::abs(bestDt) <= 1.0;
    if (std::abs(bestDt) <= cfg.gnss_max_dt_s || atRest) links.push_back({g, best, bestDt});
  }
  return links;
}

// The wheel speed nearest each keyframe (nullopt-like: negative when none within 30 ms).
std::vector<double> wheelAtKeyframes(const RefineInput& in) {
  std::vector<double> out(in.keyframes.size(), -1.0);
  if (in.wheel.empty()) return out;
  for (std::size_t k = 0; k < in.keyframes.size(); ++k) {
    const double t = in.keyframes[k].t_s;
    auto it = std::lower_bound(in.wheel.begin(), in.wheel.end(), t,
                               [](const WheelSpeedSample& w, double v) { return w.t_s < v; });
    double best = 1e300, speed = -1.0;
    for (auto c : {it, it == in.wheel.begin() ? it : it - 1})
      if (c != in.wheel.end() && std::abs(c->t_s - t) < best) best = std::abs(c->t_s - t), speed = c->speed_m_s;
    if (best <= 0.03) out[k] = speed;
  }
  return out;
}

class Refinement {
 public:
  Refinement(RefineInput& in, const RefineConfig& cfg, const imu::EarthModel& earth)
      : in_(in), cfg_(cfg), earth_(earth) {
    const std::size_t K = in.keyframes.size();
    blocks_.reserve(K);
    for (const auto& s : in.keyframes) blocks_.push_back(blocksOf(s));
    slices_.resize(K > 0 ? K - 1 : 0);
    for (std::size_t k = 0; k + 1 < K; ++k)
      slices_[k] = odometry::imuSlice(in.imu, in.keyframes[k].t_s, in.keyframes[k + 1].t_s);
    gnss_ = linkFixes(in, cfg);
    wheel_ = wheelAtKeyframes(in);
  }

  std::vector<Eigen::Isometry3d> poses() const {
    std::vector<Eigen::Isometry3d> T;
    T.reserve(blocks_.size());
    for (std::size_t k = 0; k < blocks_.size(); ++k) T.push_back(blocks_[k].state().T_world_imu);
    return T;
  }

  // Reports each iteration of the solve (progress).
  struct IterationReporter : ceres::IterationCallback {
    std::function<void(int)> report;
    ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
      if (report) report(s.iteration);
      return ceres::SOLVER_CONTINUE;
    }
  };

  // Re-de-skews every keyframe's clusters with its current velocity and gyro bias.
  void redeskewFeatures() {
    tbb::parallel_for(std::size_t(0), blocks_.size(), [&](std::size_t k) {
      const ImuState s = blocks_[k].state();
      redeskew(in_.features[k], {s.T_world_imu.linear().transpose() * s.v_world, s.gyro_bias});
    });
  }

  RoundSummary round(const std::function<void(int)>& onIteration) {
    const auto t0 = Clock::now();
    RoundSummary sum;
    if (cfg_.redeskew && rounds_++ > 0) redeskewFeatures();
    const auto T = poses();
    assoc_ = associateLandmarks(T, in_.features, cfg_, in_.lidar_origin_imu_m);
    sum.time_association_s = secondsSince(t0);
    sum.plane_landmarks = assoc_.planes.size();
    sum.rail_landmarks = assoc_.rails.size();
    sum.rejected_observations = assoc_.rejected_observations;
    sum.far_plane_observations = assoc_.far_observations;
    for (const auto& p : assoc_.planes) sum.plane_observations += p.observations.size();
    for (const auto& r : assoc_.rails) sum.rail_observations += r.observations.size();
    sum.edge_landmarks = assoc_.edges.size();
    for (const auto& e : assoc_.edges) sum.edge_observations += e.observations.size();

    const auto tBuild = Clock::now();
    build();
    sum.time_setup_s = secondsSince(tBuild);
    sum.parallel_plane_landmarks = parallelPlanes_;
    ceres::Solver::Options opt;
    opt.linear_solver_type = cfg_.linear_solver == "sparse_normal_cholesky" ? ceres::SPARSE_NORMAL_CHOLESKY : ceres::SPARSE_SCHUR;
    opt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
    opt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    opt.max_num_iterations = cfg_.max_iterations;
    opt.num_threads = cfg_.threads > 0 ? cfg_.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    opt.function_tolerance = cfg_.function_tolerance;
    opt.initial_trust_region_radius = cfg_.initial_trust_region_radius;
    opt.max_trust_region_radius = std::max(1e16, cfg_.initial_trust_region_radius);
    opt.minimizer_progress_to_stdout = false;
    opt.logging_type = ceres::SILENT;
    IterationReporter reporter;
    reporter.report = onIteration;
    opt.callbacks.push_back(&reporter);
    ceres::Solver::Summary s;
    ceres::Solve(opt, problem_.get(), &s);
    sum.iterations = static_cast<int>(s.iterations.size()) - 1;
    sum.initial_cost = s.initial_cost;
    sum.final_cost = s.final_cost;
    sum.termination = ceres::TerminationTypeToString(s.termination_type);
    sum.time_s = secondsSince(t0);
    sum.time_residuals_s = s.residual_evaluation_time_in_seconds;
    sum.time_jacobians_s = s.jacobian_evaluation_time_in_seconds;
    sum.time_linear_solver_s = s.linear_solver_time_in_seconds;
    sum.time_preprocess_s = s.preprocessor_time_in_seconds;
    return sum;
  }

  void finish(RefineResult& r) {
    const std::size_t K = blocks_.size();
    r.keyframes.reserve(K);
    for (std::size_t k = 0; k < K; ++k) r.keyframes.push_back(blocks_[k].state());
    r.wheel_scale = wheelScale_;
    r.gnss_fixes_used = gnss_.size();
    residualsByKind(r);
    std::vector<Eigen::Isometry3d> T0;
    for (const auto& s : in_.keyframes) T0.push_back(s.T_world_imu);
    r.plane_spread_before_m = medianPlaneThickness(T0, in_.features, assoc_.planes);
    r.plane_spread_after_m = medianPlaneThickness(poses(), in_.features, assoc_.planes);
    if (cfg_.uncertainty_every > 0) {
      const auto t0 = Clock::now();
      positionCovariance(r);
      r.uncertainty_time_s = secondsSince(t0);
    }
  }

 private:
  void build() {
    ceres::Problem::Options po;
    po.enable_fast_removal = false;
    problem_ = std::make_unique<ceres::Problem>(po);
    ids_ = {};
    auto& P = *problem_;
    const std::size_t K = blocks_.size();
    auto* poseManifold = imu::makePoseManifold();
    for (auto& b : blocks_) {
      P.AddParameterBlock(b.pose, 7, poseManifold);
      P.AddParameterBlock(b.sb, 9);
    }
    // IMU factors, integrated again with the current attitude, velocity and biases.
    // The intervals are integrated in parallel (each is independent), the blocks added in order.
    pre_.clear();
    pre_.resize(K > 0 ? K - 1 : 0);
    std::vector<Eigen::Vector3d> gravity(pre_.size());
    tbb::parallel_for(std::size_t(0), pre_.size(), [&](std::size_t k) {
      const ImuState s = blocks_[k].state();
      auto m = slices_[k];
      odometry::removeEarthRate(m, earth_, s.T_world_imu.linear(), s.v_world);
      auto pre = std::make_unique<imu::ImuPreintegrator>(s.accel_bias, s.gyro_bias, in_.noise);
      for (const auto& x : m) pre->integrate(x);
      gravity[k] = earth_.gravity_world(s.T_world_imu.translation());
      pre_[k] = std::move(pre);
    });
    for (std::size_t k = 0; k < pre_.size(); ++k)
      ids_.imu.push_back(P.AddResidualBlock(odometry::makeImuCost(pre_[k].get(), gravity[k]), nullptr, blocks_[k].pose,
                                            blocks_[k].sb, blocks_[k + 1].pose, blocks_[k + 1].sb));
    // LiDAR landmarks.
    auto* huber = new ceres::HuberLoss(cfg_.huber_whitened);
    planeParams_.assign(assoc_.planes.size(), {});
    parallelPlanes_ = 0;
    auto* planeManifold = new ceres::ProductManifold<ceres::SphereManifold<3>, ceres::EuclideanManifold<1>>{};
    for (std::size_t j = 0; j < assoc_.planes.size(); ++j) {
      const auto& L = assoc_.planes[j];
      auto& x = planeParams_[j];
      x = {L.normal.x(), L.normal.y(), L.normal.z(), L.d};
      // Along the track there: the direction of travel of the keyframe nearest to the plane.
      const Eigen::Vector3d v = travelNear(L.centre, L.observations);
      const double sinMax = std::sin(cfg_.plane_parallel_angle_deg * M_PI / 180.0);
      if (cfg_.plane_parallel_angle_deg > 0 && v.norm() > 1.0 && std::abs(L.normal.dot(v.normalized())) < sinMax) {
        const Eigen::Vector3d t = v.normalized();
        Eigen::Vector3d n = (L.normal - t * t.dot(L.normal)).normalized();
        x = {n.x(), n.y(), n.z(), -n.dot(L.centre)};  // through the landmark's centre
        P.AddParameterBlock(x.data(), 4, new PlaneAlongTrackManifold(t));
        ++parallelPlanes_;
      } else {
        P.AddParameterBlock(x.data(), 4, planeManifold);
      }
      for (const auto& o : L.observations)
        ids_.plane.push_back(P.AddResidualBlock(
            makePlaneLandmarkCost(in_.features[o.keyframe].planes[o.index], cfg_.plane_sigma_m, cfg_.max_effective_points,
                                  cfg_.thickness_weight),
            huber, blocks_[o.keyframe].pose, x.data()));
    }
    auto* lineManifold = new ceres::ProductManifold<ceres::EuclideanManifold<3>, ceres::SphereManifold<3>>{};
    auto addLines = [&](const std::vector<LineLandmark>& lines, std::vector<std::array<double, 6>>& params,
                        std::vector<ceres::ResidualBlockId>& ids, double sigma) {
      params.assign(lines.size(), {});
      for (std::size_t j = 0; j < lines.size(); ++j) {
        const auto& L = lines[j];
        auto& x = params[j];
        x = {L.centre.x(), L.centre.y(), L.centre.z(), L.direction.x(), L.direction.y(), L.direction.z()};
        P.AddParameterBlock(x.data(), 6, lineManifold);
        P.AddResidualBlock(makeLinePointPrior(L.centre, L.direction, 0.1), nullptr, x.data());
        for (const auto& o : L.observations)
          ids.push_back(P.AddResidualBlock(makeLineLandmarkCost(lineCluster(in_.features, L.side, o), sigma,
                                                                cfg_.max_effective_points, cfg_.thickness_weight),
                                           huber, blocks_[o.keyframe].pose, x.data()));
      }
    };
    addLines(assoc_.rails, railParams_, ids_.rail, cfg_.rail_sigma_m);
    addLines(assoc_.edges, edgeParams_, ids_.edge, cfg_.edge_sigma_m);
    // RTK fixes.
    const double s2 = cfg_.gnss_sigma_scale * cfg_.gnss_sigma_scale;
    const double fc = std::clamp(cfg_.gnss_correlated_fraction, 0.0, 0.99);
    gnssError_.resize(gnss_.size(), {0.0, 0.0, 0.0});  // kept from round to round
    for (std::size_t i = 0; i < gnss_.size(); ++i) {
      const auto& l = gnss_[i];
      const auto& g = in_.gnss[l.fix];
      if (fc <= 0.0) {
        ids_.gnss.push_back(P.AddResidualBlock(
            makeGnssPositionCost(g.p_world_antenna, g.covariance_m2 * s2, in_.lever_arm_imu_m, l.dt_s), nullptr,
            blocks_[l.keyframe].pose, blocks_[l.keyframe].sb));
        continue;
      }
      const Eigen::Matrix3d C = g.covariance_m2 * s2;
      ids_.gnss.push_back(P.AddResidualBlock(
          makeGnssPositionWithErrorCost(g.p_world_antenna, (1.0 - fc) * C, in_.lever_arm_imu_m, l.dt_s), nullptr,
          blocks_[l.keyframe].pose, blocks_[l.keyframe].sb, gnssError_[i].data()));
      if (i == 0)
        ids_.gnssError.push_back(P.AddResidualBlock(makeGnssErrorStationaryCost(fc * C), nullptr, gnssError_[i].data()));
      else
        ids_.gnssError.push_back(P.AddResidualBlock(
            makeGnssErrorProcessCost(fc * C, std::max(1e-3, g.t_s - in_.gnss[gnss_[i - 1].fix].t_s),
                                     cfg_.gnss_correlation_s),
            nullptr, gnssError_[i - 1].data(), gnssError_[i].data()));
    }
    // Wheel odometer.
    if (cfg_.use_wheel_odometer) {
      P.AddParameterBlock(&wheelScale_, 1);
      ids_.wheel.push_back(P.AddResidualBlock(
          new ceres::AutoDiffCostFunction<ScalePrior, 1, 1>(new ScalePrior{1.0 / cfg_.wheel_scale_sigma}), nullptr,
          &wheelScale_));
      for (std::size_t k = 0; k < K; ++k)
        if (wheel_[k] >= cfg_.wheel_min_speed_m_s)
          ids_.wheel.push_back(P.AddResidualBlock(makeWheelSpeedCost(wheel_[k], cfg_.wheel_sigma_m_s), nullptr,
                                                  blocks_[k].pose, blocks_[k].sb, &wheelScale_));
    }
    // The first keyframe: weak priors (the gauge), or a firm pose when unanchored.
    const ImuState first = in_.keyframes.front();
    Eigen::Matrix<double, 6, 6> S = Eigen::Matrix<double, 6, 6>::Zero();
    const bool firm = !cfg_.anchored;
    S.diagonal().head<3>().setConstant(1.0 / (firm ? cfg_.unanchored_sigma_m : cfg_.first_pose_sigma_m));
    S.diagonal().tail<3>().setConstant(1.0 / (firm ? cfg_.unanchored_sigma_rad : cfg_.first_pose_sigma_rad));
    ids_.prior.push_back(P.AddResidualBlock(odometry::makePosePriorCost(first.T_world_imu, S), nullptr, blocks_[0].pose));
    // The biases' prior is the sensor's turn-on spread around zero, not the start alignment's
    // estimate: that came from the same readings at rest that the IMU factors hold (counting it
    // twice), and from a few seconds at rest its gyro bias errs by noise / sqrt(T), 2-4e-5 rad/s on
    // exp2: held there at 5e-6 the heading drifted 1-3 mrad over the run (docs/REFINE.md).
    ids_.prior.push_back(P.AddResidualBlock(makeBiasPrior(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                          cfg_.first_accel_bias_sigma_m_s2, cfg_.first_gyro_bias_sigma_rad_s),
                                            nullptr, blocks_[0].sb));
  }

  // The velocity of the keyframe nearest to `p` among those that saw it, and their neighbours.
  Eigen::Vector3d travelNear(const Eigen::Vector3d& p, const std::vector<ObservationRef>& obs) const {
    std::size_t best = obs.front().keyframe;
    double bestD = 1e300;
    const std::size_t lo = obs.front().keyframe, hi = std::min(blocks_.size() - 1, std::size_t(obs.back().keyframe) + 40);
    for (std::size_t k = lo; k <= hi; ++k) {
      const double d = (Eigen::Vector3d(blocks_[k].pose[0], blocks_[k].pose[1], blocks_[k].pose[2]) - p).squaredNorm();
      if (d < bestD) bestD = d, best = k;
    }
    return Eigen::Vector3d(blocks_[best].sb[0], blocks_[best].sb[1], blocks_[best].sb[2]);
  }

  struct ScalePrior {
    double w;
    template <typename T>
    bool operator()(const T* s, T* r) const {
      r[0] = T(w) * (s[0] - T(1.0));
      return true;
    }
  };

  void residualsByKind(RefineResult& r) {
    auto add = [&](const char* kind, const std::vector<ceres::ResidualBlockId>& ids, double metricRms) {
      FactorResiduals f;
      f.kind = kind;
      f.blocks = ids.size();
      f.rms_metric = metricRms;
      if (!ids.empty()) {
        ceres::Problem::EvaluateOptions eo;
        eo.residual_blocks = ids;
        eo.apply_loss_function = true;
        eo.num_threads = cfg_.threads > 0 ? cfg_.threads : 1;
        std::vector<double> res;
        problem_->Evaluate(eo, &f.cost, &res, nullptr, nullptr);
        double ss = 0;
        for (double v : res) ss += v * v;
        f.rms_whitened = res.empty() ? 0.0 : std::sqrt(ss / res.size());
      }
      r.residuals.push_back(f);
    };
    const auto T = poses();
    double ssPlane = 0, ssGnss = 0;
    std::size_t nPlane = 0;
    for (std::size_t j = 0; j < assoc_.planes.size(); ++j) {
      const Eigen::Vector3d n(planeParams_[j][0], planeParams_[j][1], planeParams_[j][2]);
      for (const auto& o : assoc_.planes[j].observations) {
        const double e = n.dot(T[o.keyframe] * in_.features[o.keyframe].planes[o.index].mean()) + planeParams_[j][3];
        ssPlane += e * e, ++nPlane;
      }
    }
    auto lineRms = [&](const std::vector<LineLandmark>& lines, const std::vector<std::array<double, 6>>& params) {
      double ss = 0;
      std::size_t n = 0;
      for (std::size_t j = 0; j < lines.size(); ++j) {
        const Eigen::Vector3d c(params[j][0], params[j][1], params[j][2]), u(params[j][3], params[j][4], params[j][5]);
        for (const auto& o : lines[j].observations) {
          const Eigen::Vector3d d = T[o.keyframe] * lineCluster(in_.features, lines[j].side, o).mean() - c;
          ss += (d - u * u.dot(d)).squaredNorm(), ++n;
        }
      }
      return n ? std::sqrt(ss / n) : 0.0;
    };
    for (const auto& l : gnss_) {
      const auto s = blocks_[l.keyframe].state();
      const Eigen::Vector3d e = s.T_world_imu.translation() + s.v_world * l.dt_s +
                                s.T_world_imu.linear() * in_.lever_arm_imu_m - in_.gnss[l.fix].p_world_antenna;
      ssGnss += e.squaredNorm();
    }
    auto rms = [](double ss, std::size_t n) { return n ? std::sqrt(ss / n) : 0.0; };
    add("imu", ids_.imu, 0.0);
    add("plane", ids_.plane, rms(ssPlane, nPlane));
    add("rail", ids_.rail, lineRms(assoc_.rails, railParams_));
    add("edge", ids_.edge, lineRms(assoc_.edges, edgeParams_));
    add("gnss", ids_.gnss, rms(ssGnss, gnss_.size()));
    add("gnss_error_process", ids_.gnssError, 0.0);  // the fixes' correlated errors as a Gauss-Markov process
    add("wheel", ids_.wheel, 0.0);
    add("prior", ids_.prior, 0.0);
  }

  // Marginal covariance of the keyframe positions (tangent space of the pose block: position first),
  // the landmarks eliminated and the keyframes' band inverted selectively (refine/marginal_covariance.h).
  void positionCovariance(RefineResult& r) {
    const std::size_t K = blocks_.size();
    const std::size_t every = static_cast<std::size_t>(cfg_.uncertainty_every);
    std::vector<std::size_t> at;
    for (std::size_t k = 0; k < K; k += every) at.push_back(k);
    if (at.back() != K - 1) at.push_back(K - 1);
    std::vector<double*> states, globals, wanted;
    std::size_t g = 0;
    for (std::size_t k = 0; k < K; ++k) {
      states.push_back(blocks_[k].pose);
      states.push_back(blocks_[k].sb);
      for (; g < gnss_.size() && gnss_[g].keyframe == k; ++g)
        if (problem_->HasParameterBlock(gnssError_[g].data())) states.push_back(gnssError_[g].data());
    }
    if (cfg_.use_wheel_odometer) globals.push_back(&wheelScale_);
    for (auto k : at) wanted.push_back(blocks_[k].pose);
    std::string why;
    const auto cov = marginalCovariances(*problem_, states, globals, wanted, &why);
    if (!cov) {
      r.uncertainty_note = why;
      return;
    }
    r.uncertainty_bandwidth = cov->bandwidth;
    std::vector<Eigen::Matrix3d> atCov;
    for (const auto& c : cov->covariance) atCov.push_back(c.topLeftCorner<3, 3>());
    r.position_covariance.resize(K);
    for (std::size_t a = 0; a + 1 < at.size() || a == 0; ++a) {
      const std::size_t k0 = at[a], k1 = at.size() > 1 ? at[a + 1] : at[a];
      for (std::size_t k = k0; k <= k1; ++k) {
        const double w = k1 > k0 ? double(k - k0) / double(k1 - k0) : 0.0;
        r.position_covariance[k] = (1 - w) * atCov[a] + w * atCov[std::min(a + 1, atCov.size() - 1)];
      }
      if (at.size() == 1) break;
    }
  }

  int rounds_ = 0;
  RefineInput& in_;  // its features are re-de-skewed in place (cfg_.redeskew)
  const RefineConfig& cfg_;
  const imu::EarthModel& earth_;
  std::vector<StateBlocks> blocks_;
  std::vector<std::vector<imu::ImuMeasurement>> slices_;
  std::vector<std::unique_ptr<imu::ImuPreintegrator>> pre_;
  std::vector<GnssLink> gnss_;
  std::vector<std::array<double, 3>> gnssError_;  // the fixes' correlated error states (ENU, m)
  std::vector<double> wheel_;
  double wheelScale_ = 1.0;
  std::size_t parallelPlanes_ = 0;
  LandmarkAssociation assoc_;
  std::vector<std::array<double, 4>> planeParams_;
  std::vector<std::array<double, 6>> railParams_, edgeParams_;
  std::unique_ptr<ceres::Problem> problem_;
  struct {
    std::vector<ceres::ResidualBlockId> imu, plane, rail, edge, gnss, gnssError, wheel, prior;
  } ids_;
};

}  // namespace

RefineResult refineBatch(RefineInput& in, const RefineConfig& cfg, const imu::EarthModel& earth,
                         const std::function<void(int, const RoundSummary&)>& onRound,
                         const std::function<void(int, int)>& onIteration) {
  if (in.keyframes.size() < 2) throw std::invalid_argument("refine: fewer than two keyframes");
  if (in.features.size() != in.keyframes.size()) throw std::invalid_argument("refine: features are not one per keyframe");
  for (std::size_t k = 1; k < in.keyframes.size(); ++k)
    if (!(in.keyframes[k].t_s > in.keyframes[k - 1].t_s)) throw std::invalid_argument("refine: keyframe times do not increase");
  if (in.imu.size() < 2 || in.imu.front().t_s > in.keyframes.front().t_s || in.imu.back().t_s < in.keyframes.back().t_s)
    throw std::invalid_argument("refine: the IMU readings do not cover the keyframes");
  if (cfg.anchored && in.gnss.empty()) throw std::invalid_argument("refine: anchored but no RTK fix");

  const auto t0 = Clock::now();
  RefineResult r;
  Refinement R(in, cfg, earth);
  const int rounds = std::max(1, cfg.outer_rounds);
  for (int i = 0; i < rounds; ++i) {
    r.rounds.push_back(R.round([&](int it) {
      if (onIteration) onIteration(i, it);
    }));
    if (onRound) onRound(i, r.rounds.back());
  }
  r.cost_before = r.rounds.front().initial_cost;
  r.cost_after = r.rounds.back().final_cost;
  r.solve_time_s = secondsSince(t0);
  R.finish(r);
  return r;
}

std::vector<odometry::TimedPose> refinedImuRatePoses(const std::vector<ImuState>& kf,
                                                     const std::vector<imu::ImuMeasurement>& imu,
                                                     const imu::EarthModel& earth) {
  std::vector<odometry::TimedPose> out;
  if (kf.empty()) return out;
  out.push_back({kf.front().t_s, kf.front().T_world_imu});
  for (std::size_t k = 0; k + 1 < kf.size(); ++k) {
    auto m = odometry::imuSlice(imu, kf[k].t_s, kf[k + 1].t_s);
    odometry::removeEarthRate(m, earth, kf[k].T_world_imu.linear(), kf[k].v_world);
    for (auto& p : odometry::imuRatePoses(kf[k], kf[k + 1], m, earth.gravity_world(kf[k].T_world_imu.translation())))
      out.push_back(p);
  }
  return out;
}

}  // namespace metroloc::refine
