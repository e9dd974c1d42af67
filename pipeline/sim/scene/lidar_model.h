#pragma once
// LiDAR model after the paper's hybrid solid-state unit (Innovusion Jaguar Prime): a dense raster
// over a 65 x 40 degree field of view, scanned row by row over the sweep so that every ray has its
// own time and is cast from the sensor pose at that time (motion distorts the frame).
//
// Frame: x forward, y left, z up; the field of view is centred on +x. Rays run in rows from the top
// down, each row from left to right, evenly spaced in time over sweep_s.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene/scene_window.h"

namespace metroloc::sim {

struct LidarConfig {
  double horizontal_fov_deg = 65.0;
  double vertical_fov_deg = 40.0;
  int points_per_frame = 100000;     // rays per sweep (rows x columns, rounded); 10k for tests
  double sweep_s = 0.1;              // one frame is scanned over this time (10 Hz)
  double min_range_m = 0.5;          // closer returns are lost
  double max_range_m = 250.0;        // farther returns are lost
  double range_noise_m = 0.02;       // 1-sigma, along the ray
  double dropout_probability = 0.002;  // returns lost at random
  double max_incidence_deg = 87.0;   // returns at more grazing incidence are lost
  double range_at_10pct_m = 250.0;   // a 10 % Lambertian target at normal incidence is seen up to here;
                                     // a return is lost when reflectivity * cos(incidence) / 0.1 * (this / range)^2 < 1
  double intensity_noise = 2.0;      // 1-sigma, in intensity units (0..255)
  // The sensor pose is evaluated at this many evenly spaced times over the sweep (and at its end)
  // and interpolated for each ray (linear in position, spherical in rotation): 0.5 ms apart by
  // default, which is exact to well under a micrometre for vehicle motion. 0: call the pose
  // function for every ray.
  int pose_samples_per_sweep = 200;
};
// "" when valid, else one line naming the field.
std::string validateLidarConfig(const LidarConfig& config);

struct LidarPoint {
  float x, y, z;         // LiDAR frame at the point's own time, metres (with range noise)
  float intensity;       // 0..255: 255 * reflectivity * cos(incidence), plus noise
  float time_s;          // since the start of the sweep
  float range_true_m;    // noise-free range, for tests
  std::uint8_t label;    // SurfaceLabel of the surface hit
  std::uint16_t row;     // raster row (scan line), 0 at the top
};

// The sensor pose in the world at an absolute time. With pose_samples_per_sweep = 0 it is called
// from several threads at once.
using SensorPoseAt = std::function<Eigen::Isometry3d(double t_s)>;

class LidarModel {
 public:
  explicit LidarModel(const LidarConfig& config);  // throws std::invalid_argument if invalid
  const LidarConfig& config() const { return config_; }
  int rows() const { return rows_; }
  int columns() const { return cols_; }
  int rays() const { return rows_ * cols_; }
  // Direction of ray k (row-major) in the LiDAR frame, and its time since the sweep start.
  const Eigen::Vector3f& direction(int k) const { return directions_[k]; }
  double rayTime_s(int k) const { return config_.sweep_s * k / rays(); }

  // One frame swept from t0_s. Returns the returns only, in scan order. Deterministic in
  // (scene, poses, t0_s, frame_index, seed) whatever the number of threads.
  std::vector<LidarPoint> scan(const SceneWindow& scene, const SensorPoseAt& T_world_lidar, double t0_s,
                               std::uint64_t frame_index, std::uint64_t seed) const;

 private:
  LidarConfig config_;
  int rows_ = 0, cols_ = 0;
  std::vector<Eigen::Vector3f> directions_;
};

}  // namespace metroloc::sim
