#include "odometry/lio_estimator.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Eigenvalues>

#include "imu/imu_factor.h"  // makePoseManifold (the factors themselves: odometry_costs.h)
#include "imu/imu_preintegrator.h"
#include "imu/imu_propagator.h"
#include "lidar/deskew.h"
#include "odometry/imu_slice.h"
#include "odometry/odometry_costs.h"
#include "odometry/marginalization.h"
#include "odometry/state_blocks.h"
#include "odometry/state_prior.h"

namespace metroloc::odometry {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
constexpr std::size_t kNoFrame = std::numeric_limits<std::size_t>::max();

// The mean age of a frame's points by direction from the LiDAR, in 2 x 2 degree bins (azimuth,
// elevation): a scanner measures each direction at about one time of its sweep (a spinning one by
// azimuth, a raster one by row). Edges, points sampled along a line rather than measured, take the
// age of their direction.
class DirectionAges {
 public:
  DirectionAges(const std::vector<Eigen::Vector3f>& points_imu, const std::vector<float>& age_s,
                const Eigen::Vector3d& origin_imu)
      : origin_(origin_imu), sum_(kAz * kEl, 0.0), n_(kAz * kEl, 0.0) {
    for (std::size_t i = 0; i < points_imu.size(); ++i) {
      const int b = bin(points_imu[i].cast<double>());
      sum_[b] += age_s[i];
      n_[b] += 1.0;
    }
  }
  double ageAt(const Eigen::Vector3d& p_imu) const {
    const int b = bin(p_imu), az = b % kAz, el = b / kAz;
    for (int r = 0; r < kEl; ++r) {  // the nearest ring of bins with points
      double s = 0, n = 0;
      for (int de = -r; de <= r; ++de)
        for (int da = -r; da <= r; ++da) {
          if (std::max(std::abs(de), std::abs(da)) != r || el + de < 0 || el + de >= kEl) continue;
          const int k = (el + de) * kAz + (az + da + kAz) % kAz;
          s += sum_[k], n += n_[k];
        }
      if (n > 0) return s / n;
    }
    return 0.0;
  }

 private:
  static constexpr int kAz = 180, kEl = 90;
  int bin(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin_;
    const double az = std::atan2(d.y(), d.x()), el = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    const int a = std::clamp(static_cast<int>((az + M_PI) / (2 * M_PI) * kAz), 0, kAz - 1);
    const int e = std::clamp(static_cast<int>((el + M_PI / 2) / M_PI * kEl), 0, kEl - 1);
    return e * kAz + a;
  }
  Eigen::Vector3d origin_;
  std::vector<double> sum_, n_;
};

struct Frame : StateBlocks {
  std::size_t index = kNoFrame;
  std::unique_ptr<imu::ImuPreintegrator> pre;  // from the previous frame to this one
  Eigen::Vector3d g_world = Eigen::Vector3d(0, 0, -9.80665);
  std::vector<imu::ImuMeasurement> imu;        // Earth rate removed, from the previous frame
  FrameFeatures features;
  std::optional<LidarPoseConstraint> lidar;
  LioDiagnostics diag;
  std::vector<std::uint32_t> rail_left, rail_right;
};

struct PlaneMatch {
  MapPlane plane;
  const lidar::PointCluster* cluster;
};
struct LineMatch {
  MapLine line;
  const lidar::PointCluster* cluster;
  Eigen::Vector3d mu_imu, u_imu;
};

}  // namespace

struct LioEstimator::Impl {
  LioConfig config;
  imu::ImuNoise noise;
  imu::EarthModel earth;
  Eigen::Isometry3d T_imu_lidar;
  FeatureMap map;
  std::vector<imu::ImuMeasurement> imu;  // raw, not yet consumed (kept from the newest state on)
  std::deque<std::unique_ptr<Frame>> window;
  StatePrior prior;
  std::optional<LidarPoseConstraint> posePrior;
  LioDiagnostics lastDiag;
  std::size_t framesSinceCleanup = 0;
  std::optional<Eigen::Isometry3d> lastInserted;

