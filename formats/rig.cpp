#include "formats/rig.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "stagekit/errors.h"

namespace metroloc {

namespace {

// Quaternions further than this from unit norm are an error (closer ones are normalised).
constexpr double kQuaternionNormTolerance = 1e-3;

std::string lineOf(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? std::to_string(mark.line + 1) : "?";
}

// One YAML mapping of rig.yaml: typed, checked access to its keys; finish() rejects the keys
// nobody asked for.
class Section {
 public:
  // `keyLine`: the line of the key this mapping is the value of ("" for the document).
  Section(const YAML::Node& node, std::string path, const std::string& source, std::string keyLine = "")
      : node_(node), path_(std::move(path)), source_(source), keyLine_(std::move(keyLine)) {
    if (!node_.IsMap()) fail(node_, path_, "expected a mapping");
  }

  bool has(const std::string& key) const { return static_cast<bool>(at(key)); }

  double number(const std::string& key) { return toNumber(get(key), key); }
  double number(const std::string& key, double fallback) { return has(key) ? number(key) : fallback; }
  double positive(const std::string& key) {
    const double v = number(key);
    if (!(v > 0.0)) failAt(key, "must be > 0, got " + at(key).Scalar());
    return v;
  }
  int integer(const std::string& key) {
    const YAML::Node n = get(key);
    int v = 0;
    if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<int>::decode(n, v))
      fail(n, dotted(key), "expected an integer");
    return v;
  }
  std::string text(const std::string& key) {
    const YAML::Node n = get(key);
    if (!n.IsScalar()) fail(n, dotted(key), "expected a string");
    return n.Scalar();
  }
  std::string topic(const std::string& key) {
    std::string t = text(key);
    if (t.empty()) fail(at(key), dotted(key), "must not be empty");
    return t;
  }
  std::string choice(const std::string& key, const std::vector<std::string>& allowed) {
    const std::string v = text(key);
    for (const auto& a : allowed)
      if (v == a) return v;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
    fail(at(key), dotted(key), "must be one of " + list + ", got '" + v + "'");
  }
  std::vector<double> numbers(const std::string& key, std::size_t size) {
    const YAML::Node n = get(key);
    if (!n.IsSequence() || n.size() != size)
      fail(n, dotted(key), "expected a list of " + std::to_string(size) + " numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < size; ++i) v.push_back(toNumber(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }
  Section map(const std::string& key) {
    const YAML::Node value = get(key);
    std::string line;
    for (const auto& kv : node_)
      if (kv.first.Scalar() == key) line = lineOf(kv.first);
    return Section(value, dotted(key), source_, line);
  }
  RigPose pose(const std::string& key) {
    Section s = map(key);
    RigPose p;
    const auto t = s.numbers("translation_m", 3);
    const auto q = s.numbers("rotation_xyzw", 4);
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance))
      fail(s.at("rotation_xyzw"), s.dotted("rotation_xyzw"), "not a unit quaternion (norm " + std::to_string(norm) + ")");
    for (int i = 0; i < 3; ++i) p.translation_m[i] = t[i];
    for (int i = 0; i < 4; ++i) p.rotation_xyzw[i] = q[i] / norm;
    s.finish();
    return p;
  }

  // Every key of the mapping must have been read.
  void finish() const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (!used_.count(key)) fail(kv.first, dotted(key), "unknown key (see docs/RIG.md)");
    }
  }

  // An error about `key` of this mapping, at its line.
  [[noreturn]] void failAt(const std::string& key, const std::string& what) const {
    const YAML::Node n = at(key);
    fail(n ? n : node_, dotted(key), what);
  }
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key, const std::string& what) const {
    throw ConfigError(source_ + ":" + lineOf(at) + ": " + key + ": " + what);
  }

 private:
  // Const access: operator[] of a non-const yaml-cpp node would add the key.
  YAML::Node at(const std::string& key) const { return static_cast<const YAML::Node&>(node_)[key]; }
  std::string dotted(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  YAML::Node get(const std::string& key) {
    const YAML::Node n = at(key);
    if (!n) {
      // Point at the mapping's own key ("imu:"), not at wherever its first entry happens to be.
      if (!keyLine_.empty()) throw ConfigError(source_ + ":" + keyLine_ + ": " + dotted(key) + ": missing (required)");
      fail(node_, dotted(key), "missing (required)");
    }
    used_.insert(key);
    return n;
  }
  double toNumber(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    // A quoted scalar is a string, never a number (as in every metroloc config).
    if (!n.IsScalar() || n.Tag() == "!" || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
      fail(n, dotted(key), "expected a number" + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : std::string()));
    return v;
  }

  YAML::Node node_;
  std::string path_;
  const std::string& source_;
  std::string keyLine_;
  std::set<std::string> used_;
};

