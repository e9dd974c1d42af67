// rig.yaml parsing (formats/rig.h): the documented example, the shipped rigs, defaults, the
// normalised round trip, and one error per kind of mistake, each naming the file, line and key.
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "formats/rig.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The ```yaml block of docs/RIG.md.
std::string docExample() {
  const std::string md = readFile(fs::path(METROLOC_SOURCE_DIR) / "docs" / "RIG.md");
  const auto start = md.find("```yaml\n");
  const auto end = md.find("```", start + 8);
  EXPECT_NE(start, std::string::npos);
  return md.substr(start + 8, end - start - 8);
}

const char* kMinimal = R"(rig:
  name: minimal
lidar:
  topic: /points
  T_imu_lidar: {translation_m: [1, 2, 3], rotation_xyzw: [0, 0, 0, 2]}
  fields: {x: x, y: y, z: z, time: t}
  time_encoding: relative_ns
  sweep_s: 0.1
  rate_hz: 10
imu:
  topic: /imu
  accel_unit: g
  gyro_unit: deg/s
  rate_hz: 100
)";

// The error text of parsing `yaml`, or "" if it parses.
std::string configError(const std::string& yaml) {
  try {
    parseRig(yaml, "RUN/input/rig.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

}  // namespace

TEST(Rig, DocumentedExampleParses) {
  const Rig r = parseRig(docExample(), "docs/RIG.md");
  EXPECT_EQ(r.name, "metroloc-sim");
  EXPECT_EQ(r.stamp_source, StampSource::kHeader);
  EXPECT_EQ(r.lidar.topic, "/lidar/points");
  EXPECT_DOUBLE_EQ(r.lidar.T_imu_lidar.translation_m[2], 0.1);
  EXPECT_EQ(r.lidar.time_encoding, PointTimeEncoding::kRelativeS);
  EXPECT_EQ(r.lidar.fields.time, "time");
  EXPECT_DOUBLE_EQ(r.lidar.min_range_m, 0.3);
  ASSERT_TRUE(r.lidar.range_noise_m);
  EXPECT_DOUBLE_EQ(*r.lidar.range_noise_m, 0.02);
  EXPECT_EQ(r.imu.accel_unit, AccelUnit::kMetresPerSecond2);
  ASSERT_TRUE(r.imu.saturation);
  EXPECT_DOUBLE_EQ(r.imu.saturation->gyro_rad_s, 6.98);
  ASSERT_TRUE(r.imu.noise);
  EXPECT_DOUBLE_EQ(r.imu.noise->accel_bias_random_walk_m_s3_sqrt_hz, 1.0e-5);
  ASSERT_TRUE(r.camera);
  EXPECT_EQ(r.camera->width, 960);
  EXPECT_DOUBLE_EQ(r.camera->intrinsics.cy, 270.0);
  EXPECT_DOUBLE_EQ(r.camera->T_imu_camera.rotation_xyzw[3], 0.5);
  ASSERT_TRUE(r.gnss);
  EXPECT_DOUBLE_EQ(r.gnss->lever_arm_m[2], 1.5);
  ASSERT_TRUE(r.wheel);
  EXPECT_DOUBLE_EQ(r.wheel->rate_hz, 50.0);
}

TEST(Rig, ShippedRigsParse) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(fs::path(METROLOC_SOURCE_DIR) / "config" / "rigs")) {
    if (e.path().extension() != ".yaml") continue;
    SCOPED_TRACE(e.path().string());
    const Rig r = readRigFile(e.path());
    EXPECT_FALSE(r.lidar.topic.empty());
    ++n;
  }
  EXPECT_GE(n, 5);
}

TEST(Rig, OptionalKeysTakeTheirDefaultsAndQuaternionsAreNormalised) {
  const Rig r = parseRig(replaced(kMinimal, "[0, 0, 0, 2]", "[0, 0, 0, 1]"), "rig.yaml");
  EXPECT_EQ(r.stamp_source, StampSource::kHeader);
  EXPECT_DOUBLE_EQ(r.lidar.intensity_scale, 1.0);
  EXPECT_DOUBLE_EQ(r.lidar.min_range_m, 0.0);
  EXPECT_EQ(r.lidar.fields.intensity, "");  // none: intensity 0
  EXPECT_FALSE(r.lidar.range_noise_m);
  EXPECT_FALSE(r.imu.saturation);
  EXPECT_FALSE(r.camera || r.gnss || r.wheel);
  EXPECT_EQ(r.imu.accel_unit, AccelUnit::kStandardGravity);
  EXPECT_EQ(r.imu.gyro_unit, GyroUnit::kDegreesPerSecond);
  // [0, 0, 0, 2] is rejected; a quaternion a rounding away from unit is normalised.
  EXPECT_NE(configError(kMinimal).find("lidar.T_imu_lidar.rotation_xyzw: not a unit quaternion"), std::string::npos);
}

