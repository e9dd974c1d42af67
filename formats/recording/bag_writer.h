#pragma once
// Writes a vehicle recording as a ROS1 bag (format 2.0, uncompressed), message by message, in the
// message types real drivers publish. No ROS headers here: they stay in the .cpp.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace metroloc::formats {

struct LidarPointRecord {
  float x, y, z, intensity, time_s;  // LiDAR frame, metres; time since the header stamp
};

// JPEG bytes of an 8-bit grey image (thread-safe).
std::vector<std::uint8_t> encodeGrayJpeg(int width, int height, const std::vector<std::uint8_t>& pixels, int quality);

class BagWriter {
 public:
  explicit BagWriter(const std::filesystem::path& file);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // Each message has a header stamp and a record (receive) time; both in seconds.
  void writeImu(const std::string& topic, const std::string& frame, double stamp_s, double record_s,
                const std::array<double, 3>& gyro_rad_s, const std::array<double, 3>& accel_m_s2,
                double gyro_var, double accel_var);
  // sensor_msgs/PointCloud2 with FLOAT32 fields x, y, z, intensity, time (relative seconds), unorganized.
  void writePointCloud(const std::string& topic, const std::string& frame, double stamp_s, double record_s,
                       const std::vector<LidarPointRecord>& points);
  // sensor_msgs/CompressedImage with JPEG bytes (from encodeGrayJpeg), or sensor_msgs/Image mono8.
  void writeJpegImage(const std::string& topic, const std::string& frame, double stamp_s, double record_s,
                      const std::vector<std::uint8_t>& jpeg);
  void writeMonoImage(const std::string& topic, const std::string& frame, double stamp_s, double record_s, int width,
                      int height, const std::vector<std::uint8_t>& pixels);
  void writeNavSatFix(const std::string& topic, const std::string& frame, double stamp_s, double record_s,
                      double lat_deg, double lon_deg, double h_m, const std::array<double, 3>& sigma_enu_m);
  // geometry_msgs/TwistStamped with twist.linear.x the speed.
  void writeSpeed(const std::string& topic, const std::string& frame, double stamp_s, double record_s, double speed_mps);

  std::uint64_t messages() const { return messages_; }
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t messages_ = 0;
};

}  // namespace metroloc::formats
