#pragma once
// The ray-cast scene behind the simulated LiDAR and camera, built from the scenario.
#include <memory>

#include "sim/recording_simulator.h"
#include "simulate/scenario.h"

namespace metroloc::simulate {

struct SceneSensors {
  std::unique_ptr<sim::LidarSource> lidar;    // null when lidar.enabled is false
  std::unique_ptr<sim::CameraSource> camera;  // null when camera.enabled is false
};

SceneSensors makeSceneSensors(const Scenario& scenario, const sim::TrackGeometry& track);

}  // namespace metroloc::simulate
