// metroloc-simulate: a metro maintenance vehicle's run as a ROS1 bag, with its ground truth.
//   metroloc-simulate --scenario NAME|FILE.yaml --out RUN [--seed N] [--set key=value ...]
// Writes RUN/input/ (recording.bag, rig.yaml, manifest.json) and RUN/truth/ (see docs/SIMULATOR.md).
#include <fstream>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "formats/rig.h"
#include "sim/imu_model.h"
#include "sim/line_geometry.h"
#include "sim/vehicle_trajectory.h"
#include "simulate/recording_files.h"
#include "simulate/scenario.h"
#include "simulate/scene_sensors.h"
#include "stagekit/errors.h"
#include "stagekit/manifest.h"
#include "stagekit/progress.h"
#include "stagekit/stage.h"
#include "stagekit/stage_folder.h"
#include "stagekit/version.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

void writeText(const fs::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

// The track centre line every metre: what "along-track" and "chainage" mean for evaluation.
std::string trackTable(const sim::LineGeometry& line, double length_m) {
  std::string s = "# chainage_m x_m y_m z_m heading_rad grade cant_rad (track centre at rail-head height, local ENU)\n";
  char buf[160];
  for (double c = 0; c <= length_m + 1e-9; c += 1.0) {
    const auto f = line.frameAt(c);
    const Eigen::Vector3d t = f.R_world_track.col(0);
    std::snprintf(buf, sizeof buf, "%.1f %.4f %.4f %.4f %.7f %.6f %.7f\n", c, f.p_world_track.x(), f.p_world_track.y(),
                  f.p_world_track.z(), std::atan2(t.y(), t.x()), f.grade, f.cant_rad);
    s += buf;
  }
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Simulates a metro maintenance vehicle's run: a ROS1 bag with LiDAR, IMU, camera, RTK GNSS and "
               "wheel speed, and its ground truth",
               "metroloc-simulate");
  CommonOptions o;
  std::string scenarioName;
  std::uint64_t seed = 1;
  bool list = false;
  std::vector<double> window;
  app.add_option("--scenario", scenarioName, "Preset name (see --list) or a scenario .yaml file");
  app.add_option("--out,--run", o.run, "Run folder to write (input/ and truth/ are replaced)");
  app.add_option("--seed", seed, "Random seed: same scenario and seed give a byte-identical bag");
  app.add_option("--set", o.sets, "Override one scenario value: key.path=value (repeatable)");
  app.add_option("--threads", o.threads, "Worker threads (0: all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", o.logLevel, "trace, debug, info, warn, error or off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_flag("--quiet", o.quiet, "Only warnings and errors; no progress lines");
  app.add_flag("--list", list, "List the presets and exit");
  app.add_option("--window", window, "Only make LiDAR frames and images between these two times (s since the start): "
                                     "for pictures and debugging; everything else is complete")
      ->expected(2);
  app.set_version_flag("--version", std::string("metroloc-simulate ") + toolVersion() + " (git " + gitRevision() + ")");
  app.footer("Scenarios: config/scenarios/ (defaults.yaml lists every key). Writes RUN/input/recording.bag, "
             "RUN/input/rig.yaml, RUN/truth/. Exit: 0 ok, 1 failure, 2 usage or scenario error");

  return runCli(argc, argv, app, o, [&]() {
    const fs::path dir = configDir() / "scenarios";
    if (list) {
      for (const auto& p : simulate::scenarioPresets(dir)) std::cout << p << "\n";
      return kExitOk;
    }
    if (scenarioName.empty()) throw ConfigError("--scenario is required (one of the presets from --list, or a .yaml)");
    if (o.run.empty()) throw ConfigError("--out is required");
    simulate::Scenario sc = simulate::loadScenario(dir, scenarioName, o.sets, seed);
    if (!window.empty()) {
      if (!(window[1] > window[0])) throw ConfigError("--window: the end must come after the start");
      sc.recording.window_start_s = window[0];
      sc.recording.window_end_s = window[1];
    }

    const sim::LineGeometry line(sc.line);
    const sim::MotionProfile motion(sc.motion, sc.length_m);
    const sim::VehicleTrajectory traj(line, motion, sc.vehicle);
    const sim::EarthModel earth(sc.lat0_deg, sc.lon0_deg, sc.h0_m, sc.recording.imu.earth_rotation,
                                sc.recording.imu.normal_gravity);
    simulate::SceneSensors sensors = simulate::makeSceneSensors(sc, line);

    fs::create_directories(o.run);
    StageFolder truth(o.run, "truth");
    StageFolder input(o.run, "input");
    Manifest manifest("simulate", "metroloc-simulate");
    nlohmann::json cfg = {{"scenario", scenarioName}, {"seed", seed}, {"sets", o.sets}};
    manifest.setConfig(cfg, sc.resolvedYaml + "seed: " + std::to_string(seed) + "\n");
    manifest.setThreads(o.threads);
    spdlog::info("simulating '{}' (seed {}): {:.0f} m, {:.0f} s", sc.name, seed, sc.length_m, traj.duration_s());

    simulate::RecordingFiles files(sc, input.tmpDir(), truth.tmpDir());
    Progress progress("simulate", "s of driving", static_cast<std::size_t>(traj.duration_s()), !o.quiet);
    const auto counts = sim::simulateRecording(
        traj, earth, sc.recording, sc.lat0_deg, sc.lon0_deg, sc.h0_m,
        [&](double s) { return simulate::openSky(sc, s); }, sensors.lidar.get(), sensors.camera.get(), files,
        [&](double done, double) { progress.update(static_cast<std::size_t>(done)); });
    progress.finish();
    files.finish();

    writeText(input.tmpDir() / "rig.yaml", rigToYaml(sc.rig));
    writeText(truth.tmpDir() / "scenario.yaml", "# The resolved scenario this run was simulated from, with seed " +
                                                    std::to_string(seed) + " (truth/summary.json).\n" +
                                                    sc.resolvedYaml);
    const nlohmann::json origin = {{"lat_deg", sc.lat0_deg}, {"lon_deg", sc.lon0_deg}, {"h_m", sc.h0_m},
                                   {"datum", "WGS84"}, {"height", "ellipsoidal"}, {"frame", "local ENU, x east, y north, z up"}};
    writeText(truth.tmpDir() / "origin.json", origin.dump(2) + "\n");
    writeText(truth.tmpDir() / "track.txt", trackTable(line, sc.length_m));
    nlohmann::json sections = nlohmann::json::array();
    for (const auto& s : sc.sections) sections.push_back({{"kind", s.kind}, {"start_m", s.start_m}, {"end_m", s.end_m}});
    const nlohmann::json summary = {
        {"scenario", sc.name}, {"seed", seed}, {"length_m", sc.length_m}, {"duration_s", traj.duration_s()},
        {"max_speed_mps", motion.maxSpeed_mps()}, {"sections", sections},
        {"counts", {{"imu", counts.imu}, {"lidar_frames", counts.lidar_frames}, {"lidar_points", counts.lidar_points},
                    {"images", counts.images}, {"gnss", counts.gnss}, {"wheel", counts.wheel}}},
        {"lidar_labels", {{"0", "other"}, {"1", "rail"}, {"2", "sleeper_or_bed"}, {"3", "wall"}, {"4", "cable_or_pipe"},
                          {"5", "platform"}}}};
    writeText(truth.tmpDir() / "summary.json", summary.dump(2) + "\n");

    manifest.setCount("imu", counts.imu);
    manifest.setCount("lidar_frames", counts.lidar_frames);
    manifest.setCount("lidar_points", counts.lidar_points);
    manifest.setCount("images", counts.images);
    manifest.setCount("gnss", counts.gnss);
    manifest.setCount("wheel", counts.wheel);
    writeText(input.tmpDir() / "manifest.json", manifest.finish(input.tmpDir()).dump(2) + "\n");
    truth.commit();  // truth first: a complete input/ always has its truth
    input.commit();
    spdlog::info("wrote {} and {}", (o.run / "input").string(), (o.run / "truth").string());
    return kExitOk;
  });
}
