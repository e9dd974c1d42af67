#include "simulate/scenario.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "geometry/so3.h"
#include "sim/random.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc::simulate {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Reads one entry of a list of mappings (alignment elements, sections): only `allowed` keys.
class Entry {
 public:
  Entry(YAML::Node n, std::string where, std::set<std::string> allowed) : n_(std::move(n)), where_(std::move(where)) {
    if (!n.IsMap()) throw ConfigError(where_ + ": expects a mapping");
    for (auto it = n.begin(); it != n.end(); ++it) {
      const auto k = it->first.as<std::string>();
      if (!allowed.count(k)) throw ConfigError(where_ + ": unknown key '" + k + "'");
    }
  }
  double num(const std::string& k, double dflt) const {
    if (!n_[k]) return dflt;
    try {
      return n_[k].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(where_ + "." + k + ": expects a number, got '" + n_[k].Scalar() + "'");
    }
  }
  std::string str(const std::string& k, const std::string& dflt, const std::set<std::string>& choices) const {
    if (!n_[k]) return dflt;
    const std::string v = n_[k].Scalar();
    if (!choices.empty() && !choices.count(v)) {
      std::string list;
      for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
      throw ConfigError(where_ + "." + k + ": '" + v + "' is not one of " + list);
    }
    return v;
  }
  bool has(const std::string& k) const { return static_cast<bool>(n_[k]); }

 private:
  YAML::Node n_;  // a handle (by value: secs[i] is a temporary)
  std::string where_;
};

Eigen::Vector3d vec3(const Config& c, const std::string& key) {
  const auto v = c.getDoubles(key);
  if (v.size() != 3) throw ConfigError("scenario key '" + key + "' expects 3 numbers");
  return {v[0], v[1], v[2]};
}

// Pose from translation and roll-pitch-yaw (degrees, applied as Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d poseFrom(const Eigen::Vector3d& t, const Eigen::Vector3d& rpyDeg) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = geometry::rotZ(rpyDeg.z() * kDeg) * geometry::rotY(rpyDeg.y() * kDeg) * geometry::rotX(rpyDeg.x() * kDeg);
  T.translation() = t;
  return T;
}

RigPose rigPose(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  return {{T.translation().x(), T.translation().y(), T.translation().z()}, {q.x(), q.y(), q.z(), q.w()}};
}

sim::ImuErrorSpec imuErrors(const Config& c) {
  return {c.getDouble("noise_density"),    c.getDouble("bias_instability"), c.getDouble("bias_correlation_s"),
          c.getDouble("bias_random_walk"), c.getDouble("turn_on_bias"),     c.getDouble("scale_factor_ppm"),
          c.getDouble("range")};
}

}  // namespace

std::vector<std::string> scenarioPresets(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".yaml" && e.path().stem() != "defaults") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

