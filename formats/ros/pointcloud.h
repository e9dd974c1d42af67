#pragma once
// Decoding sensor_msgs/PointCloud2 of any field layout into LiDAR points: fields at any offset
// (unaligned too) of any PointField datatype, padding in point_step, organized clouds (rows
// row_step apart) with NaN pixels, and the per-point time encodings of common drivers
// (rig lidar.time_encoding). Works on a ROS-free view of the message.
#include <cstdint>
#include <string>
#include <vector>

#include "formats/rig.h"
#include "formats/ros/messages.h"

namespace metroloc {

// sensor_msgs/PointField datatypes.
enum PointFieldType : std::uint8_t {
  kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5, kUint32 = 6, kFloat32 = 7, kFloat64 = 8,
};

struct PointFieldInfo {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

// A PointCloud2 without ROS types; `data` points into the message.
struct CloudView {
  std::uint32_t height = 0, width = 0;
  std::vector<PointFieldInfo> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0, row_step = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

// Bytes of one value of a datatype; 0 for an unknown one.
std::size_t pointFieldBytes(std::uint8_t datatype);

class CloudDecoder {
 public:
  explicit CloudDecoder(const LidarRig& rig);

  // Decodes `cloud` (header.stamp `stamp_ns`) into `points` (replacing its content): finite,
  // non-zero returns at least min_range_m away, with t_s since header.stamp. Throws InputError
  // naming the field for a layout it cannot decode (missing field, unknown datatype, field beyond
  // point_step, data shorter than the layout).
  CloudStats decode(const CloudView& cloud, std::int64_t stamp_ns, std::vector<LidarPoint>& points);

 private:
  struct Field {
    std::uint32_t offset = 0;
    std::uint8_t datatype = 0;
  };
  void resolve(const CloudView& cloud);

  LidarRig rig_;
  std::vector<PointFieldInfo> lastFields_;  // layout resolved for (fields, point_step)
  std::uint32_t lastPointStep_ = 0;
  Field x_, y_, z_, intensity_, time_;
  bool hasIntensity_ = false, hasTime_ = false, allFloat32Xyz_ = false;
};

}  // namespace metroloc
