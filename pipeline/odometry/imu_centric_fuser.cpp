#include "odometry/imu_centric_fuser.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <vector>

#include "imu/imu_factor.h"  // makePoseManifold
#include "imu/imu_preintegrator.h"
#include "odometry/dense_window_solver.h"
#include "odometry/imu_step.h"
#include "odometry/odometry_costs.h"
#include "odometry/state_blocks.h"
#include "odometry/state_prior.h"
#include "odometry/window_prior.h"

namespace metroloc::odometry {

namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A constraint with the square root of its information, taken once (every solve uses it).
struct StoredConstraint : RelativePoseConstraint {
  Matrix6d sqrt_information;
  explicit StoredConstraint(const RelativePoseConstraint& c)
      : RelativePoseConstraint(c), sqrt_information(sqrtInformation(c.information)) {}
};

struct Node : StateBlocks {
  std::unique_ptr<imu::ImuPreintegrator> pre;  // from the previous node to this one
  Eigen::Vector3d g_world = Eigen::Vector3d(0, 0, -9.80665);
  std::vector<imu::ImuMeasurement> imu;        // Earth rate removed, from the previous node
  std::vector<StoredConstraint> constraints;  // ending here
  bool standstill = false;                     // a zero-velocity factor on this node
  FusedDiagnostics diag;
};

// A pose's information split into what it knows and what it does not ([position, rotation]):
// the symmetric square root of the covariance of the directions with information (zero in the
// others), and the directions without (eigenvalue below 1e-4: a degenerate direction the LIO
// removed, or the tilt it leaves to gravity).
struct InformedCovariance {
  Matrix6d sqrt_covariance = Matrix6d::Zero();
  std::vector<Eigen::Matrix<double, 6, 1>> uninformed;
};
InformedCovariance informedCovarianceOf(const Matrix6d& information) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(0.5 * (information + information.transpose()));
  InformedCovariance c;
  Eigen::Matrix<double, 6, 1> s;
  for (int i = 0; i < 6; ++i) {
    const bool informed = es.eigenvalues()[i] > 1e-4;
    s[i] = informed ? 1.0 / std::sqrt(es.eigenvalues()[i]) : 0.0;
    if (!informed) c.uninformed.push_back(es.eigenvectors().col(i));
  }
  c.sqrt_covariance = es.eigenvectors() * s.asDiagonal() * es.eigenvectors().transpose();
  return c;
}

Matrix6d informationOf(const Matrix6d& covariance) {
  const Matrix6d S = 0.5 * (covariance + covariance.transpose());
  Matrix6d info = S.ldlt().solve(Matrix6d::Identity());
  return 0.5 * (info + info.transpose());
}

}  // namespace

RelativePoseConstraint relativeFromAbsolute(std::uint8_t sensor, double t_i_s, const Eigen::Isometry3d& T_i,
                                            const Matrix6d& H_i, double t_j_s, const Eigen::Isometry3d& T_j,
                                            const Matrix6d& H_j, double share, double floor_m, double floor_rad,
                                            bool correlated) {
  RelativePoseConstraint c;
  c.sensor = sensor;
  c.t_from_s = t_i_s, c.t_to_s = t_j_s;
  c.T_from_to = T_i.inverse() * T_j;
  // The residual's translation is in frame i, its rotation in frame j (relative_pose_factor.h):
  // a world-frame error of either pose maps by R_i^T (translation) and R_j^T (rotation). The lever
  // of frame i's rotation error on the translation is left out (a mrad over the 0.5 m between two
  // frames is half a millimetre, and the tilt that the LiDAR leaves to gravity would otherwise
  // spoil the vertical).
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = T_i.linear().transpose();
  A.bottomRightCorner<3, 3>() = T_j.linear().transpose();
  const InformedCovariance I_i = informedCovarianceOf(H_i), I_j = informedCovarianceOf(H_j);
  const Matrix6d S_i = A * I_i.sqrt_covariance * A.transpose(), S_j = A * I_j.sqrt_covariance * A.transpose();
  Matrix6d cov = share * (S_i * S_i + S_j * S_j);
  if (correlated) {
    // Errors with correlation 1 - share and unequal sizes: e = S (sqrt(1-share) z + sqrt(share) u),
    // S the symmetric square root of the covariance, z common to both frames. Their difference
    // keeps (1 - share) (S_j - S_i)^2 of the common part: where the map under the LiDAR changes
    // and one frame is constrained five times better than the other, their errors cannot cancel.
    const Matrix6d D = S_j - S_i;
    cov += (1.0 - share) * D * D;
  }
  Eigen::Matrix<double, 6, 1> floorVar;
  floorVar << floor_m * floor_m, floor_m * floor_m, floor_m * floor_m, floor_rad * floor_rad, floor_rad * floor_rad,
      floor_rad * floor_rad;
  cov += floorVar.asDiagonal();
  Matrix6d info = informationOf(cov);
  // What either frame does not know, the relative motion does not either: those directions are
  // marginalised out of the information. Nearly parallel directions of the two frames (a tunnel's
  // axis that turns by 0.01 rad between them) are one direction: a stand-in variance for each
  // (1e6 in both, as before session 14) left a difference across them that took the across-track
  // information from millions to about 2 /m^2.
  Matrix6d M = Matrix6d::Zero();
  for (const auto* I : {&I_i, &I_j})
    for (const auto& n : I->uninformed) M += (A * n) * (A * n).transpose();
  Eigen::SelfAdjointEigenSolver<Matrix6d> em(M);
  for (int k = 0; k < 6; ++k) {
    if (em.eigenvalues()[k] < 0.1) continue;  // 1 - cos 26 degrees: one direction, not two
    const Eigen::Matrix<double, 6, 1> u = em.eigenvectors().col(k), Hu = info * u;
    const double uHu = u.dot(Hu);
    if (uHu > 0) info -= Hu * Hu.transpose() / uHu;
  }
  c.information = 0.5 * (info + info.transpose());
  return c;
}