Scenario loadScenario(const fs::path& dir, const std::string& nameOrFile, const std::vector<std::string>& sets,
                      std::uint64_t seed) {
  Config cfg = Config::fromDefaultsFile(dir / "defaults.yaml");
  fs::path file = nameOrFile;
  if (file.extension() != ".yaml" && file.extension() != ".yml") {
    file = dir / (nameOrFile + ".yaml");
    if (nameOrFile == "defaults" || !fs::is_regular_file(file)) {
      std::string list;
      for (const auto& p : scenarioPresets(dir)) list += (list.empty() ? "" : ", ") + p;
      throw ConfigError("--scenario: no preset '" + nameOrFile + "' (presets: " + list + "; or give a .yaml file)");
    }
  }
  cfg.mergeFile(file);
  for (const auto& s : sets) cfg.mergeAssignment(s);

  Scenario sc;
  sc.name = cfg.getString("name");
  sc.seed = seed;
  sc.resolvedYaml = cfg.toYaml();
  const double scale = cfg.getDouble("duration_scale");
  if (!(scale > 0)) throw ConfigError("scenario key 'duration_scale' must be > 0");
  sc.lat0_deg = cfg.getDouble("origin.lat_deg");
  sc.lon0_deg = cfg.getDouble("origin.lon_deg");
  sc.h0_m = cfg.getDouble("origin.h_m");
  if (std::abs(sc.lat0_deg) > 84 || std::abs(sc.lon0_deg) > 180)
    throw ConfigError("scenario key 'origin': latitude within +-84, longitude within +-180 degrees");

  // Sections.
  const YAML::Node secs = cfg.node("sections");
  if (secs.size() == 0) throw ConfigError("scenario key 'sections' is empty");
  double s = 0;
  for (std::size_t i = 0; i < secs.size(); ++i) {
    const std::string where = "sections[" + std::to_string(i) + "]";
    const Entry e(secs[i], where, {"kind", "length_m"});
    if (!e.has("kind") || !e.has("length_m")) throw ConfigError(where + ": needs kind and length_m");
    const std::string kind =
        e.str("kind", "", {"outdoor", "shield_tunnel", "box_tunnel", "station", "crossover"});
    double len = e.num("length_m", 0) * scale;
    // duration_scale never shortens the outdoor approach below 60 m: the run needs its RTK start.
    if (i == 0 && kind == "outdoor") len = std::max(len, std::min(60.0, e.num("length_m", 0)));
    if (!(len > 0)) throw ConfigError(where + ".length_m: must be > 0");
    sc.sections.push_back({kind, s, s + len});
    s += len;
  }
  sc.length_m = s;
  if (sc.sections.front().kind != "outdoor" || sc.sections.front().end_m < 60.0 - 1e-9)
    throw ConfigError("sections[0]: every scenario starts with at least 60 m outdoors (RTK), got " +
                      sc.sections.front().kind + " of " + std::to_string(sc.sections.front().end_m) + " m");

  // Line.
  auto& L = sc.line;
  L.start_heading_rad = cfg.getDouble("line.start_heading_deg") * kDeg;
  L.start_height_m = cfg.getDouble("line.start_height_m");
  L.vertical_curve_radius_m = cfg.getDouble("line.vertical_curve_radius_m");
  L.rail_spacing_m = cfg.getDouble("line.rail_spacing_m");
  const YAML::Node hor = cfg.node("line.horizontal");
  double alignLen = 0;
  for (std::size_t i = 0; i < hor.size(); ++i) {
    const std::string where = "line.horizontal[" + std::to_string(i) + "]";
    const Entry e(hor[i], where, {"type", "length_m", "radius_m", "direction", "cant_m"});
    sim::AlignmentElement el;
    const std::string type = e.str("type", "straight", {"straight", "clothoid", "arc"});
    el.type = type == "arc" ? sim::AlignmentElement::Type::Arc
                            : type == "clothoid" ? sim::AlignmentElement::Type::Clothoid
                                                 : sim::AlignmentElement::Type::Straight;
    el.length_m = e.num("length_m", 100.0) * scale;
    el.radius_m = e.num("radius_m", 0.0);
    el.left = e.str("direction", "left", {"left", "right"}) == "left";
    el.cant_m = e.num("cant_m", 0.0);
    if (!(el.length_m > 0)) throw ConfigError(where + ".length_m: must be > 0");
    if (el.type == sim::AlignmentElement::Type::Arc && !(el.radius_m > 0))
      throw ConfigError(where + ".radius_m: an arc needs a radius > 0");
    alignLen += el.length_m;
    L.horizontal.push_back(el);
  }
  const double minR = cfg.getDouble("line.min_curve_radius_m");
  if (minR > 0) {
    double tightest = 0;
    for (const auto& el : L.horizontal)
      if (el.type == sim::AlignmentElement::Type::Arc) tightest = tightest == 0 ? el.radius_m : std::min(tightest, el.radius_m);
    if (tightest == 0) throw ConfigError("line.min_curve_radius_m: the alignment has no curve");
    for (auto& el : L.horizontal)
      if (el.type == sim::AlignmentElement::Type::Arc) el.radius_m *= minR / tightest;
  }
  if (alignLen < sc.length_m + 1.0)
    L.horizontal.push_back({sim::AlignmentElement::Type::Straight, sc.length_m + 1.0 - alignLen, 0, true, 0});
  const YAML::Node ver = cfg.node("line.vertical");
  for (std::size_t i = 0; i < ver.size(); ++i) {
    const std::string where = "line.vertical[" + std::to_string(i) + "]";
    const Entry e(ver[i], where, {"length_m", "grade"});
    const double g = e.num("grade", 0.0);
    if (std::abs(g) > 0.04) throw ConfigError(where + ".grade: metro gradients stay within 4 %");
    L.vertical.push_back({e.num("length_m", 100.0) * scale, g});
  }
  L.irregularity = {cfg.getDouble("line.irregularity.lateral_m"),        cfg.getDouble("line.irregularity.vertical_m"),
                    cfg.getDouble("line.irregularity.cross_level_rad"),  cfg.getDouble("line.irregularity.min_wavelength_m"),
                    cfg.getDouble("line.irregularity.max_wavelength_m"), cfg.getInt("line.irregularity.components")};
  L.seed = sim::mix64(seed ^ 0x11e);

  // Motion: stop in the middle of every station.
  auto& M = sc.motion;
  M.cruise_speed_mps = cfg.getDouble("vehicle.cruise_speed_kmh") / 3.6;
  M.max_accel_mps2 = cfg.getDouble("vehicle.max_accel_mps2");
  M.max_decel_mps2 = cfg.getDouble("vehicle.max_decel_mps2");
  M.max_jerk_mps3 = cfg.getDouble("vehicle.max_jerk_mps3");
  M.start_dwell_s = cfg.getDouble("vehicle.start_dwell_s");
  M.end_dwell_s = cfg.getDouble("vehicle.end_dwell_s");
  M.start_chainage_m = cfg.getDouble("vehicle.start_chainage_m");
  M.end_chainage_m = sc.length_m - 5.0;
  for (const auto& sec : sc.sections)
    if (sec.kind == "station" && 0.5 * (sec.start_m + sec.end_m) < M.end_chainage_m - 10.0)
      M.stops.push_back({0.5 * (sec.start_m + sec.end_m), cfg.getDouble("vehicle.station_dwell_s")});
  if (M.cruise_speed_mps <= 0 || M.cruise_speed_mps > 120 / 3.6)
    throw ConfigError("vehicle.cruise_speed_kmh: must be in (0, 120]");

  auto& V = sc.vehicle;
  V.imu_in_track_m = vec3(cfg, "vehicle.imu_in_track_m");
  V.vibration = {cfg.getDouble("vehicle.vibration.lateral_accel_mps2"), cfg.getDouble("vehicle.vibration.vertical_accel_mps2"),
                 cfg.getDouble("vehicle.vibration.roll_rate_rad_s"),    cfg.getDouble("vehicle.vibration.pitch_rate_rad_s"),
                 cfg.getDouble("vehicle.vibration.yaw_rate_rad_s"),     cfg.getDouble("vehicle.vibration.min_frequency_hz"),
                 cfg.getDouble("vehicle.vibration.max_frequency_hz"),   cfg.getInt("vehicle.vibration.components"),
                 cfg.getDouble("vehicle.vibration.reference_speed_kmh") / 3.6};
  V.seed = sim::mix64(seed ^ 0x7eb);

  // Sensors.
  auto& R = sc.recording;
  R.start_time_s = cfg.getDouble("start_time_s");
  R.seed = sim::mix64(seed ^ 0x5e5);
  R.imu.rate_hz = cfg.getDouble("imu.rate_hz");
  if (!(R.imu.rate_hz >= 50 && R.imu.rate_hz <= 2000)) throw ConfigError("imu.rate_hz: must be in [50, 2000]");
  R.imu.gyro = imuErrors(cfg.section("imu.gyro"));
  R.imu.accel = imuErrors(cfg.section("imu.accel"));
  R.imu.earth_rotation = cfg.getBool("imu.earth_rotation");
  R.imu.normal_gravity = cfg.getBool("imu.normal_gravity");

  R.lidar_enabled = cfg.getBool("lidar.enabled");
  auto& LP = sc.lidar;
  LP.points_per_frame = cfg.getInt("lidar.points_per_frame");
  LP.rate_hz = R.lidar_rate_hz = cfg.getDouble("lidar.rate_hz");
  LP.range_noise_m = cfg.getDouble("lidar.range_noise_m");
  LP.fov_h_deg = cfg.getDouble("lidar.fov_horizontal_deg");
  LP.fov_v_deg = cfg.getDouble("lidar.fov_vertical_deg");
  LP.min_range_m = cfg.getDouble("lidar.min_range_m");
  LP.max_range_m = cfg.getDouble("lidar.max_range_m");
  LP.dropout = cfg.getDouble("lidar.dropout_probability");
  if (LP.points_per_frame < 1000 || LP.points_per_frame > 2000000)
    throw ConfigError("lidar.points_per_frame: must be in [1000, 2000000]");
  if (!(LP.rate_hz > 0 && LP.rate_hz <= 50)) throw ConfigError("lidar.rate_hz: must be in (0, 50]");
  const Eigen::Isometry3d T_imu_lidar = poseFrom(vec3(cfg, "lidar.translation_m"), vec3(cfg, "lidar.rpy_deg"));
  R.T_imu_lidar = T_imu_lidar;

  R.camera_enabled = cfg.getBool("camera.enabled");
  auto& CP = sc.camera;
  CP.width = cfg.getInt("camera.width");
  CP.height = cfg.getInt("camera.height");
  if (CP.width < 64 || CP.height < 48 || CP.width > 4096 || CP.height > 4096)
    throw ConfigError("camera.width/height: must be within 64x48 .. 4096x4096");
  const std::string enc = cfg.getString("camera.encoding");
  if (enc != "jpeg" && enc != "raw") throw ConfigError("camera.encoding: 'jpeg' or 'raw', got '" + enc + "'");
  CP.jpeg = enc == "jpeg";
  CP.jpeg_quality = cfg.getInt("camera.jpeg_quality");
  const double hfov = cfg.getDouble("camera.horizontal_fov_deg") * kDeg;
  CP.fx = CP.fy = 0.5 * CP.width / std::tan(0.5 * hfov);
  CP.cx = 0.5 * CP.width;
  CP.cy = 0.5 * CP.height;
  R.camera_rate_hz = cfg.getDouble("camera.rate_hz");
  R.camera_time_offset_s = cfg.getDouble("camera.time_offset_s");
  R.camera_stop_s = cfg.getDouble("camera.stop_s");
  // The camera's forward axis by rpy; the optical frame (x right, y down, z forward) below it.
  Eigen::Matrix3d R_fwd_optical;
  R_fwd_optical << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T_imu_camera = poseFrom(vec3(cfg, "camera.translation_m"), vec3(cfg, "camera.rpy_deg"));
  T_imu_camera.linear() = T_imu_camera.linear() * R_fwd_optical;
  R.T_imu_camera = T_imu_camera;
  R.T_imu_headlight = poseFrom(vec3(cfg, "camera.headlight_translation_m"), Eigen::Vector3d::Zero());

  R.gnss_enabled = cfg.getBool("gnss.enabled");
  R.gnss.rate_hz = cfg.getDouble("gnss.rate_hz");
  R.gnss.horizontal_sigma_m = cfg.getDouble("gnss.horizontal_sigma_m");
  R.gnss.vertical_sigma_m = cfg.getDouble("gnss.vertical_sigma_m");
  R.gnss.correlated_fraction = cfg.getDouble("gnss.correlated_fraction");
  R.gnss.correlation_s = cfg.getDouble("gnss.correlation_s");
  R.gnss.lever_arm_m = vec3(cfg, "gnss.lever_arm_m");
  R.wheel_enabled = cfg.getBool("wheel.enabled");
  R.wheel.rate_hz = cfg.getDouble("wheel.rate_hz");
  R.wheel.scale_error = cfg.getDouble("wheel.scale_error");
  R.wheel.noise_mps = cfg.getDouble("wheel.noise_mps");
  R.wheel.slip_decel_threshold_mps2 = cfg.getDouble("wheel.slip_decel_threshold_mps2");
  R.wheel.slip_fraction = cfg.getDouble("wheel.slip_fraction");
  sc.scene.emplace(cfg.section("scene"));

  // The rig, as a real vehicle's rig.yaml would describe it.
  Rig& rig = sc.rig;
  rig.name = "metroloc-sim " + sc.name;
  rig.stamp_source = StampSource::kHeader;
  rig.lidar.topic = cfg.getString("lidar.topic");
  rig.lidar.T_imu_lidar = rigPose(T_imu_lidar);
  rig.lidar.time_encoding = PointTimeEncoding::kRelativeS;
  rig.lidar.sweep_s = 1.0 / LP.rate_hz;
  rig.lidar.rate_hz = LP.rate_hz;
  rig.lidar.min_range_m = LP.min_range_m;
  rig.lidar.range_noise_m = LP.range_noise_m;
  rig.imu.topic = cfg.getString("imu.topic");
  rig.imu.rate_hz = R.imu.rate_hz;
  rig.imu.saturation = ImuSaturation{R.imu.accel.range, R.imu.gyro.range};
  rig.imu.noise = ImuNoise{R.imu.gyro.noise_density,  R.imu.gyro.bias_instability,  R.imu.gyro.bias_random_walk,
                           R.imu.accel.noise_density, R.imu.accel.bias_instability, R.imu.accel.bias_random_walk};
  if (R.camera_enabled) {
    CameraRig cam;
    cam.topic = cfg.getString("camera.topic");
    if (!CP.jpeg && cam.topic.size() > 11 && cam.topic.substr(cam.topic.size() - 11) == "/compressed")
      cam.topic = cam.topic.substr(0, cam.topic.size() - 11);
    cam.T_imu_camera = rigPose(T_imu_camera);
    cam.width = CP.width;
    cam.height = CP.height;
    cam.intrinsics = {CP.fx, CP.fy, CP.cx, CP.cy};
    cam.time_offset_s = R.camera_time_offset_s;
    cam.rate_hz = R.camera_rate_hz;
    rig.camera = cam;
  }
  if (R.gnss_enabled)
    rig.gnss = GnssRig{cfg.getString("gnss.topic"), {R.gnss.lever_arm_m.x(), R.gnss.lever_arm_m.y(), R.gnss.lever_arm_m.z()},
                       R.gnss.rate_hz};
  if (R.wheel_enabled) rig.wheel = WheelRig{cfg.getString("wheel.topic"), R.wheel.rate_hz};
  return sc;
}

bool openSky(const Scenario& sc, double s) {
  for (const auto& sec : sc.sections)
    if (s >= sec.start_m && s < sec.end_m) return sec.kind == "outdoor";
  return true;
}

}  // namespace metroloc::simulate
