#include "simulate/scene_sensors.h"

#include "stagekit/errors.h"

namespace metroloc::simulate {

SceneSensors makeSceneSensors(const Scenario& sc, const sim::TrackGeometry&) {
  if (sc.recording.lidar_enabled || sc.recording.camera_enabled)
    throw ConfigError("the ray-cast scene is not wired in yet: run with --set lidar.enabled=false --set camera.enabled=false");
  return {};
}

}  // namespace metroloc::simulate
