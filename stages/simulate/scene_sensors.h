#pragma once
// The ray-cast scene behind the simulated LiDAR and camera, built from the scenario.
#include <memory>

#include "sim/recording_simulator.h"
#include "sim/scene/scene_spec.h"
#include "simulate/scenario.h"

namespace metroloc::simulate {

struct SceneSensors {
  std::unique_ptr<sim::LidarSource> lidar;    // null when lidar.enabled is false
  std::unique_ptr<sim::CameraSource> camera;  // null when camera.enabled is false
};

SceneSensors makeSceneSensors(const Scenario& scenario, const sim::TrackGeometry& track);

// What the scene is built from, so that the true surfaces of a run can be rebuilt exactly from its
// truth/scenario.yaml and seed (for measuring LiDAR points and maps against them).
sim::SceneSpec sceneSpecOf(const Scenario& scenario);
std::uint64_t sceneSeedOf(const Scenario& scenario);

}  // namespace metroloc::simulate