StampSource stampSourceOf(const std::string& s) { return s == "bag" ? StampSource::kBag : StampSource::kHeader; }

PointTimeEncoding timeEncodingOf(const std::string& s) {
  if (s == "relative_ns") return PointTimeEncoding::kRelativeNs;
  if (s == "absolute_s") return PointTimeEncoding::kAbsoluteS;
  if (s == "absolute_ns") return PointTimeEncoding::kAbsoluteNs;
  if (s == "none") return PointTimeEncoding::kNone;
  return PointTimeEncoding::kRelativeS;
}

LidarRig parseLidar(Section s) {
  LidarRig l;
  l.topic = s.topic("topic");
  l.T_imu_lidar = s.pose("T_imu_lidar");
  l.time_encoding = timeEncodingOf(
      s.choice("time_encoding", {"relative_s", "relative_ns", "absolute_s", "absolute_ns", "none"}));
  {
    Section f = s.map("fields");
    l.fields.x = f.topic("x");
    l.fields.y = f.topic("y");
    l.fields.z = f.topic("z");
    l.fields.intensity = f.has("intensity") ? f.text("intensity") : "";
    if (l.time_encoding != PointTimeEncoding::kNone) l.fields.time = f.topic("time");
    else l.fields.time = f.has("time") ? f.text("time") : "";
    f.finish();
  }
  l.intensity_scale = s.number("intensity_scale", 1.0);
  l.sweep_s = s.positive("sweep_s");
  l.rate_hz = s.positive("rate_hz");
  l.min_range_m = s.number("min_range_m", 0.0);
  if (l.min_range_m < 0.0) s.failAt("min_range_m", "must be >= 0");
  if (s.has("range_noise_m")) l.range_noise_m = s.number("range_noise_m");
  s.finish();
  return l;
}

ImuRig parseImu(Section s) {
  ImuRig m;
  m.topic = s.topic("topic");
  m.accel_unit = s.choice("accel_unit", {"m/s2", "g"}) == "g" ? AccelUnit::kStandardGravity : AccelUnit::kMetresPerSecond2;
  m.gyro_unit = s.choice("gyro_unit", {"rad/s", "deg/s"}) == "deg/s" ? GyroUnit::kDegreesPerSecond : GyroUnit::kRadiansPerSecond;
  m.rate_hz = s.positive("rate_hz");
  if (s.has("saturation")) {
    Section q = s.map("saturation");
    m.saturation = ImuSaturation{q.positive("accel_m_s2"), q.positive("gyro_rad_s")};
    q.finish();
  }
  if (s.has("noise")) {
    Section n = s.map("noise");
    ImuNoise z;
    z.gyro_noise_rad_s_sqrt_hz = n.number("gyro_noise_rad_s_sqrt_hz");
    z.gyro_bias_instability_rad_s = n.number("gyro_bias_instability_rad_s");
    z.gyro_bias_random_walk_rad_s2_sqrt_hz = n.number("gyro_bias_random_walk_rad_s2_sqrt_hz");
    z.accel_noise_m_s2_sqrt_hz = n.number("accel_noise_m_s2_sqrt_hz");
    z.accel_bias_instability_m_s2 = n.number("accel_bias_instability_m_s2");
    z.accel_bias_random_walk_m_s3_sqrt_hz = n.number("accel_bias_random_walk_m_s3_sqrt_hz");
    n.finish();
    m.noise = z;
  }
  s.finish();
  return m;
}

