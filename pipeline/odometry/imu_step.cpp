#include "odometry/imu_step.h"

#include "odometry/imu_slice.h"

namespace metroloc::odometry {

ImuStep imuStep(const std::vector<imu::ImuMeasurement>& raw, const imu::EarthModel& earth, const imu::ImuNoise& noise,
                const ImuState& from, double t1_s) {
  ImuStep st;
  st.slice = imuSlice(raw, from.t_s, t1_s);
  removeEarthRate(st.slice, earth, from.T_world_imu.linear(), from.v_world);
  st.g_world = earth.gravity_world(from.T_world_imu.translation());
  imu::NavState nav;
  nav.t_s = from.t_s;
  nav.R_world_imu = from.T_world_imu.linear();
  nav.p_world_imu = from.T_world_imu.translation();
  nav.v_world = from.v_world;
  st.propagator = std::make_unique<imu::ImuPropagator>(nav, from.accel_bias, from.gyro_bias, st.g_world);
  st.preintegrator = std::make_unique<imu::ImuPreintegrator>(from.accel_bias, from.gyro_bias, noise);
  for (const auto& m : st.slice) {
    st.propagator->integrate(m);
    st.preintegrator->integrate(m);
  }
  const imu::NavState end = st.propagator->stateAt(t1_s);
  st.predicted = from;
  st.predicted.t_s = t1_s;
  st.predicted.T_world_imu = end.T_world_imu();
  st.predicted.v_world = end.v_world;
  return st;
}

}  // namespace metroloc::odometry
