#pragma once
// Runs a simulated vehicle along the line and emits every sensor message in time order to a sink:
// IMU at its rate, LiDAR frames (each point at its own time over the sweep), camera images, RTK
// fixes where the sky is open, wheel speeds, and the true IMU pose at every IMU sample.
// The LiDAR and the camera are behind small interfaces so that the ray-cast scene plugs in.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/gnss_model.h"
#include "sim/imu_model.h"
#include "sim/vehicle_trajectory.h"

namespace metroloc::sim {

struct SimLidarPoint {
  float x, y, z;       // LiDAR frame at the point's own time, metres
  float intensity;     // 0..255
  float time_s;        // since the frame's start
  std::uint8_t label;  // truth label of the surface hit
};

using PoseAtTime = std::function<Eigen::Isometry3d(double t_s)>;

class LidarSource {
 public:
  virtual ~LidarSource() = default;
  // Makes the scene ready for sensing from chainages in [s_min, s_max].
  virtual void prepare(double s_min_m, double s_max_m) = 0;
  // One frame starting at t0_s, ray by ray from T_world_lidar at each ray's time. Called for several
  // frames at once from different threads (between two prepare() calls).
  virtual std::vector<SimLidarPoint> scan(std::uint64_t frame, double t0_s, const PoseAtTime& T_world_lidar) = 0;
  virtual double sweep_s() const = 0;
  virtual double max_range_m() const = 0;
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  virtual void prepare(double s_min_m, double s_max_m) = 0;
  // An 8-bit grey image, width * height, row-major. Called for several images at once.
  virtual std::vector<std::uint8_t> render(std::uint64_t frame, double t_s, double chainage_m,
                                           const Eigen::Isometry3d& T_world_camera,
                                           const Eigen::Isometry3d& T_world_headlight) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
};

// Receives the messages in the order of their stamps (from one thread).
class RecordingSink {
 public:
  virtual ~RecordingSink() = default;
  virtual void imu(const ImuSample& sample) = 0;
  virtual void truth(const BodyState& state, const Eigen::Vector3d& gyro_bias, const Eigen::Vector3d& accel_bias) = 0;
  virtual void lidar(std::uint64_t frame, double t0_s, const std::vector<SimLidarPoint>& points) = 0;
  // Turns an image into the bytes image() gets (e.g. JPEG). Called from several threads at once.
  virtual std::vector<std::uint8_t> encodeImage(const std::vector<std::uint8_t>& pixels) const { return pixels; }
  virtual void image(std::uint64_t frame, double stamp_s, const std::vector<std::uint8_t>& encoded) = 0;
  virtual void gnss(const GnssFix& fix) = 0;
  virtual void wheel(double t_s, double speed_mps) = 0;
};

struct RecordingSetup {
  double start_time_s = 0.0;  // added to every time of the trajectory to make the stamps
  ImuSpec imu;
  bool lidar_enabled = true;
  double lidar_rate_hz = 10.0;
  Eigen::Isometry3d T_imu_lidar = Eigen::Isometry3d::Identity();
  bool camera_enabled = true;
  double camera_rate_hz = 20.0;
  double camera_time_offset_s = 0.0;  // stamp = true exposure time - offset
  // No images at or after this trajectory time (a camera that stops mid-run); < 0: never.
  double camera_stop_s = -1.0;
  Eigen::Isometry3d T_imu_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_imu_headlight = Eigen::Isometry3d::Identity();
  bool gnss_enabled = true;
  GnssSpec gnss;
  bool wheel_enabled = true;
  WheelSpec wheel;
  std::uint64_t seed = 1;
  // Only LiDAR frames and images that start in [window_start_s, window_end_s) of trajectory time are
  // made (the rest of the run is still simulated: the IMU's bias processes run from the start).
  double window_start_s = 0.0;
  double window_end_s = 1e18;
};

struct RecordingCounts {
  std::uint64_t imu = 0, lidar_frames = 0, lidar_points = 0, images = 0, gnss = 0, wheel = 0;
};

// Simulates the whole run. `open_sky(chainage)` tells where RTK works. `progress(done_s, total_s)`
// is called now and then.
RecordingCounts simulateRecording(const VehicleTrajectory& trajectory, const EarthModel& earth,
                                  const RecordingSetup& setup, double lat0_deg, double lon0_deg, double h0_m,
                                  const std::function<bool(double)>& open_sky, LidarSource* lidar,
                                  CameraSource* camera, RecordingSink& sink,
                                  const std::function<void(double, double)>& progress = {});

}  // namespace metroloc::sim
