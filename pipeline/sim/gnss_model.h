#pragma once
// RTK GNSS: fixes of the antenna (lever arm from the IMU) wherever the sky is open, with white and
// slowly correlated noise (RTK errors are time-correlated), in geodetic WGS 84 coordinates.
#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "sim/vehicle_trajectory.h"

namespace metroloc::sim {

struct GnssSpec {
  double rate_hz = 10.0;
  double horizontal_sigma_m = 0.02;  // RTK fixed, 1-sigma per horizontal axis
  double vertical_sigma_m = 0.04;
  double correlated_fraction = 0.5;  // share of the variance that is time-correlated ...
  double correlation_s = 20.0;       // ... with this correlation time
  Eigen::Vector3d lever_arm_m = Eigen::Vector3d(0.0, 0.0, 1.5);  // antenna in the IMU frame
};

struct GnssFix {
  double t_s;
  double lat_deg, lon_deg, h_m;
  Eigen::Vector3d p_world_antenna_true;  // for tests
  Eigen::Vector3d sigma_enu_m;
};

class GnssSimulator {
 public:
  // `open_sky(chainage)` says where fixes are possible.
  GnssSimulator(const GnssSpec& spec, double lat0, double lon0, double h0, std::function<bool(double)> open_sky,
                std::uint64_t seed);
  ~GnssSimulator();
  // A fix at this state, or false where the sky is not open. Call in time order, at rate_hz.
  bool fix(const BodyState& truth, std::uint64_t index, GnssFix& out);

 private:
  struct Impl;
  Impl* impl_;
};

// Wheel odometer (tachometer): speed with a wheel-wear scale error, noise and slip under braking.
struct WheelSpec {
  double rate_hz = 50.0;
  double scale_error = 0.004;        // measured = (1 + scale_error) * true (worn wheel: reads high)
  double noise_mps = 0.01;
  double slip_decel_threshold_mps2 = 0.5;  // braking harder than this ...
  double slip_fraction = 0.03;              // ... makes the wheel read this much slower
};

double wheelSpeed(const WheelSpec& spec, const BodyState& truth, double accel_along_mps2, std::uint64_t index,
                  std::uint64_t seed);

}  // namespace metroloc::sim
