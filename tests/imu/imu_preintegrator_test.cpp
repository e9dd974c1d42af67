#include "imu/imu_preintegrator.h"

#include <gtest/gtest.h>

#include "geometry/so3.h"
#include "imu/imu_fixture.h"

namespace metroloc::imu {
namespace {

using testing::ImuRun;

ImuPreintegrator integrate(const std::vector<ImuMeasurement>& ms, const Eigen::Vector3d& ba = Eigen::Vector3d::Zero(),
                           const Eigen::Vector3d& bg = Eigen::Vector3d::Zero()) {
  ImuPreintegrator pre(ba, bg, ImuNoise{});
  for (const auto& m : ms) pre.integrate(m);
  return pre;
}

TEST(ImuPreintegrator, PredictsTheTrueMotionFromErrorFreeReadings) {
  const ImuRun run;
  for (double t0 : {2.0, 12.0, 21.5, 30.0, 44.0}) {
    for (double span : {0.1, 1.0, 3.0}) {
      const auto pre = integrate(run.readings(t0, t0 + span));
      const auto a = run.traj.at(t0), b = run.traj.at(t0 + span);
      Eigen::Matrix3d R;
      Eigen::Vector3d p, v;
      pre.predict(a.R_world_imu, a.p_world_imu, a.v_world, run.g, R, p, v);
      EXPECT_NEAR(pre.dt_s(), span, 1e-9);
      EXPECT_LT((p - b.p_world_imu).norm(), 2e-3 * span) << t0 << " " << span;
      EXPECT_LT((v - b.v_world).norm(), 2e-3 * span) << t0 << " " << span;
      EXPECT_LT(geometry::logSO3(R.transpose() * b.R_world_imu).norm(), 2e-5 * span) << t0 << " " << span;
    }
  }
}

TEST(ImuPreintegrator, BiasJacobiansPredictARepropagation) {
  const ImuRun run;
  const auto ms = run.readings(20.0, 22.0);
  const auto pre = integrate(ms);
  const Eigen::Vector3d dba(0.02, -0.015, 0.01), dbg(0.002, 0.001, -0.0015);
  auto again = pre;
  again.repropagate(dba, dbg);
  // First order: the corrected motion is far closer to the repropagated one than the uncorrected.
  const double errP = (pre.correctedDeltaP(dba, dbg) - again.deltaP()).norm();
  const double errV = (pre.correctedDeltaV(dba, dbg) - again.deltaV()).norm();
  const double errR = geometry::logSO3(pre.correctedDeltaR(dbg).transpose() * again.deltaR()).norm();
  EXPECT_LT(errP, 0.01 * (pre.deltaP() - again.deltaP()).norm());
  EXPECT_LT(errV, 0.01 * (pre.deltaV() - again.deltaV()).norm());
  EXPECT_LT(errR, 0.01 * geometry::logSO3(pre.deltaR().transpose() * again.deltaR()).norm());
}

// The predicted covariance against Monte Carlo: white noise of the configured densities.
TEST(ImuPreintegrator, CovarianceMatchesMonteCarlo) {
  const ImuRun run;
  const ImuNoise noise;
  const double sg = noise.gyro_noise_rad_s_sqrt_hz * std::sqrt(run.rate_hz);
  const double sa = noise.accel_noise_m_s2_sqrt_hz * std::sqrt(run.rate_hz);
  const auto clean = integrate(run.readings(20.0, 21.0));
  const int trials = 400;
  Eigen::Matrix<double, 9, 9> emp = Eigen::Matrix<double, 9, 9>::Zero();
  ImuPreintegrator last(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
  for (int i = 0; i < trials; ++i) {
    ImuPreintegrator pre(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), noise);
    for (const auto& m : run.readings(20.0, 21.0, sg, sa, 1000 + i)) pre.integrate(m);
    Eigen::Matrix<double, 9, 1> e;
    e.segment<3>(0) = geometry::logSO3(clean.deltaR().transpose() * pre.deltaR());
    e.segment<3>(3) = pre.deltaV() - clean.deltaV();
    e.segment<3>(6) = pre.deltaP() - clean.deltaP();
    emp += e * e.transpose() / trials;
    last = pre;
  }
  for (int k = 0; k < 9; ++k) {
    EXPECT_NEAR(emp(k, k) / last.covariance()(k, k), 1.0, 0.2) << "diagonal " << k;
  }
}

TEST(ImuPreintegrator, IgnoresRepeatedStamps) {
  const ImuRun run;
  auto ms = run.readings(20.0, 20.5);
  ms.insert(ms.begin() + 10, ms[10]);
  const auto a = integrate(ms), b = integrate(run.readings(20.0, 20.5));
  EXPECT_NEAR(a.dt_s(), b.dt_s(), 1e-12);
  EXPECT_LT((a.deltaP() - b.deltaP()).norm(), 1e-12);
}

}  // namespace
}  // namespace metroloc::imu
