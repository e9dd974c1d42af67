#pragma once
// The messages of a recording as the bag reader delivers them: decoded, in SI units, free of ROS
// types (so no ROS or boost header reaches the code that uses them).
#include <array>
#include <cstdint>
#include <vector>

#include "formats/ingest/records.h"

namespace metroloc {

// Both times of a message: header.stamp and the bag's record time, nanoseconds.
struct MessageTimes {
  std::int64_t stamp_ns = 0;
  std::int64_t bag_ns = 0;
};

// sensor_msgs/Imu, converted from the rig's units.
struct ImuMessage {
  MessageTimes time;
  std::array<double, 3> gyro_rad_s{};
  std::array<double, 3> accel_m_s2{};
};

// What decoding one PointCloud2 kept and dropped.
struct CloudStats {
  std::uint64_t total = 0;            // width * height
  std::uint64_t kept = 0;
  std::uint64_t nan = 0;              // x, y or z not finite
  std::uint64_t zero = 0;             // x = y = z = 0 (a driver's "no return")
  std::uint64_t below_min_range = 0;  // closer than rig lidar.min_range_m
  std::uint64_t bad_time = 0;         // per-point time not finite
  double t_point_min_s = 0.0;         // kept points' time since header.stamp (0 if none kept)
  double t_point_max_s = 0.0;
};

// sensor_msgs/PointCloud2, decoded: kept points with time since header.stamp.
struct LidarMessage {
  MessageTimes time;
  const std::vector<LidarPoint>* points = nullptr;
  CloudStats stats;
  std::uint32_t width = 0, height = 0;
};

// sensor_msgs/CompressedImage or sensor_msgs/Image: the bytes as recorded.
struct ImageMessage {
  MessageTimes time;
  ImageEncoding encoding = ImageEncoding::kJpeg;
  std::uint32_t width = 0, height = 0, step = 0;  // step 0 for compressed images
  const std::uint8_t* data = nullptr;
  std::size_t bytes = 0;
};

// sensor_msgs/NavSatFix.
struct GnssMessage {
  MessageTimes time;
  double lat_deg = 0.0, lon_deg = 0.0, h_m = 0.0;
  std::array<double, 9> covariance_enu_m2{};
  std::int32_t status = -1;
  std::uint32_t covariance_type = 0;
};

// geometry_msgs/TwistStamped: twist.linear.x.
struct WheelMessage {
  MessageTimes time;
  double speed_m_s = 0.0;
};

// Receives the messages of a recording, each sensor's in bag order.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void onImu(const ImuMessage& m) = 0;
  virtual void onLidar(const LidarMessage& m) = 0;
  virtual void onImage(const ImageMessage& m) = 0;
  virtual void onGnss(const GnssMessage& m) = 0;
  virtual void onWheel(const WheelMessage& m) = 0;
};

}  // namespace metroloc
