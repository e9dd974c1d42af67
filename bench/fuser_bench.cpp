// The IMU odometry update of the fused mode (ImuCentricFuser::addState: a new state, the window
// solve, the marginalization of the oldest state) as the fused stage drives it: states at 10 Hz on
// the simulated curved test line with 200 Hz IMU readings, and at each state the stage's
// constraints with the default configuration (LIO relative poses from each of the last 9 states,
// from noisy absolute poses with their information; one VIO relative pose from the previous state).
// The paper's IMUODOM column (Table III) is 0.5 ms.
#include <benchmark/benchmark.h>

#include <deque>
#include <random>

#include "imu/imu_fixture.h"
#include "odometry/imu_centric_fuser.h"

using namespace metroloc;
using namespace metroloc::odometry;

namespace {

// A pose with noise of the given sigmas (position metres, rotation radians), seeded.
Eigen::Isometry3d noisy(const Eigen::Isometry3d& T, double sigma_m, double sigma_rad, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d dp(n(rng), n(rng), n(rng)), dr(n(rng), n(rng), n(rng));
  Eigen::Isometry3d out = T;
  out.translation() += sigma_m * dp;
  out.linear() = Eigen::AngleAxisd((sigma_rad * dr).norm(), (dr.norm() > 0 ? dr.normalized() : Eigen::Vector3d::UnitX()))
                     .toRotationMatrix() *
                 T.linear();
  return out;
}

struct StateInput {
  double t_s;
  std::vector<RelativePoseConstraint> constraints;
};

// States every 0.1 s over [t0, t1] with the fused stage's default constraints.
std::vector<StateInput> stageInputs(const imu::testing::ImuRun& run, double t0, double t1, int span) {
  const FusedConfig cfg;
  std::mt19937 rng(7);
  Matrix6d info = Matrix6d::Zero();
  info.diagonal() << 1 / 9e-6, 1 / 9e-6, 1 / 9e-6, 1 / 2.5e-7, 1 / 2.5e-7, 1 / 2.5e-7;  // 3 mm, 0.5 mrad
  std::deque<std::pair<double, Eigen::Isometry3d>> lio;  // the last `span` LIO poses
  lio.emplace_back(t0, noisy(run.pose(t0), 0.003, 0.0005, rng));
  std::vector<StateInput> out;
  for (int k = 1; t0 + 0.1 * k <= t1 + 1e-9; ++k) {
    const double t = t0 + 0.1 * k, tp = t - 0.1;
    StateInput in{t, {}};
    const Eigen::Isometry3d Tl = noisy(run.pose(t), 0.003, 0.0005, rng);
    for (const auto& [ts, Ts] : lio)
      in.constraints.push_back(relativeFromAbsolute(kSensorLio, ts, Ts, info, t, Tl, info,
                                                    cfg.lio_relative_variance_share, cfg.lio_sigma_floor_m,
                                                    cfg.lio_sigma_floor_rad, cfg.lio_correlated_errors));
    const double dist = (run.pose(t).translation() - run.pose(tp).translation()).norm();
    in.constraints.push_back(relativeWithSigmas(kSensorVio, tp, noisy(run.pose(tp), 0.003, 0.001, rng), t,
                                                noisy(run.pose(t), 0.003, 0.001, rng),
                                                cfg.vio_sigma_m + cfg.vio_sigma_per_m * dist, cfg.vio_sigma_rad));
    lio.emplace_back(t, Tl);
    while (static_cast<int>(lio.size()) > span) lio.pop_front();
    out.push_back(std::move(in));
  }
  return out;
}

// Arg: the LIO span (1: consecutive states only; 9: the default).
void BM_FuserAddState(benchmark::State& state) {
  const imu::testing::ImuRun run;
  const imu::EarthModel earth(30.5, 114.3, 20.0, false, false);
  const double t0 = 20.0, t1 = 50.0;
  const std::vector<imu::ImuMeasurement> imu = run.readings(t0 - 0.1, t1 + 0.1, 1e-4, 1e-3);
  const std::vector<StateInput> inputs = stageInputs(run, t0, t1, static_cast<int>(state.range(0)));
  std::unique_ptr<ImuCentricFuser> fuser;
  std::size_t next = inputs.size();
  double solveMs = 0, margMs = 0, iterations = 0;
  std::size_t outputs = 0;
  auto restart = [&] {
    fuser = std::make_unique<ImuCentricFuser>(FusedConfig{}, imu::ImuNoise{}, earth);
    ImuState start;
    start.t_s = t0;
    start.T_world_imu = run.pose(t0);
    start.v_world = run.traj.at(t0).v_world;
    fuser->initialize(start, StateSigmas{});
    for (const auto& m : imu) fuser->addImu(m);
    // Fill the window first: the steady state is a full window.
    for (next = 0; next < 12; ++next) fuser->addState(inputs[next].t_s, inputs[next].constraints);
  };
  for (auto _ : state) {
    if (next >= inputs.size()) {
      state.PauseTiming();
      restart();
      state.ResumeTiming();
    }
    const StateInput& in = inputs[next++];
    for (const FusedOutput& o : fuser->addState(in.t_s, in.constraints)) {
      solveMs += o.diagnostics.time_solve_ms, margMs += o.diagnostics.time_marginalize_ms;
      iterations += o.diagnostics.iterations;
      ++outputs;
    }
  }
  if (outputs > 0) {
    state.counters["solve_ms"] = solveMs / outputs;
    state.counters["marginalize_ms"] = margMs / outputs;
    state.counters["iterations"] = iterations / outputs;
  }
}
BENCHMARK(BM_FuserAddState)->Arg(1)->Arg(9)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