CameraRig parseCamera(Section s) {
  CameraRig c;
  c.topic = s.topic("topic");
  c.T_imu_camera = s.pose("T_imu_camera");
  c.width = s.integer("width");
  c.height = s.integer("height");
  if (c.width <= 0) s.failAt("width", "must be > 0");
  if (c.height <= 0) s.failAt("height", "must be > 0");
  {
    Section k = s.map("intrinsics");
    c.intrinsics = CameraIntrinsics{k.positive("fx"), k.positive("fy"), k.number("cx"), k.number("cy")};
    k.finish();
  }
  const auto d = s.numbers("distortion", 4);
  for (int i = 0; i < 4; ++i) c.distortion[i] = d[i];
  c.time_offset_s = s.number("time_offset_s");
  c.rate_hz = s.positive("rate_hz");
  s.finish();
  return c;
}

GnssRig parseGnss(Section s) {
  GnssRig g;
  g.topic = s.topic("topic");
  const auto a = s.numbers("lever_arm_m", 3);
  for (int i = 0; i < 3; ++i) g.lever_arm_m[i] = a[i];
  g.rate_hz = s.positive("rate_hz");
  s.finish();
  return g;
}

WheelRig parseWheel(Section s) {
  WheelRig w;
  w.topic = s.topic("topic");
  w.rate_hz = s.positive("rate_hz");
  s.finish();
  return w;
}

// The shortest decimal that reads back as the same double.
std::string num(double v) {
  char buf[32];
  if (v == std::floor(v) && std::abs(v) < 1e15) {  // integral: no exponent
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}
std::string str(const std::string& s) { return nlohmann::json(s).dump(); }
template <std::size_t N>
std::string list(const std::array<double, N>& a) {
  std::string s = "[";
  for (std::size_t i = 0; i < N; ++i) s += (i ? ", " : "") + num(a[i]);
  return s + "]";
}
std::string pose(const RigPose& p) {
  return "{translation_m: " + list(p.translation_m) + ", rotation_xyzw: " + list(p.rotation_xyzw) + "}";
}

}  // namespace

const char* toString(StampSource s) { return s == StampSource::kBag ? "bag" : "header"; }
const char* toString(PointTimeEncoding e) {
  switch (e) {
    case PointTimeEncoding::kRelativeS: return "relative_s";
    case PointTimeEncoding::kRelativeNs: return "relative_ns";
    case PointTimeEncoding::kAbsoluteS: return "absolute_s";
    case PointTimeEncoding::kAbsoluteNs: return "absolute_ns";
    case PointTimeEncoding::kNone: return "none";
  }
  return "?";
}
const char* toString(AccelUnit u) { return u == AccelUnit::kStandardGravity ? "g" : "m/s2"; }
const char* toString(GyroUnit u) { return u == GyroUnit::kDegreesPerSecond ? "deg/s" : "rad/s"; }

Rig parseRig(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw ConfigError(source + ": expected a mapping with rig, lidar and imu sections");
  Section top(root, "", source);
  Rig rig;
  {
    Section r = top.map("rig");
    rig.name = r.text("name");
    if (r.has("stamp_source")) rig.stamp_source = stampSourceOf(r.choice("stamp_source", {"header", "bag"}));
    r.finish();
  }
  rig.lidar = parseLidar(top.map("lidar"));
  rig.imu = parseImu(top.map("imu"));
  if (top.has("camera")) rig.camera = parseCamera(top.map("camera"));
  if (top.has("gnss")) rig.gnss = parseGnss(top.map("gnss"));
  if (top.has("wheel")) rig.wheel = parseWheel(top.map("wheel"));
  top.finish();

  // Each sensor on its own topic: ingest routes messages by topic.
  std::vector<std::pair<std::string, std::string>> topics = {{"lidar.topic", rig.lidar.topic}, {"imu.topic", rig.imu.topic}};
  if (rig.camera) topics.emplace_back("camera.topic", rig.camera->topic);
  if (rig.gnss) topics.emplace_back("gnss.topic", rig.gnss->topic);
  if (rig.wheel) topics.emplace_back("wheel.topic", rig.wheel->topic);
  for (std::size_t i = 0; i < topics.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (topics[i].second == topics[j].second)
        throw ConfigError(source + ": " + topics[i].first + ": '" + topics[i].second + "' is also " + topics[j].first);
  return rig;
}

Rig readRigFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot read the rig description");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseRig(ss.str(), file.string());
}

