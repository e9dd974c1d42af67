#include "formats/ros/bag_reader.h"

#include <cmath>
#include <map>

#include <geometry_msgs/TwistStamped.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include "formats/ros/compressed_image.h"
#include "formats/ros/pointcloud.h"
#include "stagekit/errors.h"

namespace metroloc {

namespace {

constexpr double kStandardGravity_m_s2 = 9.80665;
constexpr double kDegree_rad = M_PI / 180.0;

enum class Kind { kLidar, kImu, kCompressedImage, kRawImage, kGnss, kWheel };

struct TopicRoute {
  Kind kind;
  std::string rigKey;  // "lidar.topic", ... for messages
};

std::int64_t ns(const ros::Time& t) { return static_cast<std::int64_t>(t.toNSec()); }

std::string seconds(std::int64_t t_ns) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9f", static_cast<double>(t_ns) * 1e-9);
  return buf;
}

template <class M>
const char* typeOf() {
  return ros::message_traits::DataType<M>::value();
}
template <class M>
const char* md5Of() {
  return ros::message_traits::MD5Sum<M>::value();
}

// Deserializes the message into a reused object (its vectors keep their capacity).
template <class M>
void decodeInto(const rosbag::MessageInstance& mi, std::vector<std::uint8_t>& buffer, M& msg) {
  buffer.resize(mi.size());
  ros::serialization::OStream out(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  mi.write(out);
  ros::serialization::IStream in(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
  ros::serialization::deserialize(in, msg);
  if (in.getLength() != 0)
    throw InputError(std::string("cannot decode ") + typeOf<M>() + ": " + std::to_string(in.getLength()) +
                     " bytes left over after the message");
}

ImageEncoding rawEncoding(const std::string& e) {
  if (e == "mono8" || e == "8UC1") return ImageEncoding::kMono8;
  if (e == "bgr8") return ImageEncoding::kBgr8;
  if (e == "rgb8") return ImageEncoding::kRgb8;
  throw InputError("sensor_msgs/Image encoding '" + e + "' is not supported (mono8, bgr8, rgb8)");
}

}  // namespace

struct RosbagRecording::Impl {
  Rig rig;
  std::vector<BagFileInfo> files;
  std::vector<std::unique_ptr<rosbag::Bag>> bags;
  std::map<std::string, TopicRoute> routes;  // topic -> what it carries
  std::uint64_t messages = 0;

  // Reused between messages.
  std::vector<std::uint8_t> buffer;
  sensor_msgs::PointCloud2 cloud;
  sensor_msgs::Imu imu;
  sensor_msgs::CompressedImage compressed;
  sensor_msgs::Image image;
  sensor_msgs::NavSatFix fix;
  geometry_msgs::TwistStamped twist;
  CloudView view;
  std::vector<LidarPoint> points;
  std::unique_ptr<CloudDecoder> decoder;

  void dispatch(const rosbag::MessageInstance& mi, const TopicRoute& route, MessageSink& sink);
};

RosbagRecording::RosbagRecording(std::vector<std::filesystem::path> bags, const Rig& rig) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.rig = rig;
  m.decoder = std::make_unique<CloudDecoder>(rig.lidar);
  if (bags.empty()) throw InputError("no bag files given");

  // topic -> datatype and md5 over all bags, and the bags that have it.
  std::map<std::string, std::pair<std::string, std::string>> types;
  for (const auto& path : bags) {
    BagFileInfo info;
    info.path = path;
    info.file = checkBagFile(path);
    auto bag = std::make_unique<rosbag::Bag>();
    try {
      bag->open(path.string(), rosbag::bagmode::Read);
      rosbag::View all(*bag);
      std::map<std::string, BagTopicInfo> topics;
      for (const rosbag::ConnectionInfo* c : all.getConnections()) {
        auto& t = topics[c->topic];
        t.topic = c->topic;
        t.datatype = c->datatype;
        const auto seen = types.find(c->topic);
        if (seen != types.end() && (seen->second.first != c->datatype || seen->second.second != c->md5sum))
          throw InputError(path.string() + ": topic '" + c->topic + "' carries both " + seen->second.first + " and " + c->datatype);
        types[c->topic] = {c->datatype, c->md5sum};
      }
      for (auto& [name, t] : topics) {
        rosbag::View one(*bag, rosbag::TopicQuery(name));
        t.messages = one.size();
        info.topics.push_back(t);
      }
      if (all.size() > 0) {
        info.t_first_bag_ns = ns(all.getBeginTime());
        info.t_last_bag_ns = ns(all.getEndTime());
      }
    } catch (const rosbag::BagException& e) {
      throw InputError(path.string() + ": " + e.what());
    }
    m.files.push_back(std::move(info));
    m.bags.push_back(std::move(bag));
  }

  const std::string where = bags.size() == 1 ? bags.front().string() : bags.front().parent_path().string() + " (" +
                                                                           std::to_string(bags.size()) + " bags)";
  auto require = [&](const std::string& topic, const std::string& rigKey, std::vector<std::pair<const char*, const char*>> ok,
                     std::vector<Kind> kinds) {
    const auto t = types.find(topic);
    if (t == types.end()) {
      std::string list;
      for (const auto& [name, type] : types) list += (list.empty() ? "" : ", ") + name + " (" + type.first + ")";
      throw InputError(where + ": topic '" + topic + "' (rig " + rigKey + ") is not in the recording; it has: " +
                       (list.empty() ? "no topics" : list));
    }
    for (std::size_t i = 0; i < ok.size(); ++i) {
      if (t->second.first != ok[i].first) continue;
      if (t->second.second != ok[i].second)
        throw InputError(where + ": topic '" + topic + "': " + t->second.first + " with md5sum " + t->second.second +
                         ", this build reads md5sum " + ok[i].second);
      m.routes[topic] = TopicRoute{kinds[i], rigKey};
      return;
    }
    std::string expected;
    for (const auto& o : ok) expected += (expected.empty() ? "" : " or ") + std::string(o.first);
    throw InputError(where + ": topic '" + topic + "' (rig " + rigKey + ") carries " + t->second.first + ", expected " + expected);
  };
  require(rig.lidar.topic, "lidar.topic", {{typeOf<sensor_msgs::PointCloud2>(), md5Of<sensor_msgs::PointCloud2>()}}, {Kind::kLidar});
  require(rig.imu.topic, "imu.topic", {{typeOf<sensor_msgs::Imu>(), md5Of<sensor_msgs::Imu>()}}, {Kind::kImu});
  if (rig.camera)
    require(rig.camera->topic, "camera.topic",
            {{typeOf<sensor_msgs::CompressedImage>(), md5Of<sensor_msgs::CompressedImage>()},
             {typeOf<sensor_msgs::Image>(), md5Of<sensor_msgs::Image>()}},
            {Kind::kCompressedImage, Kind::kRawImage});
  if (rig.gnss) require(rig.gnss->topic, "gnss.topic", {{typeOf<sensor_msgs::NavSatFix>(), md5Of<sensor_msgs::NavSatFix>()}}, {Kind::kGnss});
  if (rig.wheel)
    require(rig.wheel->topic, "wheel.topic", {{typeOf<geometry_msgs::TwistStamped>(), md5Of<geometry_msgs::TwistStamped>()}}, {Kind::kWheel});

  for (const auto& f : m.files)
    for (const auto& t : f.topics)
      if (m.routes.count(t.topic)) m.messages += t.messages;
}

RosbagRecording::~RosbagRecording() = default;

const std::vector<BagFileInfo>& RosbagRecording::files() const { return impl_->files; }
std::uint64_t RosbagRecording::messageCount() const { return impl_->messages; }

void RosbagRecording::Impl::dispatch(const rosbag::MessageInstance& mi, const TopicRoute& route, MessageSink& sink) {
  MessageTimes time;
  time.bag_ns = ns(mi.getTime());
  switch (route.kind) {
    case Kind::kLidar: {
      decodeInto(mi, buffer, cloud);
      time.stamp_ns = ns(cloud.header.stamp);
      view.height = cloud.height;
      view.width = cloud.width;
      view.is_bigendian = cloud.is_bigendian;
      view.point_step = cloud.point_step;
      view.row_step = cloud.row_step;
      view.data = cloud.data.data();
      view.size = cloud.data.size();
      view.fields.resize(cloud.fields.size());
      for (std::size_t i = 0; i < cloud.fields.size(); ++i)
        view.fields[i] = PointFieldInfo{cloud.fields[i].name, cloud.fields[i].offset, cloud.fields[i].datatype, cloud.fields[i].count};
      LidarMessage out;
      out.time = time;
      out.stats = decoder->decode(view, time.stamp_ns, points);
      out.points = &points;
      out.width = cloud.width;
      out.height = cloud.height;
      sink.onLidar(out);
      break;
    }
    case Kind::kImu: {
      decodeInto(mi, buffer, imu);
      time.stamp_ns = ns(imu.header.stamp);
      const double a = rig.imu.accel_unit == AccelUnit::kStandardGravity ? kStandardGravity_m_s2 : 1.0;
      const double w = rig.imu.gyro_unit == GyroUnit::kDegreesPerSecond ? kDegree_rad : 1.0;
      ImuMessage out;
      out.time = time;
      out.gyro_rad_s = {imu.angular_velocity.x * w, imu.angular_velocity.y * w, imu.angular_velocity.z * w};
      out.accel_m_s2 = {imu.linear_acceleration.x * a, imu.linear_acceleration.y * a, imu.linear_acceleration.z * a};
      sink.onImu(out);
      break;
    }
    case Kind::kCompressedImage: {
      decodeInto(mi, buffer, compressed);
      time.stamp_ns = ns(compressed.header.stamp);
      const auto info = probeCompressedImage(compressed.data.data(), compressed.data.size());
      if (!info)
        throw InputError("sensor_msgs/CompressedImage (format '" + compressed.format + "', " +
                         std::to_string(compressed.data.size()) + " bytes) is neither a JPEG nor a PNG image");
      ImageMessage out;
      out.time = time;
      out.encoding = info->encoding;
      out.width = info->width;
      out.height = info->height;
      out.data = compressed.data.data();
      out.bytes = compressed.data.size();
      sink.onImage(out);
      break;
    }
    case Kind::kRawImage: {
      decodeInto(mi, buffer, image);
      time.stamp_ns = ns(image.header.stamp);
      ImageMessage out;
      out.time = time;
      out.encoding = rawEncoding(image.encoding);
      const std::uint32_t channels = out.encoding == ImageEncoding::kMono8 ? 1 : 3;
      if (image.is_bigendian && channels != 1) throw InputError("sensor_msgs/Image is_bigendian is not supported");
      if (image.step < image.width * channels || image.data.size() < std::uint64_t{image.step} * image.height)
        throw InputError("sensor_msgs/Image " + std::to_string(image.width) + "x" + std::to_string(image.height) + " " +
                         image.encoding + ": step " + std::to_string(image.step) + " and " + std::to_string(image.data.size()) +
                         " bytes of data do not hold it");
      out.width = image.width;
      out.height = image.height;
      out.step = image.step;
      out.data = image.data.data();
      out.bytes = std::size_t{image.step} * image.height;
      sink.onImage(out);
      break;
    }
    case Kind::kGnss: {
      decodeInto(mi, buffer, fix);
      time.stamp_ns = ns(fix.header.stamp);
      GnssMessage out;
      out.time = time;
      out.lat_deg = fix.latitude;
      out.lon_deg = fix.longitude;
      out.h_m = fix.altitude;
      for (int i = 0; i < 9; ++i) out.covariance_enu_m2[i] = fix.position_covariance[i];
      out.status = fix.status.status;
      out.covariance_type = fix.position_covariance_type;
      sink.onGnss(out);
      break;
    }
    case Kind::kWheel: {
      decodeInto(mi, buffer, twist);
      time.stamp_ns = ns(twist.header.stamp);
      WheelMessage out;
      out.time = time;
      out.speed_m_s = twist.twist.linear.x;
      sink.onWheel(out);
      break;
    }
  }
}

void RosbagRecording::read(MessageSink& sink, const std::function<void(std::uint64_t)>& progress) {
  Impl& m = *impl_;
  std::vector<std::string> topics;
  for (const auto& [topic, route] : m.routes) topics.push_back(topic);
  std::uint64_t done = 0;
  for (std::size_t b = 0; b < m.bags.size(); ++b) {
    const std::string bagName = m.files[b].path.string();
    std::map<std::string, std::uint64_t> index;  // per topic
    std::string last = "the first message";
    try {
      rosbag::View view(*m.bags[b], rosbag::TopicQuery(topics));
      for (const rosbag::MessageInstance& mi : view) {
        const std::string& topic = mi.getTopic();
        const TopicRoute& route = m.routes.at(topic);
        const std::string what = topic + ": message " + std::to_string(index[topic]++) + " (bag time " + seconds(ns(mi.getTime())) + " s)";
        try {
          m.dispatch(mi, route, sink);
        } catch (const InputError& e) {
          throw InputError(bagName + ": " + what + ": " + e.what());
        } catch (const rosbag::BagException& e) {
          throw InputError(bagName + ": " + what + ": cannot read: " + e.what());
        } catch (const ros::Exception& e) {
          throw InputError(bagName + ": " + what + ": cannot decode " + mi.getDataType() + ": " + e.what());
        }
        last = what;
        ++done;
        if (progress) progress(done);
      }
    } catch (const rosbag::BagException& e) {
      throw InputError(bagName + ": reading after " + last + ": " + e.what());
    }
  }
}

}  // namespace metroloc