RelativePoseConstraint relativeWithSigmas(std::uint8_t sensor, double t_i_s, const Eigen::Isometry3d& T_i,
                                          double t_j_s, const Eigen::Isometry3d& T_j, double sigma_m, double sigma_rad) {
  RelativePoseConstraint c;
  c.sensor = sensor;
  c.t_from_s = t_i_s, c.t_to_s = t_j_s;
  c.T_from_to = T_i.inverse() * T_j;
  Eigen::Matrix<double, 6, 1> info;
  const double ip = 1.0 / (sigma_m * sigma_m), ir = 1.0 / (sigma_rad * sigma_rad);
  info << ip, ip, ip, ir, ir, ir;
  c.information = info.asDiagonal();
  return c;
}

struct ImuCentricFuser::Impl {
  FusedConfig config;
  imu::ImuNoise noise;
  imu::EarthModel earth;
  std::vector<imu::ImuMeasurement> imu;  // raw, from the newest node on
  std::deque<std::unique_ptr<Node>> window;
  MarginalPrior prior;

  Impl(const FusedConfig& c, const imu::ImuNoise& n, const imu::EarthModel& e) : config(c), noise(n), earth(e) {}

  Node* nodeAt(double t_s) {
    for (auto& n : window)
      if (std::abs(n->t_s - t_s) < 1e-6) return n.get();
    return nullptr;
  }

  std::vector<double*> priorBlocks() const {
    std::vector<double*> blocks;
    for (const auto& b : prior.blocks) blocks.push_back(b.values);
    return blocks;
  }

  int solve() { return config.dense_solver ? solveDense() : solveCeres(); }

  DenseWindowSolver solver;  // its workspaces kept from one state to the next

  int solveDense() {
    solver.clear();
    for (auto& n : window) {
      solver.addPoseBlock(n->pose);
      solver.addEuclideanBlock(n->sb, 9);
    }
    if (!prior.empty()) solver.setPrior(&prior);
    for (std::size_t k = 1; k < window.size(); ++k) {
      Node& a = *window[k - 1];
      Node& b = *window[k];
      solver.addFactor(makeImuCost(b.pre.get(), b.g_world), {a.pose, a.sb, b.pose, b.sb});
      if (b.standstill) solver.addFactor(makeZeroVelocityCost(config.standstill_velocity_sigma_m_s), {b.sb});
      for (const auto& c : b.constraints)
        if (Node* from = nodeAt(c.t_from_s))
          solver.addFactor(makeRelativePoseCost(c.T_from_to, c.sqrt_information), {from->pose, b.pose});
    }
    return solver.solve(config.max_iterations, config.initial_trust_region).iterations;
  }

  int solveCeres() {
    ceres::Problem problem;
    for (auto& n : window) {
      problem.AddParameterBlock(n->pose, 7, imu::makePoseManifold());
      problem.AddParameterBlock(n->sb, 9);
    }
    if (!prior.empty()) problem.AddResidualBlock(makeMarginalPriorCost(prior), nullptr, priorBlocks());
    for (std::size_t k = 1; k < window.size(); ++k) {
      Node& a = *window[k - 1];
      Node& b = *window[k];
      problem.AddResidualBlock(makeImuCost(b.pre.get(), b.g_world), nullptr, a.pose, a.sb, b.pose, b.sb);
      if (b.standstill) problem.AddResidualBlock(makeZeroVelocityCost(config.standstill_velocity_sigma_m_s), nullptr, b.sb);
      for (const auto& c : b.constraints)
        if (Node* from = nodeAt(c.t_from_s))
          problem.AddResidualBlock(makeRelativePoseCost(c.T_from_to, c.sqrt_information), nullptr,
                                   from->pose, b.pose);
    }
    ceres::Solver::Options options;
    options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;  // a chain of states: banded
    options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    // The window starts at the last solution and the new state's IMU prediction, where the problem
    // is nearly linear: a Gauss-Newton step is right, and LM's default damping (a trust region of
    // 1e4) would spread it over five or six iterations (bench/fuser_bench.cpp). A failed step
    // still shrinks the region. FusedConfig::initial_trust_region.
    options.initial_trust_region_radius = config.initial_trust_region;
    options.max_num_iterations = config.max_iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    return static_cast<int>(summary.iterations.size());
  }

