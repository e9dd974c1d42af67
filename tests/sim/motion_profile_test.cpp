#include "sim/motion_profile.h"

#include <cmath>

#include <gtest/gtest.h>

namespace metroloc::sim {
namespace {

MotionSpec spec() {
  MotionSpec m;
  m.cruise_speed_mps = 40 / 3.6;
  m.stops = {{300.0, 20.0}, {340.0, 5.0}};  // a long run, then a short hop that cannot reach cruise
  m.end_chainage_m = 900.0;
  return m;
}

TEST(MotionProfile, RespectsLimitsAndIsContinuous) {
  const MotionSpec m = spec();
  const MotionProfile p(m, 1000.0);
  MotionState prev = p.at(0);
  const double dt = 1e-3;
  for (double t = dt; t < p.duration_s(); t += dt) {
    const MotionState x = p.at(t);
    EXPECT_LE(x.v_mps, m.cruise_speed_mps + 1e-9);
    EXPECT_GE(x.v_mps, -1e-9);
    EXPECT_LE(std::abs(x.a_mps2), m.max_accel_mps2 + 1e-9);
    EXPECT_LE(std::abs(x.jerk_mps3), m.max_jerk_mps3 + 1e-9);
    EXPECT_NEAR(x.s_m - prev.s_m, 0.5 * (x.v_mps + prev.v_mps) * dt, 1e-6);
    EXPECT_NEAR(x.v_mps - prev.v_mps, 0.5 * (x.a_mps2 + prev.a_mps2) * dt, 1e-6);
    EXPECT_LE(std::abs(x.a_mps2 - prev.a_mps2), m.max_jerk_mps3 * dt + 1e-9);
    prev = x;
  }
  EXPECT_NEAR(p.maxSpeed_mps(), m.cruise_speed_mps, 1e-9);
}

TEST(MotionProfile, StopsAtStationsForTheirDwell) {
  const MotionSpec m = spec();
  const MotionProfile p(m, 1000.0);
  // Find the first time the vehicle is at 300 m at rest, and check it stays 20 s.
  double tStop = -1;
  for (double t = 0; t < p.duration_s(); t += 0.01) {
    const auto x = p.at(t);
    if (std::abs(x.s_m - 300.0) < 1e-6 && x.v_mps < 1e-9) {
      tStop = t;
      break;
    }
  }
  ASSERT_GT(tStop, 0);
  EXPECT_NEAR(p.at(tStop + 19.9).s_m, 300.0, 1e-6);
  EXPECT_NEAR(p.at(p.duration_s()).s_m, 900.0, 1e-6);
  EXPECT_NEAR(p.at(0).s_m, m.start_chainage_m, 1e-12);
  EXPECT_NEAR(p.at(m.start_dwell_s - 0.01).s_m, m.start_chainage_m, 1e-12);
}

TEST(MotionProfile, RejectsStopsBehindTheVehicle) {
  MotionSpec m = spec();
  m.stops = {{300.0, 1.0}, {200.0, 1.0}};
  EXPECT_THROW(MotionProfile(m, 1000.0), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::sim
