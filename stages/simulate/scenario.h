#pragma once
// A resolved scenario: everything metroloc-simulate needs, read from the scenario YAML
// (config/scenarios/defaults.yaml merged with a preset or file and --set), with the seed applied.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "formats/rig.h"
#include "sim/line_geometry.h"
#include "sim/motion_profile.h"
#include "sim/recording_simulator.h"
#include "sim/vehicle_trajectory.h"
#include "stagekit/config.h"

namespace metroloc::simulate {

struct Section {
  std::string kind;  // outdoor | shield_tunnel | box_tunnel | station | crossover
  double start_m = 0, end_m = 0;
};

struct LidarParams {
  int points_per_frame = 100000;
  double rate_hz = 10, range_noise_m = 0.02, fov_h_deg = 65, fov_v_deg = 40;
  double min_range_m = 0.5, max_range_m = 150, dropout = 0.02;
};

struct CameraParams {
  int width = 960, height = 540, jpeg_quality = 85;
  bool jpeg = true;
  double fx = 480, fy = 480, cx = 480, cy = 270;
};

struct Scenario {
  std::string name;
  std::uint64_t seed = 1;
  double lat0_deg = 0, lon0_deg = 0, h0_m = 0;
  std::vector<Section> sections;
  double length_m = 0;  // end of the last section
  sim::LineSpec line;
  sim::MotionSpec motion;
  sim::VehicleSpec vehicle;
  sim::RecordingSetup recording;
  LidarParams lidar;
  CameraParams camera;
  std::optional<Config> scene;  // the scene: section of the scenario config, for the scene builder
  Rig rig;       // what input/rig.yaml says
  bool imu_earth_rotation = true;
  bool imu_normal_gravity = true;
  std::string resolvedYaml;  // the effective scenario, as merged
};

// The built-in presets (config/scenarios/*.yaml except defaults.yaml).
std::vector<std::string> scenarioPresets(const std::filesystem::path& scenarioDir);

// Merges defaults, the preset or file, and the assignments; resolves it. ConfigError names the key.
Scenario loadScenario(const std::filesystem::path& scenarioDir, const std::string& nameOrFile,
                      const std::vector<std::string>& assignments, std::uint64_t seed);

// True where the sky is open (outdoor sections, and beyond the last section).
bool openSky(const Scenario& scenario, double chainage_m);

}  // namespace metroloc::simulate
