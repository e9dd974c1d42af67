#pragma once
// Test support: writes a small recording the way the simulator does (PointCloud2 x, y, z,
// intensity, time FLOAT32 relative_s; Imu m/s2 rad/s; CompressedImage JPEG mono or raw Image;
// NavSatFix; TwistStamped) with the rosbag C++ API, and remembers what it wrote.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace metroloc::test {

struct SimBagOptions {
  unsigned seed = 1;
  double t0_s = 1000.0;            // first header stamp
  double duration_s = 1.0;
  double bag_delay_s = 0.003;      // bag record time = stamp + this
  double lidar_hz = 10, imu_hz = 200, camera_hz = 20, gnss_hz = 10, wheel_hz = 50;
  int points_per_frame = 300;
  int nan_points_per_frame = 0;    // extra NaN points in each cloud (dropped at ingest)
  bool camera = true, gnss = true, wheel = true;
  std::string raw_image_encoding;  // empty: CompressedImage JPEG; else sensor_msgs/Image in it
  int image_width = 64, image_height = 48;
  double camera_time_offset_s = 0.0;
  std::string stamp_source = "header";
};

struct SimBagTruth {
  struct Imu { double t_s; std::array<double, 3> gyro, accel; };
  struct Point { float x, y, z, intensity, t; };
  struct Frame { double t_s, t_bag_s; std::vector<Point> points; int nan = 0; };
  struct Image { double t_s; std::vector<std::uint8_t> bytes; };
  struct Fix { double t_s, lat, lon, h; std::array<double, 9> cov; int status; };
  struct Wheel { double t_s, speed; };
  std::vector<Imu> imu;
  std::vector<Frame> frames;
  std::vector<Image> images;
  std::vector<Fix> fixes;
  std::vector<Wheel> wheel;
};

// Writes `bag`; returns what it holds (times are header stamps).
SimBagTruth writeSimBag(const std::filesystem::path& bag, const SimBagOptions& o);
// A rig.yaml that matches writeSimBag's topics and options.
std::string simRigYaml(const SimBagOptions& o);

// A run folder RUN/input/{recording.bag, rig.yaml} under a fresh temporary folder.
std::filesystem::path makeTempDir(const std::string& name);
void writeText(const std::filesystem::path& file, const std::string& text);
std::string readText(const std::filesystem::path& file);

// Runs build/bin/metroloc-ingest --run RUN --quiet [args]; returns the exit code and stderr.
struct StageResult {
  int code = -1;
  std::string err;
};
StageResult runIngest(const std::filesystem::path& run, const std::string& args = "");

}  // namespace metroloc::test