  Impl(const LioConfig& c, const imu::ImuNoise& n, const imu::EarthModel& e, const Eigen::Isometry3d& T)
      : config(c), noise(n), earth(e), T_imu_lidar(T), map(c.features) {}

  void match(const Frame& f, std::vector<PlaneMatch>& planes, std::vector<LineMatch>& lines) const {
    planes.clear();
    lines.clear();
    const Eigen::Isometry3d T = f.T();
    const double cosPlane = std::cos(config.plane_match_angle_deg * M_PI / 180.0);
    const double cosLine = std::cos(config.line_match_angle_deg * M_PI / 180.0);
    const double sinParallel = std::sin(config.plane_parallel_angle_deg * M_PI / 180.0);
    for (const auto& obs : f.features.planes) {
      const auto mp = map.plane(obs.key);
      if (!mp) continue;
      const lidar::ClusterShape s = lidar::shapeOf(obs.cluster_imu);
      const Eigen::Vector3d n_w = T.linear() * s.normal();
      if (std::abs(n_w.dot(mp->normal)) < cosPlane) continue;
      if (std::abs(mp->normal.dot(T * s.mean) + mp->d) > config.plane_match_distance_m) continue;
      MapPlane plane = *mp;
      const Eigen::Vector3d fwd = T.linear().col(0);
      if (std::abs(plane.normal.dot(fwd)) < sinParallel) {
        plane.normal = (plane.normal - plane.normal.dot(fwd) * fwd).normalized();
        plane.d = -plane.normal.dot(plane.centre);
      }
      planes.push_back({plane, &obs.cluster_imu});
    }
    for (const auto& obs : f.features.lines) {
      const auto ml = map.line(obs.key, obs.kind);
      if (!ml) continue;
      const lidar::ClusterShape s = lidar::shapeOf(obs.cluster_imu);
      const Eigen::Vector3d u_w = T.linear() * s.direction();
      if (std::abs(u_w.dot(ml->direction)) < cosLine) continue;
      const Eigen::Vector3d c = T * s.mean - ml->centre;
      const double across = (c - ml->direction * ml->direction.dot(c)).norm();
      if (across > config.line_match_distance_m) continue;
      lines.push_back({*ml, &obs.cluster_imu, s.mean, s.direction()});
    }
    for (const auto& obs : f.features.edges) {
      const lidar::ClusterShape s = lidar::shapeOf(obs.cluster_imu);
      const auto ml = map.nearestEdge(T * s.mean, T.linear() * s.direction(), config.line_match_angle_deg * M_PI / 180.0,
                                      config.line_match_distance_m);
      if (ml) lines.push_back({*ml, &obs.cluster_imu, s.mean, s.direction()});
    }
  }

  ceres::CostFunction* planeCost(const PlaneMatch& m) const {
    return makePlaneClusterCost(m.plane.normal, m.plane.d, *m.cluster, config.plane_sigma_m,
                                      config.max_effective_points, config.plane_thickness_weight);
  }
  ceres::CostFunction* lineCost(const LineMatch& m, const Frame& f) const {
    return makeLineCost(m.line.centre, m.line.direction, m.mu_imu, m.u_imu, f.T().linear(),
                              config.line_sigma_offset_m, config.line_sigma_angle_rad);
  }

  static ceres::Solver::Options solverOptions(int iterations) {
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    options.max_num_iterations = iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    return options;
  }

