// ROS1 bag libraries without ROS: write sensor_msgs/Imu messages to a bag and read them back.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>

#include <filesystem>

#include <gtest/gtest.h>

TEST(Toolchain, RosbagImuRoundTrip) {
  const auto path = std::filesystem::temp_directory_path() / ("metroloc-bag-" + std::to_string(::getpid()) + ".bag");
  {
    rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
    for (int i = 0; i < 20; ++i) {
      sensor_msgs::Imu m;
      m.header.stamp = ros::Time(1000.0 + i * 0.005);
      m.header.frame_id = "imu";
      m.linear_acceleration.z = 9.81;
      m.angular_velocity.x = 0.001 * i;
      bag.write("/imu", m.header.stamp, m);
    }
  }
  rosbag::Bag bag(path.string(), rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"/imu"}));
  ASSERT_EQ(view.size(), 20u);
  int i = 0;
  for (const auto& mi : view) {
    auto m = mi.instantiate<sensor_msgs::Imu>();
    ASSERT_TRUE(m);
    EXPECT_NEAR(m->header.stamp.toSec(), 1000.0 + i * 0.005, 1e-6);
    EXPECT_DOUBLE_EQ(m->angular_velocity.x, 0.001 * i);
    ++i;
  }
  bag.close();
  std::filesystem::remove(path);
}