  // The consistency gate (FusedConfig::vio_gate_chi2) on the VIO constraints ending at n, at the
  // window's solution: drops those over it, sets n's sensor bits from what is left; true if any
  // was dropped.
  bool gateVio(Node& n) {
    n.diag.sensors = 0;
    auto& cs = n.constraints;
    const std::size_t before = cs.size();
    cs.erase(std::remove_if(cs.begin(), cs.end(),
                            [&](const StoredConstraint& c) {
                              if (c.sensor != kSensorVio) return false;
                              Node* from = nodeAt(c.t_from_s);
                              if (!from) return false;
                              const std::unique_ptr<ceres::CostFunction> cost(
                                  makeRelativePoseCost(c.T_from_to, c.sqrt_information));
                              const double* params[2] = {from->pose, n.pose};
                              Eigen::Matrix<double, 6, 1> r;
                              if (!cost->Evaluate(params, r.data(), nullptr)) return false;
                              const double chi2 = r.squaredNorm();
                              n.diag.vio_chi2 = std::max(n.diag.vio_chi2, chi2);
                              return config.vio_gate_chi2 > 0 && !(chi2 <= config.vio_gate_chi2);
                            }),
             cs.end());
    for (const auto& c : cs) n.diag.sensors |= c.sensor;
    if (n.standstill) n.diag.sensors |= kSensorStandstill;
    n.diag.vio_rejected = static_cast<int>(before - cs.size());
    return cs.size() != before;
  }

  FusedOutput output(Node& n) {
    FusedOutput o;
    o.state = n.state();
    o.diagnostics = n.diag;
    o.imu_from_previous = std::move(n.imu);
    return o;
  }

  std::vector<FusedOutput> marginalizeIfFull() {
    std::vector<FusedOutput> out;
    while (static_cast<int>(window.size()) > std::max(2, config.window_states)) {
      const auto t0 = Clock::now();
      Node& a = *window[0];
      std::vector<std::unique_ptr<ceres::CostFunction>> costs;
      std::vector<MarginalizationFactor> factors;
      // Ceres's solver needs the prior as a cost (its square root); the dense one takes H and g.
      if (!prior.empty() && !config.dense_solver) {
        costs.emplace_back(makeMarginalPriorCost(prior));
        factors.push_back({costs.back().get(), nullptr, priorBlocks()});
      }
      Node& b = *window[1];
      costs.emplace_back(makeImuCost(b.pre.get(), b.g_world));
      factors.push_back({costs.back().get(), nullptr, {a.pose, a.sb, b.pose, b.sb}});
      if (a.standstill) {  // its information stays in the prior
        costs.emplace_back(makeZeroVelocityCost(config.standstill_velocity_sigma_m_s));
        factors.push_back({costs.back().get(), nullptr, {a.sb}});
      }
      for (std::size_t k = 1; k < window.size(); ++k)
        for (const auto& c : window[k]->constraints)
          if (std::abs(c.t_from_s - a.t_s) < 1e-6) {
            costs.emplace_back(makeRelativePoseCost(c.T_from_to, c.sqrt_information));
            factors.push_back({costs.back().get(), nullptr, {a.pose, window[k]->pose}});
          }
      prior = config.dense_solver ? marginalize(factors, {a.pose, a.sb}, prior.empty() ? nullptr : &prior, false)
                                  : marginalize(factors, {a.pose, a.sb});
      for (std::size_t k = 1; k < window.size(); ++k) {
        auto& cs = window[k]->constraints;
        cs.erase(std::remove_if(cs.begin(), cs.end(),
                                [&](const StoredConstraint& c) { return std::abs(c.t_from_s - a.t_s) < 1e-6; }),
                 cs.end());
      }
      window[1]->diag.time_marginalize_ms += msSince(t0);
      out.push_back(output(a));
      window.pop_front();
    }
    return out;
  }
};

ImuCentricFuser::ImuCentricFuser(const FusedConfig& config, const imu::ImuNoise& noise, const imu::EarthModel& earth)
    : impl_(new Impl(config, noise, earth)) {}

