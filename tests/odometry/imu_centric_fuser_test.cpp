// The IMU odometry of the fused mode (odometry/imu_centric_fuser.h) on the simulated test line:
// with relative-pose constraints from the true motion it follows the truth and finds an
// accelerometer bias the IMU alone cannot; without them (a stretch no sensor constrains) it still
// gives a state at every time, carried by the IMU; its prediction is the IMU propagation.
#include <gtest/gtest.h>

#include <iostream>

#include "imu/imu_fixture.h"
#include "odometry/imu_centric_fuser.h"
#include "odometry/state_blocks.h"

namespace metroloc::odometry {
namespace {

struct FuserRun {
  std::vector<FusedOutput> out;
  double final_position_error_m = 0.0;
};

// 20 s at speed through the curve; states at 10 Hz; constraints between consecutive states except
// in [gap0, gap1). With `vio`, also VIO constraints between consecutive states, from the true
// motion except in [vio_bad0, vio_bad1), where they report it 1.5 times too long (a VIO that has
// lost its scale).
struct VioStretch {
  bool vio = false;
  double bad0 = 1e9, bad1 = 1e9;
};
FuserRun runFuser(bool constraints, double gap0 = 1e9, double gap1 = 1e9, const FusedConfig& config = {},
                  const VioStretch& v = {}) {
  imu::testing::ImuRun run;
  const imu::EarthModel earth(30.5, 114.3, 20.0, false, false);
  const Eigen::Vector3d accelBias(0.03, -0.02, 0.01);
  std::vector<imu::ImuMeasurement> imu = run.readings(19.9, 40.1);
  for (auto& m : imu) m.accel_m_s2 += accelBias;
  ImuCentricFuser fuser(config, imu::ImuNoise{}, earth);
  ImuState start;
  start.t_s = 20.0;
  start.T_world_imu = run.pose(20.0);
  start.v_world = run.traj.at(20.0).v_world;
  StateSigmas sig;
  sig.accel_bias_m_s2 = 0.05;
  fuser.initialize(start, sig);
  for (const auto& m : imu) fuser.addImu(m);
  FuserRun r;
  for (int k = 1; k <= 200; ++k) {
    const double t0 = 20.0 + 0.1 * (k - 1), t1 = 20.0 + 0.1 * k;
    std::vector<RelativePoseConstraint> cs;
    if (constraints && !(t1 > gap0 && t1 <= gap1))
      cs.push_back(relativeWithSigmas(kSensorLio, t0, run.pose(t0), t1, run.pose(t1), 0.002, 0.0005));
    if (v.vio) {
      Eigen::Isometry3d to = run.pose(t1);
      if (t1 > v.bad0 && t1 <= v.bad1)
        to.translation() = run.pose(t0).translation() + 1.5 * (to.translation() - run.pose(t0).translation());
      const double dist = (to.translation() - run.pose(t0).translation()).norm();
      cs.push_back(relativeWithSigmas(kSensorVio, t0, run.pose(t0), t1, to,
                                      config.vio_sigma_m + config.vio_sigma_per_m * dist, config.vio_sigma_rad));
    }
    if (k == 100) {
      const ImuPrediction p = fuser.predict(t1);
      EXPECT_NEAR(p.state.t_s, t1, 1e-9);
      EXPECT_GT(p.covariance(0, 0), 0.0);
    }
    for (auto& o : fuser.addState(t1, cs)) r.out.push_back(std::move(o));
  }
  for (auto& o : fuser.flush()) r.out.push_back(std::move(o));
  r.final_position_error_m = (r.out.back().state.T_world_imu.translation() - run.pose(40.0).translation()).norm();
  return r;
}

TEST(ImuCentricFuser, RelativeConstraintsCorrectTheImuAndItsBias) {
  const FuserRun fused = runFuser(true);
  const FuserRun imuOnly = runFuser(false);
  ASSERT_EQ(fused.out.size(), 201u);  // the start and every state
  EXPECT_LT(fused.final_position_error_m, 0.05);
  EXPECT_GT(imuOnly.final_position_error_m, 10 * fused.final_position_error_m);
  // The accelerometer bias (0.03, -0.02, 0.01) is found: the horizontal parts well (the vertical
  // trades against gravity's model); the gyro bias stays near zero.
  const ImuState& s = fused.out.back().state;
  EXPECT_NEAR(s.accel_bias.x(), 0.03, 0.01);
  EXPECT_NEAR(s.accel_bias.y(), -0.02, 0.01);
  EXPECT_LT(s.gyro_bias.norm(), 1e-4);
  for (std::size_t i = 1; i < fused.out.size(); ++i) EXPECT_EQ(fused.out[i].diagnostics.sensors, kSensorLio);
}

TEST(ImuCentricFuser, AStretchWithoutConstraintsIsCarriedByTheImu) {
  const FuserRun r = runFuser(true, 27.95, 30.95);
  ASSERT_EQ(r.out.size(), 201u);
  int unconstrained = 0;
  for (const auto& o : r.out) unconstrained += o.diagnostics.sensors == 0;
  EXPECT_EQ(unconstrained, 1 + 30);  // the start and the 3 s gap
  EXPECT_LT(r.final_position_error_m, 0.1);
}

TEST(ImuCentricFuser, TheGateDropsVioConstraintsTheLioAndTheImuContradict) {
  // A VIO that reports 1.5 times the true motion from 25 to 28 s: the gate drops exactly those
  // constraints (and none of the true ones), and the result is as good as without any VIO; with
  // the gate off, the fusion follows the VIO part of the way.
  const VioStretch v{true, 24.95, 27.95};
  FusedConfig gated;
  FusedConfig open = gated;
  open.vio_gate_chi2 = 0.0;
  const FuserRun lioOnly = runFuser(true);
  const FuserRun withGate = runFuser(true, 1e9, 1e9, gated, v);
  const FuserRun noGate = runFuser(true, 1e9, 1e9, open, v);
  ASSERT_EQ(withGate.out.size(), 201u);
  int rejected = 0, rejectedOutside = 0, vioBits = 0;
  for (const auto& o : withGate.out) {
    const bool bad = o.state.t_s > v.bad0 && o.state.t_s <= v.bad1;
    rejected += o.diagnostics.vio_rejected;
    if (!bad) rejectedOutside += o.diagnostics.vio_rejected;
    if (bad) {
      EXPECT_FALSE(o.diagnostics.sensors & kSensorVio) << o.state.t_s;
      EXPECT_GT(o.diagnostics.vio_chi2, gated.vio_gate_chi2) << o.state.t_s;
    }
    vioBits += (o.diagnostics.sensors & kSensorVio) != 0;
  }
  EXPECT_EQ(rejected, 30);
  EXPECT_EQ(rejectedOutside, 0);
  EXPECT_EQ(vioBits, 200 - 30);
  for (const auto& o : noGate.out) EXPECT_EQ(o.diagnostics.vio_rejected, 0);
  EXPECT_LT(withGate.final_position_error_m, lioOnly.final_position_error_m + 0.01);
  EXPECT_GT(noGate.final_position_error_m, 3 * withGate.final_position_error_m);
}

TEST(ImuCentricFuser, TheDenseSolverAgreesWithCeres) {
  // The same run (LIO constraints, a VIO that lies for 3 s, the gate) with the window solved by
  // odometry/dense_window_solver.h and by Ceres: every state agrees to a few micrometres,
  // the biases closely, and the gate takes the same decisions.
  FusedConfig dense;
  FusedConfig ceres = dense;
  ceres.dense_solver = false;
  ASSERT_TRUE(dense.dense_solver);
  const VioStretch v{true, 24.95, 27.95};
  const FuserRun a = runFuser(true, 1e9, 1e9, dense, v);
  const FuserRun b = runFuser(true, 1e9, 1e9, ceres, v);
  ASSERT_EQ(a.out.size(), b.out.size());
  double worst_m = 0.0, worst_rad = 0.0, worst_bias = 0.0;
  for (std::size_t i = 0; i < a.out.size(); ++i) {
    const ImuState& x = a.out[i].state;
    const ImuState& y = b.out[i].state;
    worst_m = std::max(worst_m, (x.T_world_imu.translation() - y.T_world_imu.translation()).norm());
    worst_rad = std::max(worst_rad, Eigen::AngleAxisd(x.T_world_imu.linear().transpose() * y.T_world_imu.linear()).angle());
    worst_bias = std::max(worst_bias, (x.accel_bias - y.accel_bias).norm());
    EXPECT_EQ(a.out[i].diagnostics.vio_rejected, b.out[i].diagnostics.vio_rejected) << i;
  }
  EXPECT_LT(worst_m, 5e-5);  // measured 5e-6 m, 9e-8 rad, 2e-6 m/s^2
  EXPECT_LT(worst_rad, 1e-6);
  EXPECT_LT(worst_bias, 1e-4);
  EXPECT_LT(a.final_position_error_m, 0.05);
}

TEST(ImuCentricFuser, RelativeConstraintFromAbsolutePosesKeepsOnlyWhatTheyKnow) {
  // Two poses known well except along x (degenerate): the relative constraint knows y and z
  // about as well, and x hardly at all.
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  H.diagonal() << 0.0, 1e6, 1e6, 1e6, 1e6, 1e6;
  Eigen::Isometry3d Ti = Eigen::Isometry3d::Identity(), Tj = Eigen::Isometry3d::Identity();
  Tj.translation() = Eigen::Vector3d(0.5, 0.0, 0.0);
  const RelativePoseConstraint c = relativeFromAbsolute(kSensorLio, 0.0, Ti, H, 0.1, Tj, H, 1.0, 0.001, 0.0005, false);
  EXPECT_NEAR(c.T_from_to.translation().x(), 0.5, 1e-12);
  EXPECT_LT(c.information(0, 0), 1.0);
  EXPECT_GT(c.information(1, 1), 1e5 / 2.5);
  EXPECT_LT(c.information(1, 1), 1e6 / 2);
}

TEST(ImuCentricFuser, CorrelatedLioErrorsOfUnequalSizeDoNotCancel) {
  // Two frames' LiDAR poses (information in the world frame) know the world's x to 5 and 3 mm;
  // correlation 1 - share. The relative variance along frame i's x (the world's) is
  // s_i^2 + s_j^2 - 2 (1 - share) s_i s_j, plus the floor; the share model alone gives
  // share (s_i^2 + s_j^2). Equal sizes give the share model's. Frame j is turned 90 degrees
  // about z, which moves only the rotation part.
  const double share = 0.01, floor_m = 1e-4;
  auto information = [](double sx_m, double sy_m) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    H.diagonal() << 1 / (sx_m * sx_m), 1 / (sy_m * sy_m), 1e8, 1e8, 1e8, 1e8;
    return H;
  };
  const Eigen::Matrix<double, 6, 6> Hi = information(0.005, 0.003), Hj = information(0.003, 0.002);
  Eigen::Isometry3d Ti = Eigen::Isometry3d::Identity(), Tj = Eigen::Isometry3d::Identity();
  Tj.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Tj.translation() = Eigen::Vector3d(0.5, 0.0, 0.0);
  auto varianceX = [&](const Eigen::Matrix<double, 6, 6>& Ha, const Eigen::Matrix<double, 6, 6>& Hb, bool correlated) {
    const RelativePoseConstraint c =
        relativeFromAbsolute(kSensorLio, 0.0, Ti, Ha, 0.1, Tj, Hb, share, floor_m, 1e-5, correlated);
    return c.information.inverse()(0, 0);  // frame i's x is the world's x
  };
  const double si = 0.005, sj = 0.003;
  EXPECT_NEAR(varianceX(Hi, Hj, true), si * si + sj * sj - 2 * (1 - share) * si * sj + floor_m * floor_m, 1e-10);
  EXPECT_NEAR(varianceX(Hi, Hj, false), share * (si * si + sj * sj) + floor_m * floor_m, 1e-10);
  const Eigen::Matrix<double, 6, 6> Hsame = information(0.004, 0.004);
  EXPECT_NEAR(varianceX(Hsame, Hsame, true), varianceX(Hsame, Hsame, false), 1e-12);
}

TEST(ImuCentricFuser, LioConstraintKeepsWhatTwoSlightlyTurnedDegenerateFramesKnowAcross) {
  // Both frames degenerate along the track (no information), 3 mm across, the track turning by
  // 0.01 rad between them: across the track the relative constraint keeps what the two frames
  // know (what they do not know must not leak across).
  auto information = [](double heading_rad) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    H.diagonal() << 0.0, 1 / (0.003 * 0.003), 1e8, 1e8, 1e8, 1e8;
    Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Identity();
    R.topLeftCorner<3, 3>() = Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return Eigen::Matrix<double, 6, 6>(R * H * R.transpose());
  };
  const Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  auto acrossInformation = [&](bool correlated) {
    return relativeFromAbsolute(kSensorLio, 0.0, T, information(0.0), 0.1, T, information(0.01), 0.01, 1e-4, 1e-5,
                                correlated)
        .information(1, 1);
  };
  // Either model: 0.1 x (3 mm)^2 x 2 plus the floor, about 5e6 /m^2 (a stand-in variance of 1e6
  // along each frame's degenerate direction gave 2 /m^2).
  EXPECT_GT(acrossInformation(false), 4e6);
  EXPECT_GT(acrossInformation(true), 4e6);
  // Degenerate along two different directions (x and y): the relative motion knows neither.
  const RelativePoseConstraint c =
      relativeFromAbsolute(kSensorLio, 0.0, T, information(0.0), 0.1, T, information(M_PI / 2), 0.01, 1e-4, 1e-5, true);
  EXPECT_LT((c.information.topLeftCorner<2, 2>().norm()), 1e-6);
  EXPECT_GT(c.information(2, 2), 1e7);
}

}  // namespace
}  // namespace metroloc::odometry