  // Scan-to-map registration of the newest frame: its plane and line factors, and a weak prior
  // on the IMU prediction that only keeps the pose from wandering along directions the LiDAR
  // cannot see (its information is not part of the frame's LiDAR constraint).
  int registerFrame(Frame& f, const Eigen::Isometry3d& predicted, const std::vector<PlaneMatch>& planes,
                    const std::vector<LineMatch>& lines) {
    ceres::Problem problem;
    problem.AddParameterBlock(f.pose, 7, imu::makePoseManifold());
    for (const auto& m : planes)
      problem.AddResidualBlock(planeCost(m), new ceres::HuberLoss(config.huber_whitened), f.pose);
    for (const auto& m : lines)
      problem.AddResidualBlock(lineCost(m, f), new ceres::HuberLoss(config.huber_whitened), f.pose);
    Eigen::Matrix<double, 6, 1> s;
    s << 1 / config.registration_prior_sigma_m, 1 / config.registration_prior_sigma_m,
        1 / config.registration_prior_sigma_m, 1 / config.registration_prior_sigma_rad,
        1 / config.registration_prior_sigma_rad, 1 / config.registration_prior_sigma_rad;
    problem.AddResidualBlock(makePosePriorCost(predicted, Eigen::Matrix<double, 6, 6>(s.asDiagonal())), nullptr,
                             f.pose);
    ceres::Solver::Summary summary;
    ceres::Solve(solverOptions(config.max_iterations), &problem, &summary);
    return static_cast<int>(summary.iterations.size());
  }

  // The window: prior, IMU factors, every frame's LiDAR constraint, the IMU odometry's prediction.
  int solveWindow() {
    ceres::Problem problem;
    for (auto& f : window) {
      problem.AddParameterBlock(f->pose, 7, imu::makePoseManifold());
      problem.AddParameterBlock(f->sb, 9);
    }
    Frame& front = *window.front();
    problem.AddResidualBlock(makeStatePriorCost(prior), nullptr, front.pose, front.sb);
    for (std::size_t k = 1; k < window.size(); ++k) {
      Frame& a = *window[k - 1];
      Frame& b = *window[k];
      problem.AddResidualBlock(makeImuCost(b.pre.get(), b.g_world), nullptr, a.pose, a.sb, b.pose, b.sb);
    }
    for (auto& f : window)
      if (f->lidar && f->lidar->information.squaredNorm() > 0)
        problem.AddResidualBlock(makePosePriorCost(f->lidar->T_world_imu, sqrtInformation(f->lidar->information)), nullptr,
                                 f->pose);
    if (posePrior)
      problem.AddResidualBlock(makePosePriorCost(posePrior->T_world_imu, sqrtInformation(posePrior->information)),
                               nullptr, window.back()->pose);
    ceres::Solver::Summary summary;
    ceres::Solve(solverOptions(config.max_iterations), &problem, &summary);
    return static_cast<int>(summary.iterations.size());
  }

  // Information of the newest frame's LiDAR terms at its solution, residual statistics, degeneracy.
  void analyse(Frame& f, const std::vector<PlaneMatch>& planes, const std::vector<LineMatch>& lines) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    const Eigen::Matrix<double, 7, 6> P = poseTangentJacobian(f.pose);
    const ceres::HuberLoss loss(config.huber_whitened);
    double planeSq = 0.0, lineSq = 0.0;
    auto accumulate = [&](ceres::CostFunction* cost, double offsetWeight, double& sq, int offsetRows) {
      Eigen::Vector4d r;
      Eigen::Matrix<double, 4, 7, Eigen::RowMajor> J;
      const double* params[1] = {f.pose};
      double* jac[1] = {J.data()};
      cost->Evaluate(params, r.data(), jac);
      double rho[3];
      loss.Evaluate(r.squaredNorm(), rho);
      const Eigen::Matrix<double, 4, 6> Jl = J * P;
      H += rho[1] * Jl.transpose() * Jl;
      sq += r.tail(offsetRows).squaredNorm() / (offsetWeight * offsetWeight) / offsetRows;
      delete cost;
    };
    for (const auto& m : planes) {
      const double w = std::sqrt(std::min(m.cluster->n, config.max_effective_points)) / config.plane_sigma_m;
      accumulate(planeCost(m), w, planeSq, 1);
    }
    for (const auto& m : lines) accumulate(lineCost(m, f), 1.0 / config.line_sigma_offset_m, lineSq, 2);
    f.diag.plane_residual_rms_m = planes.empty() ? 0.0 : std::sqrt(planeSq / planes.size());
    f.diag.line_residual_rms_m = lines.empty() ? 0.0 : std::sqrt(lineSq / lines.size());

