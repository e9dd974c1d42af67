#include "sim_bag.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>

#include <geometry_msgs/TwistStamped.h>
#include <opencv2/imgcodecs.hpp>
#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace metroloc::test {

namespace {

void addField(sensor_msgs::PointCloud2& c, const std::string& name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  c.fields.push_back(f);
}

}  // namespace

SimBagTruth writeSimBag(const fs::path& path, const SimBagOptions& o) {
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SimBagTruth truth;
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  const double nan = std::nan("");

  // Messages of each sensor at its rate; written interleaved in bag-time order.
  struct Pending { double t; int kind; };
  std::vector<Pending> events;
  auto schedule = [&](double hz, int kind) {
    for (int i = 0; i * (1.0 / hz) < o.duration_s - 1e-9; ++i) events.push_back({o.t0_s + i / hz, kind});
  };
  schedule(o.lidar_hz, 0);
  schedule(o.imu_hz, 1);
  if (o.camera) schedule(o.camera_hz, 2);
  if (o.gnss) schedule(o.gnss_hz, 3);
  if (o.wheel) schedule(o.wheel_hz, 4);
  std::stable_sort(events.begin(), events.end(), [](const Pending& a, const Pending& b) { return a.t < b.t; });

  for (const auto& e : events) {
    const ros::Time stamp(e.t);
    const ros::Time bagTime(e.t + o.bag_delay_s);
    const double t_s = stamp.toSec();
    switch (e.kind) {
      case 0: {
        sensor_msgs::PointCloud2 c;
        c.header.stamp = stamp;
        c.header.frame_id = "lidar";
        addField(c, "x", 0, sensor_msgs::PointField::FLOAT32);
        addField(c, "y", 4, sensor_msgs::PointField::FLOAT32);
        addField(c, "z", 8, sensor_msgs::PointField::FLOAT32);
        addField(c, "intensity", 12, sensor_msgs::PointField::FLOAT32);
        addField(c, "time", 16, sensor_msgs::PointField::FLOAT32);
        c.point_step = 20;
        c.height = 1;
        c.width = o.points_per_frame + o.nan_points_per_frame;
        c.row_step = c.width * c.point_step;
        c.is_dense = o.nan_points_per_frame == 0;
        c.data.resize(c.row_step);
        SimBagTruth::Frame frame{t_s, bagTime.toSec(), {}, o.nan_points_per_frame};
        int nanLeft = o.nan_points_per_frame;
        for (std::uint32_t i = 0; i < c.width; ++i) {
          SimBagTruth::Point p;
          const bool isNan = nanLeft > 0 && (i % 3 == 1 || c.width - i <= static_cast<std::uint32_t>(nanLeft));
          p.t = static_cast<float>(0.1 * i / c.width);
          p.x = isNan ? static_cast<float>(nan) : static_cast<float>(10 * u(rng));
          p.y = static_cast<float>(10 * u(rng));
          p.z = static_cast<float>(3 * u(rng));
          p.intensity = static_cast<float>(100 + 100 * u(rng));
          if (isNan) --nanLeft;
          else frame.points.push_back(p);
          std::memcpy(&c.data[i * 20], &p, 20);
        }
        bag.write("/lidar/points", bagTime, c);
        truth.frames.push_back(std::move(frame));
        break;
      }
      case 1: {
        sensor_msgs::Imu m;
        m.header.stamp = stamp;
        m.header.frame_id = "imu";
        SimBagTruth::Imu s{t_s, {0.01 * u(rng), 0.01 * u(rng), 0.1 * u(rng)}, {0.2 * u(rng), 0.2 * u(rng), 9.81 + 0.1 * u(rng)}};
        m.angular_velocity.x = s.gyro[0], m.angular_velocity.y = s.gyro[1], m.angular_velocity.z = s.gyro[2];
        m.linear_acceleration.x = s.accel[0], m.linear_acceleration.y = s.accel[1], m.linear_acceleration.z = s.accel[2];
        bag.write("/imu/data", bagTime, m);
        truth.imu.push_back(s);
        break;
      }
      case 2: {
        cv::Mat gray(o.image_height, o.image_width, CV_8UC1);
        for (int r = 0; r < gray.rows; ++r)
          for (int q = 0; q < gray.cols; ++q) gray.at<std::uint8_t>(r, q) = static_cast<std::uint8_t>(128 + 100 * u(rng));
        SimBagTruth::Image img{t_s, {}};
        if (o.raw_image_encoding.empty()) {
          sensor_msgs::CompressedImage m;
          m.header.stamp = stamp;
          m.format = "mono8; jpeg compressed mono8";
          cv::imencode(".jpg", gray, m.data);
          img.bytes = m.data;
          bag.write("/camera/image/compressed", bagTime, m);
        } else {
          sensor_msgs::Image m;
          m.header.stamp = stamp;
          m.encoding = o.raw_image_encoding;
          m.width = o.image_width;
          m.height = o.image_height;
          const int channels = o.raw_image_encoding == "mono8" ? 1 : 3;
          m.step = o.image_width * channels + 4;  // padded rows
          m.data.resize(static_cast<std::size_t>(m.step) * m.height);
          for (auto& b : m.data) b = static_cast<std::uint8_t>(128 + 100 * u(rng));
          img.bytes = m.data;
          bag.write("/camera/image/compressed", bagTime, m);
        }
        truth.images.push_back(std::move(img));
        break;
      }
      case 3: {
        sensor_msgs::NavSatFix m;
        m.header.stamp = stamp;
        SimBagTruth::Fix f{t_s, 48.1 + 1e-5 * u(rng), 11.5 + 1e-5 * u(rng), 520 + u(rng), {}, 2};
        for (int i = 0; i < 9; ++i) f.cov[i] = i % 4 == 0 ? 4e-4 : 0.0;
        m.latitude = f.lat, m.longitude = f.lon, m.altitude = f.h;
        for (int i = 0; i < 9; ++i) m.position_covariance[i] = f.cov[i];
        m.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
        m.status.status = static_cast<std::int8_t>(f.status);
        bag.write("/gnss/fix", bagTime, m);
        truth.fixes.push_back(f);
        break;
      }
      case 4: {
        geometry_msgs::TwistStamped m;
        m.header.stamp = stamp;
        SimBagTruth::Wheel w{t_s, 11.0 + u(rng)};
        m.twist.linear.x = w.speed;
        bag.write("/wheel/speed", bagTime, m);
        truth.wheel.push_back(w);
        break;
      }
    }
  }
  bag.close();
  return truth;
}

