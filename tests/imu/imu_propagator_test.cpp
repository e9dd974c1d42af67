#include "imu/imu_propagator.h"

#include <gtest/gtest.h>

#include "geometry/so3.h"
#include "imu/imu_fixture.h"
#include "lidar/deskew.h"

namespace metroloc::imu {
namespace {

using testing::ImuRun;

NavState truthState(const ImuRun& run, double t) {
  const auto b = run.traj.at(t);
  return {t, b.R_world_imu, b.p_world_imu, b.v_world};
}

ImuPropagator propagate(const ImuRun& run, double tStart, double t0, double t1) {
  ImuPropagator prop(truthState(run, tStart), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), run.g);
  for (const auto& m : run.readings(t0, t1)) prop.integrate(m);
  return prop;
}

TEST(ImuPropagator, FollowsTheTruthAtAndBetweenSamples) {
  const ImuRun run;
  for (double t0 : {12.0, 25.0, 33.3}) {
    // Start between two samples, as a LiDAR frame start does.
    const double start = t0 + 0.0021;
    const ImuPropagator prop = propagate(run, start, t0, t0 + 1.0);
    for (double dt : {0.0, 0.0013, 0.05, 0.1037, 0.5, 0.99}) {
      const NavState s = prop.stateAt(start + dt);
      const auto b = run.traj.at(start + dt);
      EXPECT_LT((s.p_world_imu - b.p_world_imu).norm(), 1e-3) << t0 << " " << dt;
      EXPECT_LT((s.v_world - b.v_world).norm(), 2e-3) << t0 << " " << dt;
      EXPECT_LT(geometry::logSO3(s.R_world_imu.transpose() * b.R_world_imu).norm(), 2e-5) << t0 << " " << dt;
    }
  }
}

// A frame taken over 0.1 s at cruise speed: the points, each seen from the pose of its own time,
// are put back into the LiDAR frame at the frame's end with the IMU's poses.
TEST(Deskew, PutsEveryPointWhereTheFrameEndSeesIt) {
  const ImuRun run;
  Eigen::Isometry3d T_imu_lidar = Eigen::Isometry3d::Identity();
  T_imu_lidar.translation() = Eigen::Vector3d(0.6, 0.0, 0.4);
  T_imu_lidar.linear() = geometry::rotY(0.14);
  for (double t0 : {21.0, 30.4}) {
    const double t1 = t0 + 0.1;
    ASSERT_GT(run.traj.at(t0).speed_mps, 5.0);
    const ImuPropagator prop = propagate(run, t0 - 0.5, t0 - 0.5, t1 + 0.01);
    // World points 5 to 60 m ahead, seen at times spread over the sweep.
    std::vector<Eigen::Vector3d> world;
    std::vector<Eigen::Vector3f> xyz;
    std::vector<float> tRel;
    for (int i = 0; i < 500; ++i) {
      const double t = 0.1 * i / 500.0;
      const Eigen::Isometry3d T_world_lidar = run.traj.at(t0 + t).T_world_imu() * T_imu_lidar;
      const Eigen::Vector3d local(5.0 + 55.0 * ((i * 37) % 500) / 500.0, -3.0 + 6.0 * ((i * 11) % 500) / 500.0,
                                  -1.5 + 4.0 * ((i * 7) % 500) / 500.0);
      world.push_back(T_world_lidar * local);
      xyz.push_back(local.cast<float>());
      tRel.push_back(static_cast<float>(t));
    }
    const std::vector<Eigen::Vector3f> raw = xyz;
    lidar::deskewPoints(prop, T_imu_lidar, t0, t1, tRel, xyz);
    const Eigen::Isometry3d T_end_world = (run.traj.at(t1).T_world_imu() * T_imu_lidar).inverse();
    double worstRaw = 0, worst = 0;
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      const Eigen::Vector3d want = T_end_world * world[i];
      worst = std::max(worst, (xyz[i].cast<double>() - want).norm());
      worstRaw = std::max(worstRaw, (raw[i].cast<double>() - want).norm());
    }
    EXPECT_GT(worstRaw, 0.8);  // at ~11 m/s the sweep moves the vehicle about a metre
    EXPECT_LT(worst, 2e-3);
  }
}

}  // namespace
}  // namespace metroloc::imu