TEST(Rig, NormalisedYamlRoundTrips) {
  for (const std::string& text : {docExample(), replaced(kMinimal, "[0, 0, 0, 2]", "[0, 0, 0.70710678, 0.70710678]")}) {
    const Rig a = parseRig(text, "a");
    const std::string once = rigToYaml(a);
    const Rig b = parseRig(once, "b");
    EXPECT_EQ(rigToYaml(b), once);
    EXPECT_EQ(b.lidar.T_imu_lidar.rotation_xyzw, a.lidar.T_imu_lidar.rotation_xyzw);
    EXPECT_EQ(b.lidar.fields.intensity, a.lidar.fields.intensity);
    EXPECT_EQ(b.camera.has_value(), a.camera.has_value());
    if (a.imu.noise) {
      EXPECT_EQ(b.imu.noise->gyro_bias_instability_rad_s, a.imu.noise->gyro_bias_instability_rad_s);
    }
  }
  const Rig q = parseRig(replaced(kMinimal, "[0, 0, 0, 2]", "[0, 0, 0.70710678, 0.70710678]"), "q");
  EXPECT_NEAR(q.lidar.T_imu_lidar.rotation_xyzw[2], std::sqrt(0.5), 1e-15);
}

TEST(Rig, ErrorsNameTheFileTheLineAndTheKey) {
  const std::string ok = replaced(kMinimal, "[0, 0, 0, 2]", "[0, 0, 0, 1]");
  ASSERT_EQ(configError(ok), "");
  struct Case {
    std::string yaml, expected;
  };
  const std::vector<Case> cases = {
      {replaced(ok, "  sweep_s: 0.1\n", "  sweep_s: 0.1\n  sweeep_s: 0.1\n"), "RUN/input/rig.yaml:9: lidar.sweeep_s: unknown key"},
      {replaced(ok, "time: t}", "time: t, ring: ring}"), "RUN/input/rig.yaml:6: lidar.fields.ring: unknown key"},
      {ok + "radar:\n  topic: /r\n", "RUN/input/rig.yaml:15: radar: unknown key"},
      {replaced(ok, "sweep_s: 0.1", "sweep_s: fast"), "RUN/input/rig.yaml:8: lidar.sweep_s: expected a number, got 'fast'"},
      {replaced(ok, "sweep_s: 0.1", "sweep_s: \"0.1\""), "RUN/input/rig.yaml:8: lidar.sweep_s: expected a number"},
      {replaced(ok, "rate_hz: 100", "rate_hz: [100]"), "RUN/input/rig.yaml:14: imu.rate_hz: expected a number"},
      {replaced(ok, "rate_hz: 100", "rate_hz: 0"), "imu.rate_hz: must be > 0"},
      {replaced(ok, "  topic: /imu\n", ""), "RUN/input/rig.yaml:10: imu.topic: missing (required)"},
      {replaced(ok, "  topic: /points\n", "  topic: \"\"\n"), "lidar.topic: must not be empty"},
      {replaced(ok, "time: t}", "}"), "lidar.fields.time: missing (required)"},
      {replaced(ok, "relative_ns", "nanoseconds"), "lidar.time_encoding: must be one of relative_s | relative_ns | absolute_s | absolute_ns | none, got 'nanoseconds'"},
      {replaced(ok, "accel_unit: g", "accel_unit: G"), "imu.accel_unit: must be one of m/s2 | g"},
      {replaced(ok, "translation_m: [1, 2, 3]", "translation_m: [1, 2]"), "lidar.T_imu_lidar.translation_m: expected a list of 3 numbers"},
      {replaced(ok, "  topic: /imu\n", "  topic: /points\n"), "imu.topic: '/points' is also lidar.topic"},
      {ok + "camera:\n  topic: /cam\n", "RUN/input/rig.yaml:15: camera.T_imu_camera: missing (required)"},
      {"rig: [1, 2]\n", "RUN/input/rig.yaml:1: rig: expected a mapping"},
      {"rig: {name: x\n", "RUN/input/rig.yaml:2: not valid YAML"},
  };
  for (const auto& c : cases) {
    const std::string err = configError(c.yaml);
    EXPECT_NE(err.find(c.expected), std::string::npos) << "expected: " << c.expected << "\n     got: " << err;
  }
}

TEST(Rig, TimeEncodingNoneNeedsNoTimeField) {
  const std::string yaml = replaced(replaced(replaced(kMinimal, "[0, 0, 0, 2]", "[0, 0, 0, 1]"), "relative_ns", "none"), ", time: t", "");
  const Rig r = parseRig(yaml, "rig.yaml");
  EXPECT_EQ(r.lidar.time_encoding, PointTimeEncoding::kNone);
  EXPECT_EQ(r.lidar.fields.time, "");
}

TEST(Rig, MissingFileIsAnInputError) {
  EXPECT_THROW(readRigFile("/nonexistent/rig.yaml"), InputError);
}
