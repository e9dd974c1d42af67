#include "stagekit/config.h"

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "stagekit/errors.h"

using metroloc::Config;
using metroloc::ConfigError;

namespace {

const char* kDefaults = R"(
export:
  voxel_leaf_m: 0.02
  max_points: 1000
  colour: true
  crs: "utm"
  name: plain text
  formats: [las, draco]
  leafs: [0.1, 0.2]
  geoid: ~
  tiles:
    length_m: 200.0
odometry:
  mode: fused
)";

Config defaults() { return Config::fromDefaultsText(kDefaults, "defaults.yaml"); }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAreReadable) {
  const Config c = defaults();
  EXPECT_DOUBLE_EQ(c.getDouble("export.voxel_leaf_m"), 0.02);
  EXPECT_EQ(c.getInt("export.max_points"), 1000);
  EXPECT_TRUE(c.getBool("export.colour"));
  EXPECT_EQ(c.getString("export.crs"), "utm");
  EXPECT_EQ(c.getString("odometry.mode"), "fused");
  EXPECT_DOUBLE_EQ(c.getDouble("export.tiles.length_m"), 200.0);
}

TEST(Config, FileMergesOverDefaultsAndKeepsTheRest) {
  Config c = defaults();
  c.mergeText("export:\n  voxel_leaf_m: 0.05\n  tiles: {length_m: 500}\n", "run.yaml");
  EXPECT_DOUBLE_EQ(c.getDouble("export.voxel_leaf_m"), 0.05);
  EXPECT_DOUBLE_EQ(c.getDouble("export.tiles.length_m"), 500.0);  // an integer where a number is expected
  EXPECT_EQ(c.getInt("export.max_points"), 1000);
  EXPECT_EQ(c.getString("odometry.mode"), "fused");
}

TEST(Config, LaterLayersWin) {
  Config c = defaults();
  c.mergeText("export: {voxel_leaf_m: 0.05}", "a.yaml");
  c.mergeText("export: {voxel_leaf_m: 0.07}", "b.yaml");
  c.mergeAssignment("export.voxel_leaf_m=0.09");
  EXPECT_DOUBLE_EQ(c.getDouble("export.voxel_leaf_m"), 0.09);
  EXPECT_EQ(c.sources().size(), 4u);
}

TEST(Config, SetParsesYamlValues) {
  Config c = defaults();
  c.mergeAssignment("export.formats=[las]");
  c.mergeAssignment("export.colour=false");
  c.mergeAssignment("export.crs=tmerc lat_0=0");
  c.mergeAssignment("export.geoid=egm2008-1");
  EXPECT_EQ(c.node("export.formats").size(), 1u);
  EXPECT_FALSE(c.getBool("export.colour"));
  EXPECT_EQ(c.getString("export.crs"), "tmerc lat_0=0");
  EXPECT_EQ(c.getString("export.geoid"), "egm2008-1");
}

TEST(Config, UnknownKeyInFileNamesKeyFileAndLine) {
  Config c = defaults();
  const std::string e = errorOf([&] { c.mergeText("export:\n  voxel_leaf_m: 0.05\n  voxl_m: 3\n", "/tmp/run.yaml"); });
  EXPECT_NE(e.find("/tmp/run.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("export.voxl_m"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown"), std::string::npos) << e;
}

TEST(Config, UnknownSectionIsAnError) {
  Config c = defaults();
  const std::string e = errorOf([&] { c.mergeText("exprt:\n  voxel_leaf_m: 0.05\n", "x.yaml"); });
  EXPECT_NE(e.find("'exprt'"), std::string::npos) << e;
}

TEST(Config, UnknownKeyInSetNamesKey) {
  Config c = defaults();
  const std::string e = errorOf([&] { c.mergeAssignment("export.voxel_leaf=0.1"); });
  EXPECT_NE(e.find("export.voxel_leaf"), std::string::npos) << e;
  EXPECT_NE(e.find("--set"), std::string::npos) << e;
}

TEST(Config, WrongTypesAreErrors) {
  Config c = defaults();
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.voxel_leaf_m=abc"); }).find("expects a number"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.max_points=1.5"); }).find("expects an integer"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.colour=1"); }).find("expects a boolean"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.formats=las"); }).find("expects a list"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.leafs=[0.1, x]"); }).find("element 1"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.tiles=3"); }).find("expects a mapping"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.crs=[a]"); }).find("expects a string"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("export.voxel_leaf_m="); }).find("needs a value"), std::string::npos);
  EXPECT_NE(errorOf([&] { c.mergeAssignment("noequals"); }).find("key.path=value"), std::string::npos);
  // Nothing of a failed layer is half applied to the value that was checked.
  EXPECT_DOUBLE_EQ(c.getDouble("export.voxel_leaf_m"), 0.02);
}

TEST(Config, WrongTypeInFileNamesFileLineAndKey) {
  Config c = defaults();
  const std::string e = errorOf([&] { c.mergeText("odometry:\n  mode: fused\nexport:\n  max_points: many\n", "f.yaml"); });
  EXPECT_NE(e.find("f.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("export.max_points"), std::string::npos) << e;
  EXPECT_NE(e.find("'many'"), std::string::npos) << e;
}

TEST(Config, InvalidYamlIsAConfigError) {
  Config c = defaults();
  const std::string e = errorOf([&] { c.mergeText("export: [unclosed\n", "bad.yaml"); });
  EXPECT_NE(e.find("bad.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("invalid YAML"), std::string::npos) << e;
}

TEST(Config, MissingFileIsAConfigError) {
  Config c = defaults();
  const std::string e = errorOf([&] { c.mergeFile("/nonexistent/x.yaml"); });
  EXPECT_NE(e.find("/nonexistent/x.yaml"), std::string::npos) << e;
}

TEST(Config, SectionKeepsSchemaAndRendersDeterministically) {
  Config c = defaults();
  c.mergeAssignment("export.voxel_leaf_m=0.05");
  const Config s = c.section("export");
  EXPECT_DOUBLE_EQ(s.getDouble("voxel_leaf_m"), 0.05);
  EXPECT_EQ(s.toYaml(), c.section("export").toYaml());
  EXPECT_EQ(s.toYaml().find("voxel_leaf_m"), 0u);  // key order of the defaults
  const auto j = s.toJson();
  EXPECT_TRUE(j["voxel_leaf_m"].is_number_float());
  EXPECT_TRUE(j["max_points"].is_number_integer());
  EXPECT_TRUE(j["colour"].is_boolean());
  EXPECT_TRUE(j["crs"].is_string());
  EXPECT_TRUE(j["geoid"].is_null());
  EXPECT_TRUE(j["formats"].is_array());
  EXPECT_THROW(c.section("nosuch"), ConfigError);
}

TEST(Config, IntegerWrittenForAFloatKeyIsAFloatInJson) {
  Config c = defaults();
  c.mergeAssignment("export.voxel_leaf_m=1");
  EXPECT_TRUE(c.section("export").toJson()["voxel_leaf_m"].is_number_float());
}

TEST(Config, TheRepositoryDefaultsLoad) {
  const Config c = Config::fromDefaultsFile(std::string(METROLOC_SOURCE_DIR) + "/config/defaults.yaml");
  EXPECT_TRUE(c.has("export.voxel_leaf_m"));
  EXPECT_GT(c.getDouble("export.voxel_leaf_m"), 0.0);
}

}  // namespace
