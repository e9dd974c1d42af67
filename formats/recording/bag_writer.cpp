#include "formats/recording/bag_writer.h"

#include <geometry_msgs/TwistStamped.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <stdexcept>

namespace metroloc::formats {

struct BagWriter::Impl {
  rosbag::Bag bag;
  std::uint32_t seq = 0;
};

namespace {
ros::Time rosTime(double t) {
  ros::Time r;
  r.fromSec(t);
  return r;
}
template <class M>
void header(M& m, const std::string& frame, double stamp, std::uint32_t seq) {
  m.header.stamp = rosTime(stamp);
  m.header.frame_id = frame;
  m.header.seq = seq;
}
}  // namespace

BagWriter::BagWriter(const std::filesystem::path& file) : impl_(std::make_unique<Impl>()) {
  try {
    impl_->bag.open(file.string(), rosbag::bagmode::Write);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(file.string() + ": cannot open bag for writing: " + e.what());
  }
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {
  }
}

void BagWriter::close() {
  if (impl_ && impl_->bag.isOpen()) impl_->bag.close();
}

void BagWriter::writeImu(const std::string& topic, const std::string& frame, double stamp, double record,
                         const std::array<double, 3>& g, const std::array<double, 3>& a, double gv, double av) {
  sensor_msgs::Imu m;
  header(m, frame, stamp, impl_->seq++);
  m.orientation.w = 1.0;
  m.orientation_covariance[0] = -1.0;  // no orientation estimate (REP 145)
  m.angular_velocity.x = g[0];
  m.angular_velocity.y = g[1];
  m.angular_velocity.z = g[2];
  m.linear_acceleration.x = a[0];
  m.linear_acceleration.y = a[1];
  m.linear_acceleration.z = a[2];
  for (int i = 0; i < 3; ++i) {
    m.angular_velocity_covariance[4 * i] = gv;
    m.linear_acceleration_covariance[4 * i] = av;
  }
  impl_->bag.write(topic, rosTime(record), m);
  ++messages_;
}

void BagWriter::writePointCloud(const std::string& topic, const std::string& frame, double stamp, double record,
                                const std::vector<LidarPointRecord>& points) {
  sensor_msgs::PointCloud2 m;
  header(m, frame, stamp, impl_->seq++);
  const char* names[5] = {"x", "y", "z", "intensity", "time"};
  for (int i = 0; i < 5; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m.fields.push_back(f);
  }
  static_assert(sizeof(LidarPointRecord) == 20, "packed float32 record");
  m.height = 1;
  m.width = static_cast<std::uint32_t>(points.size());
  m.is_bigendian = false;
  m.point_step = sizeof(LidarPointRecord);
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.resize(m.row_step);
  if (!points.empty()) std::memcpy(m.data.data(), points.data(), m.data.size());
  impl_->bag.write(topic, rosTime(record), m);
  ++messages_;
}

std::vector<std::uint8_t> encodeGrayJpeg(int width, int height, const std::vector<std::uint8_t>& pixels, int quality) {
  if (static_cast<int>(pixels.size()) != width * height) throw std::invalid_argument("image size mismatch");
  const cv::Mat img(height, width, CV_8UC1, const_cast<std::uint8_t*>(pixels.data()));
  std::vector<std::uint8_t> out;
  if (!cv::imencode(".jpg", img, out, {cv::IMWRITE_JPEG_QUALITY, quality})) throw std::runtime_error("JPEG encoding failed");
  return out;
}

void BagWriter::writeJpegImage(const std::string& topic, const std::string& frame, double stamp, double record,
                               const std::vector<std::uint8_t>& jpeg) {
  sensor_msgs::CompressedImage m;
  header(m, frame, stamp, impl_->seq++);
  m.format = "mono8; jpeg compressed mono8";
  m.data = jpeg;
  impl_->bag.write(topic, rosTime(record), m);
  ++messages_;
}

void BagWriter::writeMonoImage(const std::string& topic, const std::string& frame, double stamp, double record,
                               int width, int height, const std::vector<std::uint8_t>& pixels) {
  if (static_cast<int>(pixels.size()) != width * height) throw std::invalid_argument("image size mismatch");
  sensor_msgs::Image m;
  header(m, frame, stamp, impl_->seq++);
  m.height = height;
  m.width = width;
  m.encoding = "mono8";
  m.is_bigendian = false;
  m.step = width;
  m.data = pixels;
  impl_->bag.write(topic, rosTime(record), m);
  ++messages_;
}

void BagWriter::writeNavSatFix(const std::string& topic, const std::string& frame, double stamp, double record,
                               double lat, double lon, double h, const std::array<double, 3>& sigma) {
  sensor_msgs::NavSatFix m;
  header(m, frame, stamp, impl_->seq++);
  m.status.status = sensor_msgs::NavSatStatus::STATUS_GBAS_FIX;  // RTK
  m.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
  m.latitude = lat;
  m.longitude = lon;
  m.altitude = h;
  m.position_covariance[0] = sigma[0] * sigma[0];
  m.position_covariance[4] = sigma[1] * sigma[1];
  m.position_covariance[8] = sigma[2] * sigma[2];
  m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  impl_->bag.write(topic, rosTime(record), m);
  ++messages_;
}

void BagWriter::writeSpeed(const std::string& topic, const std::string& frame, double stamp, double record,
                           double speed) {
  geometry_msgs::TwistStamped m;
  header(m, frame, stamp, impl_->seq++);
  m.twist.linear.x = speed;
  impl_->bag.write(topic, rosTime(record), m);
  ++messages_;
}

}  // namespace metroloc::formats