    // Marginal information of position (rotation free) and of rotation (position free).
    const Eigen::Matrix3d Hpp = H.topLeftCorner<3, 3>(), Hrr = H.bottomRightCorner<3, 3>(), Hpr = H.topRightCorner<3, 3>();
    const double eps = 1e-9;
    const Eigen::Matrix3d Pp = Hpp - Hpr * (Hrr + eps * Eigen::Matrix3d::Identity()).inverse() * Hpr.transpose();
    const Eigen::Matrix3d Pr = Hrr - Hpr.transpose() * (Hpp + eps * Eigen::Matrix3d::Identity()).inverse() * Hpr;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> esp(0.5 * (Pp + Pp.transpose())), esr(0.5 * (Pr + Pr.transpose()));
    f.diag.position_information = esp.eigenvalues();
    f.diag.rotation_information = esr.eigenvalues();
    f.diag.weakest_direction_world = esp.eigenvectors().col(0);
    f.diag.degenerate = esp.eigenvalues()[0] < config.degenerate_position_information ||
                        esr.eigenvalues()[0] < config.degenerate_rotation_information;

    // The frame's LiDAR constraint with the weak directions removed (the IMU carries them).
    const double s = std::sqrt(config.degenerate_rotation_information / config.degenerate_position_information);
    Eigen::Matrix<double, 6, 1> d;
    d << 1, 1, 1, s, s, s;
    const Eigen::Matrix<double, 6, 6> Hs = d.cwiseInverse().asDiagonal() * H * d.cwiseInverse().asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(0.5 * (Hs + Hs.transpose()));
    Eigen::Matrix<double, 6, 1> ev = es.eigenvalues();
    for (int i = 0; i < 6; ++i)
      if (ev[i] < config.degenerate_position_information) ev[i] = 0.0;
    LidarPoseConstraint c;
    c.T_world_imu = f.T();
    Eigen::Matrix<double, 6, 6> Hc =
        d.asDiagonal() * (es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose()) * d.asDiagonal();
    // The floor: (H^-1 + S)^-1 = H (I + S H)^-1, defined also where H is singular.
    Eigen::Matrix<double, 6, 1> floorVar;
    const double fp = config.lidar_sigma_floor_m * config.lidar_sigma_floor_m;
    const double fr = config.lidar_sigma_floor_rad * config.lidar_sigma_floor_rad;
    floorVar << fp, fp, fp, fr, fr, fr;
    if (fp > 0 || fr > 0) {
      const Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Identity() + floorVar.asDiagonal() * Hc;
      Hc = Hc * M.inverse();
      Hc = 0.5 * (Hc + Hc.transpose()).eval();
    }
    if (!config.lidar_constrains_tilt) {
      // Leave roll and pitch (rotation about the world's horizontal axes) to gravity: the Schur
      // complement that marginalises them out of the constraint.
      const int keep[4] = {0, 1, 2, 5}, drop[2] = {3, 4};
      Eigen::Matrix4d A;
      Eigen::Matrix<double, 4, 2> B;
      Eigen::Matrix2d C;
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) A(i, j) = Hc(keep[i], keep[j]);
        for (int j = 0; j < 2; ++j) B(i, j) = Hc(keep[i], drop[j]);
      }
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) C(i, j) = Hc(drop[i], drop[j]);
      // C's pseudo-inverse: with the weak directions removed, roll and pitch may carry nothing
      // (C singular: a plain inverse of C + 1e-12 I gave inf and NaN information, seen on a frame
      // with one line and no planes).
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> ec(0.5 * (C + C.transpose()));
      const double tol = 1e-12 * std::max(1.0, ec.eigenvalues().cwiseAbs().maxCoeff());
      const Eigen::Vector2d ci = (ec.eigenvalues().array() > tol).select(ec.eigenvalues().cwiseInverse(), 0.0);
      const Eigen::Matrix2d Cinv = ec.eigenvectors() * ci.asDiagonal() * ec.eigenvectors().transpose();
      const Eigen::Matrix4d S = A - B * Cinv * B.transpose();
      Hc.setZero();
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) Hc(keep[i], keep[j]) = S(i, j);
    }
    c.information = Hc;
    f.lidar = c;
    if (planes.empty() && lines.empty()) f.lidar.reset();
  }

  LioOutput output(Frame& f) {
    LioOutput o;
    o.state = f.state();
    o.diagnostics = f.diag;
    if (f.lidar) o.lidar = *f.lidar;
    o.imu_from_previous = std::move(f.imu);
    o.rail_left = std::move(f.rail_left);
    o.rail_right = std::move(f.rail_right);
    o.features = std::move(f.features);
    return o;
  }

  std::vector<LioOutput> marginalizeIfFull() {
    std::vector<LioOutput> out;
    while (static_cast<int>(window.size()) > config.window_frames) {
      Frame& a = *window[0];
      Frame& b = *window[1];
      std::vector<std::unique_ptr<ceres::CostFunction>> costs;
      std::vector<LinearisedFactor> factors;
      costs.emplace_back(makeStatePriorCost(prior));
      factors.push_back({costs.back().get(), nullptr, {{a.pose, 0, true}, {a.sb, 0, false}}});
      costs.emplace_back(makeImuCost(b.pre.get(), b.g_world));
      factors.push_back({costs.back().get(), nullptr, {{a.pose, 0, true}, {a.sb, 0, false}, {b.pose, 1, true}, {b.sb, 1, false}}});
      if (a.lidar) {
        costs.emplace_back(makePosePriorCost(a.lidar->T_world_imu, sqrtInformation(a.lidar->information)));
        factors.push_back({costs.back().get(), nullptr, {{a.pose, 0, true}}});
      }
      prior = marginalizeOldest(factors, b.pose, b.sb);
      // Fading memory (see LioConfig::prior_decay).
      if (config.prior_decay < 1.0) {
        const double k = std::sqrt(std::max(0.0, config.prior_decay));
        prior.J0 *= k;
        prior.r0 *= k;
      }
      const Eigen::Isometry3d Ta = a.T();
      const bool moved = !lastInserted ||
                         (Ta.translation() - lastInserted->translation()).norm() > config.map_insert_distance_m ||
                         Eigen::AngleAxisd(lastInserted->linear().transpose() * Ta.linear()).angle() >
                             config.map_insert_angle_deg * M_PI / 180.0;
      if (moved) {
        map.addFrame(a.features, Ta);
        lastInserted = Ta;
      }
      out.push_back(output(a));
      window.pop_front();
    }
    return out;
  }
};