ImuCentricFuser::~ImuCentricFuser() = default;

void ImuCentricFuser::initialize(const ImuState& start, const StateSigmas& s) {
  auto n = std::make_unique<Node>();
  n->setState(start);
  n->diag.t_s = start.t_s;
  impl_->window.clear();
  impl_->prior = marginalPriorOf(startPrior(*n, s), n->pose, n->sb);
  impl_->window.push_back(std::move(n));
}

void ImuCentricFuser::addImu(const imu::ImuMeasurement& m) {
  if (!impl_->imu.empty() && m.t_s <= impl_->imu.back().t_s) return;
  impl_->imu.push_back(m);
}

std::vector<FusedOutput> ImuCentricFuser::addState(double t_s, const std::vector<RelativePoseConstraint>& constraints,
                                                   bool standstill) {
  Impl& I = *impl_;
  const Node& last = *I.window.back();
  if (t_s <= last.t_s + 1e-9) return {};
  const auto t0 = Clock::now();
  ImuStep step = imuStep(I.imu, I.earth, I.noise, last.state(), t_s);
  auto n = std::make_unique<Node>();
  n->setState(step.predicted);
  n->pre = std::move(step.preintegrator);
  n->g_world = step.g_world;
  n->imu = std::move(step.slice);
  n->diag.t_s = t_s;
  n->standstill = standstill;
  if (standstill) n->diag.sensors |= kSensorStandstill;
  for (const auto& c : constraints)
    if (std::abs(c.t_to_s - t_s) < 1e-6 && I.nodeAt(c.t_from_s)) {
      n->constraints.emplace_back(c);
      n->diag.sensors |= c.sensor;
    }
  Node& fresh = *n;
  I.window.push_back(std::move(n));
  const StateBlocks& oldest = *I.window.front();
  const Eigen::Vector3d p_oldest(oldest.pose[0], oldest.pose[1], oldest.pose[2]);
  const double yaw_oldest = yawOf(oldest);
  fresh.diag.iterations = I.solve();
  if (I.gateVio(fresh)) fresh.diag.iterations += I.solve();
  if (I.config.hold_gauge) restoreOldestPositionAndYaw(I.window, p_oldest, yaw_oldest);
  repropagateIfBiasesMoved(I.window);
  fresh.diag.time_solve_ms = msSince(t0);
  // Raw IMU before the newest node is no longer needed (predictions start there).
  auto keep = std::lower_bound(I.imu.begin(), I.imu.end(), t_s,
                               [](const imu::ImuMeasurement& m, double t) { return m.t_s < t; });
  if (keep != I.imu.begin()) I.imu.erase(I.imu.begin(), keep - 1);
  return I.marginalizeIfFull();
}

std::vector<FusedOutput> ImuCentricFuser::flush() {
  std::vector<FusedOutput> out;
  for (auto& n : impl_->window) out.push_back(impl_->output(*n));
  impl_->window.clear();
  return out;
}

ImuState ImuCentricFuser::newest() const { return impl_->window.back()->state(); }

FusedDiagnostics ImuCentricFuser::newestDiagnostics() const { return impl_->window.back()->diag; }

ImuPrediction ImuCentricFuser::predict(double t_s) const {
  const Impl& I = *impl_;
  const ImuState from = I.window.back()->state();
  ImuPrediction p;
  p.t_from_s = from.t_s;
  if (t_s <= from.t_s) {
    p.state = from;
    return p;
  }
  const ImuStep step = imuStep(I.imu, I.earth, I.noise, from, t_s);
  p.state = step.predicted;
  // Preintegration covariance of [dtheta (right, frame j), dv, dp (frame i)] to the world frame,
  // plus the newest state's velocity uncertainty over the interval.
  const Eigen::Matrix<double, 9, 9>& C = step.preintegrator->covariance();
  const Eigen::Matrix3d Ri = from.T_world_imu.linear(), Rj = p.state.T_world_imu.linear();
  const double dt = t_s - from.t_s, sv = I.config.prediction_velocity_sigma_m_s * dt;
  p.covariance.topLeftCorner<3, 3>() = Ri * C.block<3, 3>(6, 6) * Ri.transpose() + sv * sv * Eigen::Matrix3d::Identity();
  p.covariance.bottomRightCorner<3, 3>() = Rj * C.block<3, 3>(0, 0) * Rj.transpose();
  p.covariance.topRightCorner<3, 3>() = Ri * C.block<3, 3>(6, 0) * Rj.transpose();
  p.covariance.bottomLeftCorner<3, 3>() = p.covariance.topRightCorner<3, 3>().transpose();
  return p;
}

}  // namespace metroloc::odometry
