// The bag file check (formats/ros/bag_file.h): intact bags pass; cut, unindexed and foreign files
// are refused naming the file and the byte offset.
#include <fstream>

#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>

#include <gtest/gtest.h>

#include "formats/ros/bag_file.h"
#include "sim_bag.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

std::string checkError(const fs::path& bag) {
  try {
    checkBagFile(bag);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

fs::path writeImuBag(const fs::path& dir, int n) {
  const fs::path path = dir / "imu.bag";
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  bag.setChunkThreshold(4096);  // several chunks
  for (int i = 0; i < n; ++i) {
    sensor_msgs::Imu m;
    m.header.stamp = ros::Time(10.0 + 0.01 * i);
    bag.write("/imu", m.header.stamp, m);
  }
  bag.close();
  return path;
}

}  // namespace

TEST(BagFile, AnIntactBagPasses) {
  const fs::path dir = test::makeTempDir("bagfile");
  const fs::path bag = writeImuBag(dir, 200);
  const BagFileSummary s = checkBagFile(bag);
  EXPECT_EQ(s.bytes, fs::file_size(bag));
  EXPECT_EQ(s.connection_count, 1u);
  EXPECT_GT(s.chunk_count, 3u);
  EXPECT_GT(s.index_pos, 4096u);
  EXPECT_LT(s.index_pos, s.bytes);
  fs::remove_all(dir);
}

TEST(BagFile, ACutBagNamesTheByteWhereItEnds) {
  const fs::path dir = test::makeTempDir("bagfile");
  const fs::path bag = writeImuBag(dir, 200);
  const auto size = fs::file_size(bag);
  const fs::path cut = dir / "cut.bag";
  // Cut inside the bag header, inside a chunk, and inside the index.
  for (std::uintmax_t at : {std::uintmax_t{100}, std::uintmax_t{6000}, size / 2, size - 10}) {
    SCOPED_TRACE(at);
    fs::copy_file(bag, cut, fs::copy_options::overwrite_existing);
    fs::resize_file(cut, at);
    const std::string err = checkError(cut);
    EXPECT_EQ(err.rfind(cut.string() + ": truncated at byte " + std::to_string(at), 0), 0u) << err;
  }
  fs::remove_all(dir);
}

TEST(BagFile, UnindexedAndForeignFilesAreRefused) {
  const fs::path dir = test::makeTempDir("bagfile");
  const fs::path bag = writeImuBag(dir, 50);
  {  // index_pos zeroed, as a recorder killed before closing leaves it
    std::string bytes = test::readText(bag);
    const auto pos = bytes.find("index_pos=");
    ASSERT_NE(pos, std::string::npos);
    std::fill(bytes.begin() + pos + 10, bytes.begin() + pos + 18, '\0');
    std::ofstream(dir / "open.bag", std::ios::binary) << bytes;
    EXPECT_NE(checkError(dir / "open.bag").find("open.bag: not indexed (bag header index_pos is 0"), std::string::npos);
  }
  test::writeText(dir / "text.bag", "hello, I am not a bag\n");
  EXPECT_EQ(checkError(dir / "text.bag"), (dir / "text.bag").string() + ": byte 0: not a ROS1 bag 2.0 (no '#ROSBAG V2.0' line)");
  EXPECT_EQ(checkError(dir / "none.bag"), (dir / "none.bag").string() + ": cannot open");
  fs::remove_all(dir);
}