LioEstimator::LioEstimator(const LioConfig& config, const imu::ImuNoise& noise, const imu::EarthModel& earth,
                           const Eigen::Isometry3d& T_imu_lidar)
    : impl_(new Impl(config, noise, earth, T_imu_lidar)) {}

LioEstimator::~LioEstimator() = default;

void LioEstimator::initialize(const ImuState& start, const StateSigmas& s) {
  auto f = std::make_unique<Frame>();
  f->setState(start);
  f->diag.t_s = start.t_s;
  impl_->prior = startPrior(*f, s);
  impl_->window.clear();
  impl_->window.push_back(std::move(f));
}

void LioEstimator::addImu(const imu::ImuMeasurement& m) {
  if (!impl_->imu.empty() && m.t_s <= impl_->imu.back().t_s) return;  // the stream is strictly increasing
  impl_->imu.push_back(m);
}

void LioEstimator::setPosePrior(const LidarPoseConstraint& prior) { impl_->posePrior = prior; }

std::vector<LioOutput> LioEstimator::addFrame(std::size_t frame_index, double t_start_s, double t_end_s,
                                              const std::vector<Eigen::Vector3f>& points_lidar,
                                              const std::vector<float>& t_rel_s) {
  Impl& I = *impl_;
  const auto t0 = Clock::now();
  Frame& last = *I.window.back();
  const bool first = I.window.size() == 1 && !last.pre && last.index == kNoFrame && std::abs(last.t_s - t_end_s) < 1e-6;
  Frame* fp = &last;
  std::unique_ptr<Frame> fresh;
  std::vector<Eigen::Vector3f> pts = points_lidar;
  std::vector<float> age(t_rel_s.size());
  for (std::size_t i = 0; i < age.size(); ++i) age[i] = static_cast<float>(t_end_s - t_start_s - t_rel_s[i]);
  DeskewMotion deskew;
  const auto tDeskew = Clock::now();
  if (first) {
    // The start state is this frame's end; the vehicle is at rest, so the points need no de-skew.
    for (auto& p : pts) p = (I.T_imu_lidar * p.cast<double>()).cast<float>();
    const ImuState s = last.state();
    deskew = {s.T_world_imu.linear().transpose() * s.v_world, s.gyro_bias};
  } else {
    fresh = std::make_unique<Frame>();
    fp = fresh.get();
    const ImuState s = last.state();
    std::vector<imu::ImuMeasurement> slice = imuSlice(I.imu, last.t_s, t_end_s);
    removeEarthRate(slice, I.earth, s.T_world_imu.linear(), s.v_world);
    fp->g_world = I.earth.gravity_world(s.T_world_imu.translation());
    imu::NavState nav;
    nav.t_s = last.t_s;
    nav.R_world_imu = s.T_world_imu.linear();
    nav.p_world_imu = s.T_world_imu.translation();
    nav.v_world = s.v_world;
    imu::ImuPropagator prop(nav, s.accel_bias, s.gyro_bias, fp->g_world);
    fp->pre = std::make_unique<imu::ImuPreintegrator>(s.accel_bias, s.gyro_bias, I.noise);
    for (const auto& m : slice) {
      prop.integrate(m);
      fp->pre->integrate(m);
    }
    const imu::NavState end = prop.stateAt(t_end_s);
    ImuState pred = s;
    pred.t_s = t_end_s;
    pred.T_world_imu = end.T_world_imu();
    pred.v_world = end.v_world;
    fp->setState(pred);
    fp->imu = std::move(slice);
    lidar::deskewPoints(prop, I.T_imu_lidar, t_start_s, t_end_s, t_rel_s, pts, {I.config.deskew_step_s});
    deskew = {pred.T_world_imu.linear().transpose() * pred.v_world, s.gyro_bias};
    for (auto& p : pts) p = (I.T_imu_lidar * p.cast<double>()).cast<float>();
    // Raw IMU before the new state is no longer needed.
    auto keep = std::lower_bound(I.imu.begin(), I.imu.end(), t_end_s,
                                 [](const imu::ImuMeasurement& m, double t) { return m.t_s < t; });
    if (keep != I.imu.begin()) I.imu.erase(I.imu.begin(), keep - 1);
  }
  Frame& f = *fp;
  f.index = frame_index;
  f.t_s = t_end_s;
  f.diag = {};
  f.diag.t_s = t_end_s;
  f.diag.frame_index = frame_index;
  f.diag.points = pts.size();
  f.diag.time_deskew_ms = msSince(tDeskew);

  const auto tFeatures = Clock::now();
  std::vector<std::uint8_t> kind(pts.size(), 0);
  if (I.config.use_rails) {
    const lidar::RailTrack rails = lidar::extractRailTrack(pts, I.config.rails, frame_index + 1);
    for (auto i : rails.left.indices) kind[i] = static_cast<std::uint8_t>(LineKind::kRailLeft);
    for (auto i : rails.right.indices) kind[i] = static_cast<std::uint8_t>(LineKind::kRailRight);
    f.rail_left.assign(rails.left.indices.begin(), rails.left.indices.end());
    f.rail_right.assign(rails.right.indices.begin(), rails.right.indices.end());
    f.diag.rail_left_found = rails.left.found;
    f.diag.rail_right_found = rails.right.found;
    f.diag.rail_left_length_m = rails.left.length_m;
    f.diag.rail_right_length_m = rails.right.length_m;
  }
  f.features = buildFrameFeatures(pts, kind, f.T(), I.T_imu_lidar.translation(), I.config.features, age);
  f.features.deskew = deskew;
  if (I.config.use_edges) {
    const DirectionAges ages(pts, age, I.T_imu_lidar.translation());
    for (const auto& e : lidar::extractEdges(pts, kind, I.config.edges, frame_index + 1)) {
      EdgeObservation o;
      o.length_m = e.length_m;
      const int n = std::max(2, static_cast<int>(e.length_m / 0.02));
      for (int k = 0; k <= n; ++k) o.cluster_imu.add(e.point + (k / double(n) - 0.5) * e.length_m * e.direction);
      o.cluster_imu.sum_age_s = o.cluster_imu.n * ages.ageAt(e.point);
      f.features.edges.push_back(o);
    }
    f.diag.edge_lines = f.features.edges.size();
  }
  f.diag.plane_voxels = f.features.plane_voxels;
  f.diag.planes = f.features.planes.size();
  for (const auto& l : f.features.lines) (l.kind == LineKind::kEdge ? f.diag.edge_lines : f.diag.rail_lines)++;
  f.diag.time_features_ms = msSince(tFeatures);

  if (fresh) I.window.push_back(std::move(fresh));
  Frame& newest = *I.window.back();

  std::vector<PlaneMatch> planes;
  std::vector<LineMatch> lines;
  double tMatch = 0.0, tSolve = 0.0;
  int iterations = 0;
  const Eigen::Isometry3d predicted = newest.T();
  for (int round = 0; round < std::max(1, I.config.match_rounds); ++round) {
    const auto tm = Clock::now();
    I.match(newest, planes, lines);
    tMatch += msSince(tm);
    if (planes.empty() && lines.empty()) break;
    const Eigen::Vector3d before = newest.T().translation();
    const auto ts = Clock::now();
    iterations += I.registerFrame(newest, predicted, planes, lines);
    tSolve += msSince(ts);
    if ((newest.T().translation() - before).norm() < I.config.rematch_motion_m) break;
  }
  newest.diag.plane_matches = planes.size();
  newest.diag.line_matches = lines.size();
  I.analyse(newest, planes, lines);
  {
    const auto ts = Clock::now();
    if (I.window.size() > 1) iterations += I.solveWindow();
    tSolve += msSince(ts);
  }
  I.posePrior.reset();
  repropagateIfBiasesMoved(I.window);
  // Edges join the map at once: the LiDAR sees them only from 3 to about 12 m ahead, so by the
  // time a frame leaves the window its edges are out of sight (planes far ahead are not).
  I.map.addEdges(newest.features.edges, newest.T());
  newest.diag.iterations = iterations;
  newest.diag.time_match_ms = tMatch;
  newest.diag.time_solve_ms = tSolve;
  newest.diag.map_plane_voxels = I.map.planeVoxels();
  newest.diag.map_line_voxels = I.map.lineVoxels();

  std::vector<LioOutput> out = I.marginalizeIfFull();
  if (++I.framesSinceCleanup >= 10) {
    I.map.removeFarFrom(newest.T().translation(), I.config.map_radius_m);
    I.framesSinceCleanup = 0;
  }
  newest.diag.time_total_ms = msSince(t0);
  I.lastDiag = newest.diag;
  return out;
}

std::vector<LioOutput> LioEstimator::flush() {
  std::vector<LioOutput> out;
  for (auto& f : impl_->window) out.push_back(impl_->output(*f));
  impl_->window.clear();
  return out;
}

ImuState LioEstimator::latest() const { return impl_->window.back()->state(); }

const LioDiagnostics& LioEstimator::latestDiagnostics() const { return impl_->lastDiag; }

}  // namespace metroloc::odometry
