#include "sim/gnss_model.h"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>

#include "sim/random.h"

namespace metroloc::sim {

struct GnssSimulator::Impl {
  GnssSpec spec;
  GeographicLib::LocalCartesian enu;
  std::function<bool(double)> openSky;
  std::uint64_t seed;
  Eigen::Vector3d correlated = Eigen::Vector3d::Zero();
  bool started = false;
  double lastT = 0;
};

GnssSimulator::GnssSimulator(const GnssSpec& spec, double lat0, double lon0, double h0,
                             std::function<bool(double)> openSky, std::uint64_t seed)
    : impl_(new Impl{spec, GeographicLib::LocalCartesian(lat0, lon0, h0), std::move(openSky), seed}) {}

GnssSimulator::~GnssSimulator() { delete impl_; }

bool GnssSimulator::fix(const BodyState& b, std::uint64_t k, GnssFix& out) {
  auto& m = *impl_;
  const Eigen::Vector3d antenna = b.p_world_imu + b.R_world_imu * m.spec.lever_arm_m;
  const Eigen::Vector3d sigma(m.spec.horizontal_sigma_m, m.spec.horizontal_sigma_m, m.spec.vertical_sigma_m);
  const double fc = m.spec.correlated_fraction;
  const CounterRng white(m.seed, 0x6a55), corr(m.seed, 0x6a56);
  // The correlated part runs even in tunnels, so it is continuous in time.
  const double dt = m.started ? b.t_s - m.lastT : 0.0;
  const double phi = std::exp(-dt / m.spec.correlation_s);
  for (int i = 0; i < 3; ++i) {
    const double s = sigma[i] * std::sqrt(fc);
    m.correlated[i] = m.started ? phi * m.correlated[i] + s * std::sqrt(1 - phi * phi) * corr.normal(3 * k + i)
                                : s * corr.normal(3 * k + i);
  }
  m.started = true;
  m.lastT = b.t_s;
  if (!m.openSky(b.chainage_m)) return false;
  Eigen::Vector3d noisy = antenna + m.correlated;
  for (int i = 0; i < 3; ++i) noisy[i] += sigma[i] * std::sqrt(1 - fc) * white.normal(3 * k + i);
  out.t_s = b.t_s;
  m.enu.Reverse(noisy.x(), noisy.y(), noisy.z(), out.lat_deg, out.lon_deg, out.h_m);
  out.p_world_antenna_true = antenna;
  out.sigma_enu_m = sigma;
  return true;
}

double wheelSpeed(const WheelSpec& spec, const BodyState& b, double accel, std::uint64_t k, std::uint64_t seed) {
  double v = (1.0 + spec.scale_error) * b.speed_mps;
  if (accel < -spec.slip_decel_threshold_mps2 && b.speed_mps > 0.5) v *= 1.0 - spec.slip_fraction;
  if (b.speed_mps > 0) v += spec.noise_mps * CounterRng(seed, 0x3e11).normal(k);
  return std::max(0.0, v);
}

}  // namespace metroloc::sim
