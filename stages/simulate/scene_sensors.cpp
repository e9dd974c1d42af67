#include "simulate/scene_sensors.h"

#include <cmath>
#include <stdexcept>

#include "sim/random.h"
#include "sim/scene/camera_model.h"
#include "sim/scene/lidar_model.h"
#include "sim/scene/scene_window.h"
#include "stagekit/errors.h"

namespace metroloc::simulate {
namespace {

sim::SectionKind kindOf(const std::string& k) {
  if (k == "shield_tunnel") return sim::SectionKind::kShieldTunnel;
  if (k == "box_tunnel") return sim::SectionKind::kBoxTunnel;
  if (k == "station") return sim::SectionKind::kStation;
  if (k == "crossover") return sim::SectionKind::kCrossover;
  return sim::SectionKind::kOutdoor;
}

sim::Side sideOf(const std::string& s) {
  if (s == "left") return sim::Side::kLeft;
  if (s == "right") return sim::Side::kRight;
  if (s == "both") return sim::Side::kBoth;
  throw ConfigError("scene.platform_side: 'left', 'right' or 'both', got '" + s + "'");
}

sim::SceneSpec sceneSpecImpl(const Scenario& sc) {
  sim::SceneSpec spec;
  for (const auto& s : sc.sections) spec.sections.push_back({kindOf(s.kind), s.start_m, s.end_m});
  const Config& c = *sc.scene;
  spec.shield.inner_diameter_m = c.getDouble("tunnel_inner_diameter_m");
  spec.shield.ring_width_m = c.getDouble("ring_width_m");
  spec.station.platform_height_m = c.getDouble("platform_height_m");
  spec.station.platform_side = sideOf(c.getString("platform_side"));
  spec.fixtures.lamp_spacing_m = c.getDouble("lamp_spacing_m");
  spec.crossover.track_count = c.getInt("crossover_tracks");
  const std::string why = sim::validateSceneSpec(spec);
  if (!why.empty()) throw ConfigError("scenario scene: " + why);
  return spec;
}

// One scene window shared by the LiDAR and the camera.
struct SharedScene {
  SharedScene(const Scenario& sc, const sim::TrackGeometry& track)
      : window(sceneSpecOf(sc), track, sceneSeedOf(sc)) {}
  void prepare(double s0, double s1) {
    if (s0 == lastS0 && s1 == lastS1) return;
    window.prepare(s0, s1);
    lastS0 = s0;
    lastS1 = s1;
  }
  sim::SceneWindow window;
  double lastS0 = -1, lastS1 = -1;
};

class RayCastLidar : public sim::LidarSource {
 public:
  RayCastLidar(std::shared_ptr<SharedScene> scene, const sim::LidarConfig& cfg, std::uint64_t seed)
      : scene_(std::move(scene)), model_(cfg), seed_(seed) {}
  void prepare(double s0, double s1) override { scene_->prepare(s0, s1); }
  std::vector<sim::SimLidarPoint> scan(std::uint64_t frame, double t0, const sim::PoseAtTime& pose) override {
    const auto pts = model_.scan(scene_->window, pose, t0, frame, seed_);
    std::vector<sim::SimLidarPoint> out(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i)
      out[i] = {pts[i].x, pts[i].y, pts[i].z, pts[i].intensity, pts[i].time_s, pts[i].label};
    return out;
  }
  double sweep_s() const override { return model_.config().sweep_s; }
  double max_range_m() const override { return model_.config().max_range_m; }

 private:
  std::shared_ptr<SharedScene> scene_;
  sim::LidarModel model_;
  std::uint64_t seed_;
};

class RayCastCamera : public sim::CameraSource {
 public:
  RayCastCamera(std::shared_ptr<SharedScene> scene, const sim::CameraConfig& cfg, std::uint64_t seed)
      : scene_(std::move(scene)), renderer_(cfg), seed_(seed) {}
  void prepare(double s0, double s1) override { scene_->prepare(s0, s1); }
  std::vector<std::uint8_t> render(std::uint64_t frame, double, double, const Eigen::Isometry3d& T_world_camera,
                                   const Eigen::Isometry3d& T_world_headlight) override {
    return renderer_.render(scene_->window, T_world_camera, {sim::headLight(T_world_headlight, sim::HeadLightSpec{})},
                            frame, seed_);
  }
  int width() const override { return renderer_.config().width; }
  int height() const override { return renderer_.config().height; }

 private:
  std::shared_ptr<SharedScene> scene_;
  sim::CameraRenderer renderer_;
  std::uint64_t seed_;
};

}  // namespace

sim::SceneSpec sceneSpecOf(const Scenario& sc) { return sceneSpecImpl(sc); }

std::uint64_t sceneSeedOf(const Scenario& sc) {
  return sim::mix64(sc.seed ^ (0x5ce7eULL + static_cast<std::uint64_t>(sc.scene->getInt("seed_offset"))));
}

SceneSensors makeSceneSensors(const Scenario& sc, const sim::TrackGeometry& track) {
  SceneSensors out;
  if (!sc.recording.lidar_enabled && !sc.recording.camera_enabled) return out;
  auto scene = std::make_shared<SharedScene>(sc, track);
  if (sc.recording.lidar_enabled) {
    sim::LidarConfig cfg;
    cfg.horizontal_fov_deg = sc.lidar.fov_h_deg;
    cfg.vertical_fov_deg = sc.lidar.fov_v_deg;
    cfg.points_per_frame = sc.lidar.points_per_frame;
    cfg.sweep_s = 1.0 / sc.lidar.rate_hz;
    cfg.min_range_m = sc.lidar.min_range_m;
    cfg.max_range_m = sc.lidar.max_range_m;
    cfg.range_noise_m = sc.lidar.range_noise_m;
    cfg.dropout_probability = sc.lidar.dropout;
    const std::string why = sim::validateLidarConfig(cfg);
    if (!why.empty()) throw ConfigError("scenario lidar: " + why);
    out.lidar = std::make_unique<RayCastLidar>(scene, cfg, sim::mix64(sc.seed ^ 0x11da7));
  }
  if (sc.recording.camera_enabled) {
    sim::CameraConfig cfg;
    cfg.width = sc.camera.width;
    cfg.height = sc.camera.height;
    cfg.fx = sc.camera.fx;
    cfg.fy = sc.camera.fy;
    cfg.cx = sc.camera.cx;
    cfg.cy = sc.camera.cy;
    const std::string why = sim::validateCameraConfig(cfg);
    if (!why.empty()) throw ConfigError("scenario camera: " + why);
    out.camera = std::make_unique<RayCastCamera>(scene, cfg, sim::mix64(sc.seed ^ 0xca3e7a));
  }
  return out;
}

}  // namespace metroloc::simulate
