#pragma once
// Camera renderer: a pinhole grey-scale camera that ray casts the scene. Lighting: ambient light
// of the section kind (daylight outdoors, bright in stations, very low in tunnels), the tunnel and
// station luminaires (point lights), spot lights such as the vehicle's head lights (cone with
// distance fall-off), self-luminous lamp lenses and open sky. No shadows, no inter-reflection.
// Sensor: exposure, gain, shot and read noise, full-well saturation, gamma-encoded 8-bit output.
//
// Frame: x right, y down, z forward (optical). Pixel (u, v) looks along ((u - cx)/fx, (v - cy)/fy, 1):
// pixel centres at integer coordinates, as OpenCV.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene/scene_window.h"

namespace metroloc::sim {

struct CameraConfig {
  int width = 960;
  int height = 540;
  double fx = 700.0, fy = 700.0;      // focal lengths, pixels
  double cx = 480.0, cy = 270.0;      // principal point, pixels
  double exposure_s = 0.02;           // fixed exposure (auto_exposure off)
  double gain = 1.0;                  // fixed analog gain on the collected charge (auto_exposure off)
  // Auto exposure: each frame is metered on a sparse grid of pixels first, and exposure (then gain)
  // set so that the median metered pixel collects target_fill of the full well, but no more than
  // keeps the highlight_percentile pixel at highlight_fill (highlight protection, as real metering
  // does: without it the head light's spot in a dark tunnel is blown out); within limits.
  bool auto_exposure = true;
  double target_fill = 0.18;          // mid grey
  double highlight_percentile = 0.97; // of the metered pixels ...
  double highlight_fill = 0.9;        // ... collects at most this share of the full well
  double min_exposure_s = 2e-5;
  double max_exposure_s = 0.02;       // below the 50 ms frame time at 20 Hz
  double max_gain = 16.0;             // 24 dB
  int metering_step_px = 8;           // every 8th pixel in both directions
  double sensitivity_e_per_cd_m2_s = 10000.0;  // electrons per pixel per (cd/m^2 * s)
  double full_well_e = 10000.0;       // saturation charge; gain * full_well is white
  double read_noise_e = 5.0;          // 1-sigma
  double gamma = 2.2;                 // output encoding: DN = 255 * (signal)^(1/gamma)
  double max_distance_m = 300.0;      // farther surfaces are not seen
  double light_radius_m = 60.0;       // luminaires farther from the camera are left out
  int max_point_lights = 16;          // and at most this many, nearest first
  double ambient_up_share = 0.3;      // ambient light is (1 - share + share * n_up) times the level
};
std::string validateCameraConfig(const CameraConfig& config);

// A spot light: luminous intensity intensity_cd on its axis, full inside inner_half_angle_rad,
// fading smoothly to zero at outer_half_angle_rad.
struct SpotLight {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_world = Eigen::Vector3d::UnitX();
  double intensity_cd = 0.0;
  double inner_half_angle_rad = 0.0;
  double outer_half_angle_rad = 0.0;
};

// The vehicle head light (one lamp; pass two for a pair).
struct HeadLightSpec {
  double intensity_cd = 40000.0;
  double inner_half_angle_deg = 8.0;
  double outer_half_angle_deg = 30.0;
};
// The head light at T_world_light, shining along that frame's +x axis (the vehicle's forward).
SpotLight headLight(const Eigen::Isometry3d& T_world_light, const HeadLightSpec& spec);

// An image with the exposure and gain it was taken with.
struct CameraFrame {
  std::vector<std::uint8_t> image;  // width * height, row-major
  double exposure_s = 0.0;
  double gain = 0.0;
};

class CameraRenderer {
 public:
  explicit CameraRenderer(const CameraConfig& config);  // throws std::invalid_argument if invalid
  const CameraConfig& config() const { return config_; }

  // A width * height row-major 8-bit image. Deterministic in its inputs whatever the threads.
  CameraFrame renderFrame(const SceneWindow& scene, const Eigen::Isometry3d& T_world_camera,
                          const std::vector<SpotLight>& spot_lights, std::uint64_t frame_index, std::uint64_t seed) const;
  std::vector<std::uint8_t> render(const SceneWindow& scene, const Eigen::Isometry3d& T_world_camera,
                                   const std::vector<SpotLight>& spot_lights, std::uint64_t frame_index,
                                   std::uint64_t seed) const {
    return renderFrame(scene, T_world_camera, spot_lights, frame_index, seed).image;
  }

  // The noise-free scene luminance (cd/m^2) seen by pixel (u, v), for tests.
  double luminance(const SceneWindow& scene, const Eigen::Isometry3d& T_world_camera,
                   const std::vector<SpotLight>& spot_lights, int u, int v, std::uint64_t seed) const;

 private:
  CameraConfig config_;
  std::vector<Eigen::Vector3f> directions_;  // unit ray of each pixel in the camera frame
  std::vector<std::uint8_t> gamma_;          // linear signal (0..1, kGammaTable steps) to 8-bit
};

}  // namespace metroloc::sim