std::string simRigYaml(const SimBagOptions& o) {
  std::ostringstream y;
  y << "rig:\n  name: test-sim\n  stamp_source: " << o.stamp_source << "\n"
    << "lidar:\n  topic: /lidar/points\n  T_imu_lidar: {translation_m: [0.0, 0.0, 0.1], rotation_xyzw: [0, 0, 0, 1]}\n"
    << "  fields: {x: x, y: y, z: z, intensity: intensity, time: time}\n  time_encoding: relative_s\n"
    << "  sweep_s: 0.1\n  rate_hz: " << o.lidar_hz << "\n"
    << "imu:\n  topic: /imu/data\n  accel_unit: m/s2\n  gyro_unit: rad/s\n  rate_hz: " << o.imu_hz << "\n";
  if (o.camera)
    y << "camera:\n  topic: /camera/image/compressed\n"
      << "  T_imu_camera: {translation_m: [0.2, 0.0, 0.0], rotation_xyzw: [-0.5, 0.5, -0.5, 0.5]}\n"
      << "  width: " << o.image_width << "\n  height: " << o.image_height << "\n"
      << "  intrinsics: {fx: 50.0, fy: 50.0, cx: 32.0, cy: 24.0}\n  distortion: [0.0, 0.0, 0.0, 0.0]\n"
      << "  time_offset_s: " << o.camera_time_offset_s << "\n  rate_hz: " << o.camera_hz << "\n";
  if (o.gnss) y << "gnss:\n  topic: /gnss/fix\n  lever_arm_m: [0.0, 0.0, 1.5]\n  rate_hz: " << o.gnss_hz << "\n";
  if (o.wheel) y << "wheel:\n  topic: /wheel/speed\n  rate_hz: " << o.wheel_hz << "\n";
  return y.str();
}

fs::path makeTempDir(const std::string& name) {
  static int counter = 0;
  const fs::path d = fs::temp_directory_path() /
                     ("metroloc-" + name + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

std::string readText(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

StageResult runIngest(const fs::path& run, const std::string& args) {
  const fs::path err = run.parent_path() / (run.filename().string() + ".stderr");
  const std::string cmd = std::string(METROLOC_INGEST_BIN) + " --run '" + run.string() + "' --quiet " + args + " > /dev/null 2> '" +
                          err.string() + "'";
  const int status = std::system(cmd.c_str());
  StageResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = readText(err);
  return r;
}

}  // namespace metroloc::test
