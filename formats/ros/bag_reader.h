#pragma once
// Reads a recording of ROS1 bags (rosbag_storage, no ROS install) message by message and hands
// each sensor's messages, decoded, to a MessageSink: sensor_msgs/PointCloud2 (any layout, see
// pointcloud.h), sensor_msgs/Imu (m/s2 or g, rad/s or deg/s), sensor_msgs/CompressedImage (JPEG,
// PNG) and sensor_msgs/Image (mono8, bgr8, rgb8), sensor_msgs/NavSatFix, geometry_msgs/TwistStamped.
// Memory is bounded by the largest message. No ROS or boost header is included here.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "formats/rig.h"
#include "formats/ros/bag_file.h"
#include "formats/ros/messages.h"

namespace metroloc {

struct BagTopicInfo {
  std::string topic;
  std::string datatype;
  std::uint64_t messages = 0;
};

struct BagFileInfo {
  std::filesystem::path path;
  BagFileSummary file;
  std::int64_t t_first_bag_ns = 0, t_last_bag_ns = 0;  // record times of its first and last message
  std::vector<BagTopicInfo> topics;                     // every topic in the bag
};

class RosbagRecording {
 public:
  // Opens the bags (read in this order, so split recordings are given oldest first) and checks
  // them: intact files (bag_file.h), the rig's lidar and imu topics present (and camera, gnss,
  // wheel when the rig has them), each of the expected message type. InputError names the file
  // and the topic otherwise.
  RosbagRecording(std::vector<std::filesystem::path> bags, const Rig& rig);
  ~RosbagRecording();

  const std::vector<BagFileInfo>& files() const;
  // Messages on the rig's topics, all bags.
  std::uint64_t messageCount() const;

  // Streams every message on the rig's topics to `sink`, bag after bag in record-time order;
  // `progress(done)` after each. InputError names the bag, topic and message for anything that
  // cannot be read or decoded (and passes on, with that prefix, any InputError of the sink).
  void read(MessageSink& sink, const std::function<void(std::uint64_t)>& progress = {});

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc
