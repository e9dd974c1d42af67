#include "segment_start.h"

#include <cmath>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "stagekit/errors.h"
#include "stagekit/json_io.h"

namespace fs = std::filesystem;

namespace metroloc {

OdometrySegment segmentOf(const Config& c, const fs::path& runDir, double t_first_imu_s) {
  const double start_s = c.getDouble("segment.start_s"), end_s = c.getDouble("segment.end_s");
  const std::string state = c.getString("segment.start_state");
  if (!(start_s >= 0)) throw ConfigError("odometry.segment.start_s: must be >= 0 (seconds after the first IMU reading)");
  if (!(end_s >= 0)) throw ConfigError("odometry.segment.end_s: must be >= 0 (0: to the end of the run)");
  if (end_s > 0 && end_s <= start_s)
    throw ConfigError("odometry.segment.end_s: " + std::to_string(end_s) + " is not after odometry.segment.start_s " +
                      std::to_string(start_s));
  if (start_s > 0 && state.empty())
    throw ConfigError("odometry.segment.start_state: needed when odometry.segment.start_s > 0 (the state the segment starts from; "
                      "scripts/odometry_segments.py prepare writes it)");
  if (start_s == 0 && !state.empty())
    throw ConfigError("odometry.segment.start_state: set, but odometry.segment.start_s is 0: the run's start is aligned at rest "
                      "from the RTK fixes, not from a state file");
  OdometrySegment s;
  if (start_s > 0) s.start_t_s = t_first_imu_s + start_s;
  if (end_s > 0) s.end_t_s = t_first_imu_s + end_s;
  if (!state.empty()) s.start_state = fs::path(state).is_absolute() ? fs::path(state) : runDir / state;
  return s;
}

namespace {

Eigen::VectorXd numbers(const nlohmann::json& doc, const std::string& field, std::size_t n, const fs::path& file) {
  if (!doc.contains(field) || !doc[field].is_array() || doc[field].size() != n)
    throw InputError(file.string() + ": " + field + ": missing or not " + std::to_string(n) + " numbers");
  Eigen::VectorXd v(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!doc[field][i].is_number() || !std::isfinite(doc[field][i].get<double>()))
      throw InputError(file.string() + ": " + field + "[" + std::to_string(i) + "]: not a finite number");
    v[i] = doc[field][i].get<double>();
  }
  return v;
}

double positive(const nlohmann::json& doc, const std::string& field, const fs::path& file) {
  const double v = jsonNumber(doc, field, file);
  if (!(v > 0)) throw InputError(file.string() + ": " + field + ": must be > 0");
  return v;
}

}  // namespace

odometry::StartAlignment readStartState(const fs::path& file) {
  const nlohmann::json d = readJsonFile(file);
  if (d.value("schema", "") != "metroloc.odometry_start_state/1")
    throw InputError(file.string() + ": schema: not metroloc.odometry_start_state/1");
  odometry::StartAlignment a;
  a.state.t_s = jsonNumber(d, "t_s", file);
  const Eigen::VectorXd p = numbers(d, "p_world_imu_m", 3, file), q = numbers(d, "q_world_imu_xyzw", 4, file);
  if (std::abs(q.norm() - 1.0) > 1e-6) throw InputError(file.string() + ": q_world_imu_xyzw: not a unit quaternion");
  a.state.T_world_imu.linear() = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix();
  a.state.T_world_imu.translation() = p;
  a.state.v_world = numbers(d, "v_world_m_s", 3, file);
  a.state.accel_bias = numbers(d, "accel_bias_m_s2", 3, file);
  a.state.gyro_bias = numbers(d, "gyro_bias_rad_s", 3, file);
  if (!d.contains("sigmas") || !d["sigmas"].is_object()) throw InputError(file.string() + ": sigmas: missing");
  const auto& s = d["sigmas"];
  const fs::path sf = file.string() + ": sigmas";  // names the field's parent in the errors
  a.sigmas.position_m = positive(s, "position_m", sf);
  a.sigmas.roll_pitch_rad = positive(s, "roll_pitch_rad", sf);
  a.sigmas.yaw_rad = positive(s, "yaw_rad", sf);
  a.sigmas.velocity_m_s = positive(s, "velocity_m_s", sf);
  a.sigmas.accel_bias_m_s2 = positive(s, "accel_bias_m_s2", sf);
  a.sigmas.gyro_bias_rad_s = positive(s, "gyro_bias_rad_s", sf);
  if (!d.contains("georef") || !d["georef"].is_object()) throw InputError(file.string() + ": georef: missing");
  const auto& g = d["georef"];
  const fs::path gf = file.string() + ": georef";
  a.lat_deg = jsonNumber(g, "lat_deg", gf);
  a.lon_deg = jsonNumber(g, "lon_deg", gf);
  a.h_m = jsonNumber(g, "h_m", gf);
  if (!g.contains("georeferenced") || !g["georeferenced"].is_boolean())
    throw InputError(gf.string() + ": georeferenced: missing or not a boolean");
  a.georeferenced = g["georeferenced"].get<bool>();
  if (g.contains("frame") && g["frame"] != "ENU") throw InputError(gf.string() + ": frame: not ENU");
  a.heading_source = g.value("heading_source", "none");
  a.heading_deg = g.value("heading_deg", 0.0);
  a.heading_sigma_deg = g.value("heading_sigma_deg", 0.0);
  a.rest_fixes = g.value("rest_fixes", 0);
  a.heading_fixes = g.value("heading_fixes", 0);
  return a;
}

}  // namespace metroloc
