#include "odometry/start_alignment.h"

#include <GeographicLib/LocalCartesian.hpp>

#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "imu/earth_model.h"
#include "imu/imu_propagator.h"

namespace metroloc::odometry {

namespace {
std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}
}  // namespace

StartAlignment alignStart(const std::vector<imu::ImuMeasurement>& imu, const std::vector<GnssObservation>& all,
                          const Eigen::Vector3d& lever, double t_state, const StartAlignmentConfig& cfg) {
  if (imu.empty()) throw std::runtime_error("no IMU samples at the start");
  StartAlignment a;
  std::vector<GnssObservation> fixes;
  for (const auto& f : all)
    if (f.status >= 0 && f.horizontal_sigma_m <= cfg.max_fix_sigma_m) fixes.push_back(f);

  double restEnd = imu.front().t_s + cfg.max_rest_s;
  Eigen::Vector3d antenna = Eigen::Vector3d::Zero();
  std::optional<GeographicLib::LocalCartesian> enu;
  double yaw = 0.0, yawSigma = 0.0;
  if (!fixes.empty()) {
    GeographicLib::LocalCartesian first(fixes.front().lat_deg, fixes.front().lon_deg, fixes.front().h_m);
    std::vector<Eigen::Vector3d> e(fixes.size());
    for (std::size_t i = 0; i < fixes.size(); ++i) first.Forward(fixes[i].lat_deg, fixes[i].lon_deg, fixes[i].h_m, e[i].x(), e[i].y(), e[i].z());
    std::size_t move = fixes.size();
    for (std::size_t i = 0; i < fixes.size(); ++i)
      if ((e[i] - e[0]).head<2>().norm() > cfg.motion_threshold_m) {
        move = i;
        break;
      }
    const double tMove = move < fixes.size() ? fixes[move].t_s : fixes.back().t_s + 1.0;
    restEnd = std::min(restEnd, tMove - cfg.rest_margin_s);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < fixes.size() && fixes[i].t_s < tMove - cfg.rest_margin_s; ++i) mean += e[i], ++n;
    if (n > 0) {
      mean /= n;
      a.rest_fixes = n;
      double lat, lon, h;
      first.Reverse(mean.x(), mean.y(), mean.z(), lat, lon, h);
      a.georeferenced = true;
      a.lat_deg = lat, a.lon_deg = lon, a.h_m = h;
      enu.emplace(lat, lon, h);
      // Heading: a line through the fixes between heading_min_m and heading_max_m of motion.
      std::vector<Eigen::Vector2d> xy;
      for (std::size_t i = move; i < fixes.size(); ++i) {
        const double d = (e[i] - mean).head<2>().norm();
        if (d > cfg.heading_max_m) break;
        if (d >= cfg.heading_min_m) xy.push_back((e[i] - mean).head<2>());
      }
      if (static_cast<int>(xy.size()) >= cfg.heading_min_fixes) {
        Eigen::Vector2d c = Eigen::Vector2d::Zero();
        for (const auto& p : xy) c += p;
        c /= xy.size();
        Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
        for (const auto& p : xy) C += (p - c) * (p - c).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
        Eigen::Vector2d dir = es.eigenvectors().col(1);
        if (dir.dot(xy.back() - xy.front()) < 0) dir = -dir;
        yaw = std::atan2(dir.y(), dir.x());
        // Direction from n fixes of sigma s spread over length L: about s / (L sqrt(n / 12)).
        const double L = std::sqrt(12.0 * es.eigenvalues()[1] / xy.size());
        yawSigma = std::max(1e-4, 0.02 / (std::max(L, 1.0) * std::sqrt(xy.size() / 12.0)));
        a.heading_source = "rtk_track";
        a.heading_fixes = static_cast<int>(xy.size());
      }
    }
  }
  if (a.heading_source.empty()) {
    a.heading_source = "none";
    yawSigma = M_PI;
  }
  a.rest_end_s = restEnd;
  if (t_state > restEnd)
    throw std::runtime_error("the first state (t=" + fmt(t_state) + " s) is after the vehicle starts moving (t=" +
                             fmt(restEnd) + " s): the run must start at rest");

  Eigen::Vector3d f = Eigen::Vector3d::Zero(), w = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& m : imu)
    if (m.t_s <= restEnd) f += m.accel_m_s2, w += m.gyro_rad_s, ++n;
  if (n < 20) throw std::runtime_error("too few IMU samples at rest (" + std::to_string(n) + ") to align the start");
  f /= n;
  w /= n;
  const double roll = std::atan2(f.y(), f.z());
  const double pitch = std::atan2(-f.x(), std::hypot(f.y(), f.z()));
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  const imu::EarthModel earth(a.georeferenced ? a.lat_deg : 0.0, a.lon_deg, a.h_m, a.georeferenced, true);
  const Eigen::Vector3d p_imu = antenna - R * lever;
  const double g = earth.gravity_world(p_imu).norm();
  a.state.t_s = t_state;
  a.state.T_world_imu.linear() = R;
  a.state.T_world_imu.translation() = p_imu;
  a.state.gyro_bias = w - R.transpose() * earth.omega_ie_world();
  a.state.accel_bias = (f.norm() - g) * f.normalized();
  a.heading_deg = yaw * 180.0 / M_PI;
  a.heading_sigma_deg = yawSigma * 180.0 / M_PI;
  a.sigmas.yaw_rad = yawSigma;
  const double restS = n * ((imu.back().t_s - imu.front().t_s) / std::max<std::size_t>(1, imu.size() - 1));
  a.sigmas.gyro_bias_rad_s = std::hypot(cfg.gyro_noise_rad_s_sqrt_hz / std::sqrt(restS), cfg.gyro_bias_prior_rad_s);
  a.sigmas.roll_pitch_rad = 0.002;  // the accelerometer bias across gravity (about 2 mg) tilts the estimate
  return a;
}

ImuState carryStateForward(const ImuState& state, const std::vector<imu::ImuMeasurement>& imu, double t_s,
                           const Eigen::Vector3d& g_world) {
  if (t_s < state.t_s) throw std::runtime_error("the state (t " + fmt(state.t_s) + " s) is after the time it is wanted at (" + fmt(t_s) + " s)");
  imu::NavState s;
  s.t_s = state.t_s;
  s.R_world_imu = state.T_world_imu.linear();
  s.p_world_imu = state.T_world_imu.translation();
  s.v_world = state.v_world;
  imu::ImuPropagator prop(s, state.accel_bias, state.gyro_bias, g_world);
  // From the last reading at or before the state's time (its rates are interpolated to that time).
  std::size_t first = 0;
  while (first + 1 < imu.size() && imu[first + 1].t_s <= state.t_s) ++first;
  double last = -1e300;
  for (std::size_t i = first; i < imu.size(); ++i) prop.integrate(imu[i]), last = imu[i].t_s;
  if (last < t_s) throw std::runtime_error("the IMU readings end before " + fmt(t_s) + " s");
  const imu::NavState n = prop.stateAt(t_s);
  ImuState out = state;
  out.t_s = t_s;
  out.T_world_imu = n.T_world_imu();
  out.v_world = n.v_world;
  return out;
}

}  // namespace metroloc::odometry