namespace metroloc::odometry {
namespace {

// The start dwell of the test line (at rest from 0 to 5 s) with an accelerometer bias the fuser
// does not know and weak relative constraints (5 mm, as the LIO's along a tunnel) that creep at
// 1.5 mm/s, as the LIO did at the demo's station (docs/ODOMETRY.md "Standstill"): the largest
// position error over the states, with or without the states marked as standing still.
double standstillRunError(bool standstill, const FusedConfig& config = {}) {
  imu::testing::ImuRun run;
  const imu::EarthModel earth(30.5, 114.3, 20.0, false, false);
  std::vector<imu::ImuMeasurement> imu = run.readings(0.0, 5.0);
  for (auto& m : imu) m.accel_m_s2 += Eigen::Vector3d(0.004, -0.003, 0.0);
  ImuCentricFuser fuser(config, imu::ImuNoise{}, earth);
  ImuState start;
  start.t_s = 0.0;
  start.T_world_imu = run.pose(0.0);
  StateSigmas sig;
  sig.accel_bias_m_s2 = 0.01;
  fuser.initialize(start, sig);
  for (const auto& m : imu) fuser.addImu(m);
  std::vector<FusedOutput> out;
  for (int k = 1; k <= 49; ++k) {
    const double t0 = 0.1 * (k - 1), t1 = 0.1 * k;
    Eigen::Isometry3d from = run.pose(t0), to = run.pose(t1);
    from.translation().x() += 0.0015 * t0, to.translation().x() += 0.0015 * t1;
    std::vector<RelativePoseConstraint> cs = {relativeWithSigmas(kSensorLio, t0, from, t1, to, 0.005, 0.001)};
    for (auto& o : fuser.addState(t1, cs, standstill)) out.push_back(std::move(o));
  }
  for (auto& o : fuser.flush()) out.push_back(std::move(o));
  double worst = 0.0;
  for (const auto& o : out) {
    worst = std::max(worst, (o.state.T_world_imu.translation() - run.pose(o.state.t_s).translation()).norm());
    if (o.state.t_s > 0.05) {
      EXPECT_EQ((o.diagnostics.sensors & kSensorStandstill) != 0, standstill);
    }
  }
  return worst;
}

TEST(ImuCentricFuser, StandstillHoldsTheStateWhereRelativeConstraintsLetItCreep) {
  const double still = standstillRunError(true);
  const double moving = standstillRunError(false);
  EXPECT_LT(still, 0.0005);
  EXPECT_GT(moving, 0.004);  // following the creep: 7 mm by 4.9 s
  FusedConfig ceres;
  ceres.dense_solver = false;
  EXPECT_NEAR(standstillRunError(true, ceres), still, 1e-4);
  std::cout << "standstill: largest error " << still << " m; without: " << moving << " m\n";
}

double yawOf(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

TEST(ImuCentricFuser, RestoringTheOldestStateUndoesARigidSlideOfTheWindow) {
  // Three states along the test line, slid together by a turn of 0.02 rad about a vertical axis
  // far away and a shift: restoring the oldest one's position and yaw brings every state back,
  // poses and velocities, biases untouched.
  imu::testing::ImuRun run;
  std::vector<std::unique_ptr<StateBlocks>> window;
  for (double t : {20.0, 20.5, 21.0}) {
    ImuState s;
    s.t_s = t;
    s.T_world_imu = run.pose(t);
    s.v_world = run.traj.at(t).v_world;
    s.accel_bias = Eigen::Vector3d(0.01, 0.02, 0.03);
    window.push_back(std::make_unique<StateBlocks>());
    window.back()->setState(s);
  }
  std::vector<ImuState> before;
  for (const auto& x : window) before.push_back(x->state());
  const Eigen::Vector3d p0 = before[0].T_world_imu.translation();
  const double yaw0 = yawOf(*window[0]);
  Eigen::Isometry3d slide = Eigen::Isometry3d::Identity();
  slide.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  slide.translation() = Eigen::Vector3d(30.0, -12.0, 0.4);
  for (auto& x : window) {
    ImuState s = x->state();
    s.T_world_imu = slide * s.T_world_imu;
    s.v_world = slide.linear() * s.v_world;
    x->setState(s);
  }
  ASSERT_GT((window[2]->state().T_world_imu.translation() - before[2].T_world_imu.translation()).norm(), 1.0);
  restoreOldestPositionAndYaw(window, p0, yaw0);
  for (std::size_t i = 0; i < window.size(); ++i) {
    const ImuState s = window[i]->state();
    EXPECT_LT((s.T_world_imu.translation() - before[i].T_world_imu.translation()).norm(), 1e-9) << i;
    EXPECT_LT(Eigen::AngleAxisd(s.T_world_imu.linear().transpose() * before[i].T_world_imu.linear()).angle(), 1e-9) << i;
    EXPECT_LT((s.v_world - before[i].v_world).norm(), 1e-9) << i;
    EXPECT_EQ(s.accel_bias, before[i].accel_bias) << i;
  }
}

TEST(ImuCentricFuser, HoldingTheGaugeKeepsTheOldestStateAndChangesNothingElse) {
  // hold_gauge moves the window back after each solve so that its oldest state keeps its position
  // and yaw: the start, the oldest state until it leaves, comes out exactly as initialised, and the
  // motion between the states (what the constraints and the IMU see) is the same as without it.
  // On this line the free window hardly slides (its start moves by about 1e-9 m), so this checks
  // that the hold is wired in and harmless; that the rigid move itself is right is the test above's.
  FusedConfig hold;
  hold.hold_gauge = true;
  FusedConfig free = hold;
  free.hold_gauge = false;
  const VioStretch v{true};
  const FuserRun held = runFuser(true, 1e9, 1e9, hold, v);
  const FuserRun open = runFuser(true, 1e9, 1e9, free, v);
  ASSERT_EQ(held.out.size(), 201u);
  ASSERT_EQ(open.out.size(), 201u);
  imu::testing::ImuRun run;
  const Eigen::Isometry3d start = run.pose(20.0);
  const Eigen::Isometry3d& out0 = held.out.front().state.T_world_imu;
  EXPECT_LT((out0.translation() - start.translation()).norm(), 1e-9);
  EXPECT_NEAR(yawOf(out0), yawOf(start), 1e-12);
  double worst = 0.0;
  for (std::size_t i = 1; i < held.out.size(); ++i) {
    const Eigen::Isometry3d dh = held.out[i - 1].state.T_world_imu.inverse() * held.out[i].state.T_world_imu;
    const Eigen::Isometry3d d0 = open.out[i - 1].state.T_world_imu.inverse() * open.out[i].state.T_world_imu;
    worst = std::max(worst, (dh.translation() - d0.translation()).norm());
    EXPECT_NEAR(held.out[i].state.v_world.norm(), open.out[i].state.v_world.norm(), 1e-3) << i;
  }
  EXPECT_LT(worst, 3e-4);
  EXPECT_LT(held.final_position_error_m, 0.05);
  std::cout << "hold_gauge: start moved by " << (open.out.front().state.T_world_imu.translation() - start.translation()).norm()
            << " m without it; largest difference of a step " << worst << " m\n";
}

}  // namespace
}  // namespace metroloc::odometry