std::string rigToYaml(const Rig& rig) {
  std::ostringstream o;
  o << "# Normalised by metroloc: every key written out (docs/RIG.md).\n";
  o << "rig:\n  name: " << str(rig.name) << "\n  stamp_source: " << toString(rig.stamp_source) << "\n";
  const LidarRig& l = rig.lidar;
  o << "lidar:\n  topic: " << str(l.topic) << "\n  T_imu_lidar: " << pose(l.T_imu_lidar) << "\n";
  o << "  fields: {x: " << str(l.fields.x) << ", y: " << str(l.fields.y) << ", z: " << str(l.fields.z)
    << ", intensity: " << str(l.fields.intensity) << ", time: " << str(l.fields.time) << "}\n";
  o << "  intensity_scale: " << num(l.intensity_scale) << "\n  time_encoding: " << toString(l.time_encoding)
    << "\n  sweep_s: " << num(l.sweep_s) << "\n  rate_hz: " << num(l.rate_hz)
    << "\n  min_range_m: " << num(l.min_range_m) << "\n";
  if (l.range_noise_m) o << "  range_noise_m: " << num(*l.range_noise_m) << "\n";
  const ImuRig& m = rig.imu;
  o << "imu:\n  topic: " << str(m.topic) << "\n  accel_unit: " << toString(m.accel_unit)
    << "\n  gyro_unit: " << toString(m.gyro_unit) << "\n  rate_hz: " << num(m.rate_hz) << "\n";
  if (m.saturation)
    o << "  saturation: {accel_m_s2: " << num(m.saturation->accel_m_s2) << ", gyro_rad_s: " << num(m.saturation->gyro_rad_s) << "}\n";
  if (m.noise) {
    const ImuNoise& n = *m.noise;
    o << "  noise:\n    gyro_noise_rad_s_sqrt_hz: " << num(n.gyro_noise_rad_s_sqrt_hz)
      << "\n    gyro_bias_instability_rad_s: " << num(n.gyro_bias_instability_rad_s)
      << "\n    gyro_bias_random_walk_rad_s2_sqrt_hz: " << num(n.gyro_bias_random_walk_rad_s2_sqrt_hz)
      << "\n    accel_noise_m_s2_sqrt_hz: " << num(n.accel_noise_m_s2_sqrt_hz)
      << "\n    accel_bias_instability_m_s2: " << num(n.accel_bias_instability_m_s2)
      << "\n    accel_bias_random_walk_m_s3_sqrt_hz: " << num(n.accel_bias_random_walk_m_s3_sqrt_hz) << "\n";
  }
  if (const auto& c = rig.camera) {
    o << "camera:\n  topic: " << str(c->topic) << "\n  T_imu_camera: " << pose(c->T_imu_camera)
      << "\n  width: " << c->width << "\n  height: " << c->height << "\n  intrinsics: {fx: " << num(c->intrinsics.fx)
      << ", fy: " << num(c->intrinsics.fy) << ", cx: " << num(c->intrinsics.cx) << ", cy: " << num(c->intrinsics.cy)
      << "}\n  distortion: " << list(c->distortion) << "\n  time_offset_s: " << num(c->time_offset_s)
      << "\n  rate_hz: " << num(c->rate_hz) << "\n";
  }
  if (const auto& g = rig.gnss)
    o << "gnss:\n  topic: " << str(g->topic) << "\n  lever_arm_m: " << list(g->lever_arm_m) << "\n  rate_hz: " << num(g->rate_hz) << "\n";
  if (const auto& w = rig.wheel) o << "wheel:\n  topic: " << str(w->topic) << "\n  rate_hz: " << num(w->rate_hz) << "\n";
  return o.str();
}

}  // namespace metroloc
