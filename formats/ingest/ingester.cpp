#include "formats/ingest/ingester.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "stagekit/errors.h"

namespace metroloc {

namespace {

using json = nlohmann::ordered_json;

// One field of a record, for streams.json.
json field(const char* name, const char* type, std::size_t offset, int count = 1) {
  json f = {{"name", name}, {"type", type}, {"offset", offset}};
  if (count != 1) f["count"] = count;
  return f;
}

json imuLayout() {
  return json::array({field("t_s", "f64", offsetof(ImuSample, t_s)), field("gyro_rad_s", "f64", offsetof(ImuSample, gyro_rad_s), 3),
                      field("accel_m_s2", "f64", offsetof(ImuSample, accel_m_s2), 3), field("flags", "u32", offsetof(ImuSample, flags)),
                      field("reserved", "u32", offsetof(ImuSample, reserved))});
}
json lidarPointLayout() {
  return json::array({field("x_m", "f32", offsetof(LidarPoint, x_m)), field("y_m", "f32", offsetof(LidarPoint, y_m)),
                      field("z_m", "f32", offsetof(LidarPoint, z_m)), field("intensity", "f32", offsetof(LidarPoint, intensity)),
                      field("t_s", "f32", offsetof(LidarPoint, t_s))});
}
json lidarIndexLayout() {
  return json::array({field("t_start_s", "f64", offsetof(LidarFrameEntry, t_start_s)),
                      field("t_bag_s", "f64", offsetof(LidarFrameEntry, t_bag_s)),
                      field("first_point", "u64", offsetof(LidarFrameEntry, first_point)),
                      field("point_count", "u32", offsetof(LidarFrameEntry, point_count)),
                      field("dropped_count", "u32", offsetof(LidarFrameEntry, dropped_count)),
                      field("t_point_min_s", "f32", offsetof(LidarFrameEntry, t_point_min_s)),
                      field("t_point_max_s", "f32", offsetof(LidarFrameEntry, t_point_max_s)),
                      field("sweep_s", "f32", offsetof(LidarFrameEntry, sweep_s)),
                      field("reserved", "u32", offsetof(LidarFrameEntry, reserved))});
}
json cameraIndexLayout() {
  return json::array({field("t_s", "f64", offsetof(CameraImageEntry, t_s)), field("offset", "u64", offsetof(CameraImageEntry, offset)),
                      field("bytes", "u64", offsetof(CameraImageEntry, bytes)), field("width", "u32", offsetof(CameraImageEntry, width)),
                      field("height", "u32", offsetof(CameraImageEntry, height)), field("step", "u32", offsetof(CameraImageEntry, step)),
                      field("encoding", "u32", offsetof(CameraImageEntry, encoding))});
}
json gnssLayout() {
  return json::array({field("t_s", "f64", offsetof(GnssFix, t_s)), field("lat_deg", "f64", offsetof(GnssFix, lat_deg)),
                      field("lon_deg", "f64", offsetof(GnssFix, lon_deg)), field("h_m", "f64", offsetof(GnssFix, h_m)),
                      field("covariance_enu_m2", "f64", offsetof(GnssFix, covariance_enu_m2), 9),
                      field("status", "i32", offsetof(GnssFix, status)),
                      field("covariance_type", "u32", offsetof(GnssFix, covariance_type))});
}
json wheelLayout() {
  return json::array({field("t_s", "f64", offsetof(WheelSpeed, t_s)), field("speed_m_s", "f64", offsetof(WheelSpeed, speed_m_s))});
}

json stream(const char* file, const char* magic, std::size_t recordBytes, std::uint64_t count, const StreamCheck& check, json fields) {
  return {{"file", file}, {"magic", std::string(magic)}, {"record_bytes", recordBytes}, {"count", count},
          {"t_first_s", check.kept() ? json(check.firstTime_s()) : json()},
          {"t_last_s", check.kept() ? json(check.lastTime_s()) : json()}, {"fields", std::move(fields)}};
}

void writeText(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  out.flush();
  if (!out) throw std::runtime_error(file.string() + ": write failed");
}

std::string fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

Ingester::Ingester(const std::filesystem::path& outDir, const Rig& rig, const IngestConfig& config)
    : out_(outDir), rig_(rig), config_(config),
      writer_(outDir, rig.camera.has_value(), rig.gnss.has_value(), rig.wheel.has_value()),
      lidarCheck_("lidar", rig.lidar.rate_hz, rig.stamp_source, 0.0, config),
      imuCheck_("imu", rig.imu.rate_hz, rig.stamp_source, 0.0, config) {
  if (rig.camera)
    cameraCheck_ = std::make_unique<StreamCheck>("camera", rig.camera->rate_hz, rig.stamp_source, rig.camera->time_offset_s, config);
  if (rig.gnss) gnssCheck_ = std::make_unique<StreamCheck>("gnss", rig.gnss->rate_hz, rig.stamp_source, 0.0, config);
  if (rig.wheel) wheelCheck_ = std::make_unique<StreamCheck>("wheel", rig.wheel->rate_hz, rig.stamp_source, 0.0, config);
}

Ingester::~Ingester() = default;

void Ingester::onImu(const ImuMessage& m) {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(m.gyro_rad_s[i]) || !std::isfinite(m.accel_m_s2[i])) {
      ++imu_.nonfinite;
      return;
    }
  const auto t = imuCheck_.accept(m.time);
  if (!t) return;
  ImuSample s{};
  s.t_s = *t;
  for (int i = 0; i < 3; ++i) {
    s.gyro_rad_s[i] = m.gyro_rad_s[i];
    s.accel_m_s2[i] = m.accel_m_s2[i];
  }
  if (const auto& limit = rig_.imu.saturation) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(s.gyro_rad_s[i]) >= limit->gyro_rad_s) s.flags |= kImuGyroSaturatedX << i, ++imu_.gyroAxes;
      if (std::abs(s.accel_m_s2[i]) >= limit->accel_m_s2) s.flags |= kImuAccelSaturatedX << i, ++imu_.accelAxes;
    }
    if (s.flags) {
      ++imu_.saturatedSamples;
      if (imu_.events.size() < static_cast<std::size_t>(std::max(0, config_.max_listed_events))) {
        json axes = json::array();
        static const char* names[6] = {"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
        for (int b = 0; b < 6; ++b)
          if (s.flags & (1u << b)) axes.push_back(names[b]);
        imu_.events.push_back({{"t_s", s.t_s}, {"axes", axes}});
      }
    }
  }
  writer_.addImu(s);
}

void Ingester::onLidar(const LidarMessage& m) {
  lidar_.total += m.stats.total;
  lidar_.nan += m.stats.nan;
  lidar_.zero += m.stats.zero;
  lidar_.below_min_range += m.stats.below_min_range;
  lidar_.bad_time += m.stats.bad_time;
  const auto t = lidarCheck_.accept(m.time);
  if (!t) return;
  const std::uint64_t kept = m.points->size();
  LidarFrameEntry e{};
  e.t_start_s = *t;
  e.t_bag_s = nsToSeconds(m.time.bag_ns);
  e.dropped_count = static_cast<std::uint32_t>(m.stats.total - kept);
  e.t_point_min_s = static_cast<float>(m.stats.t_point_min_s);
  e.t_point_max_s = static_cast<float>(m.stats.t_point_max_s);
  e.sweep_s = static_cast<float>(rig_.lidar.sweep_s);
  writer_.addLidarFrame(e, m.points->data(), kept);
  if (kept == 0) ++lidar_.emptyFrames;
  const bool firstFrame = writer_.lidarFrameCount() == 1;
  lidar_.minPerFrame = firstFrame ? kept : std::min(lidar_.minPerFrame, kept);
  lidar_.maxPerFrame = firstFrame ? kept : std::max(lidar_.maxPerFrame, kept);
  if (kept > 0) {
    lidar_.tMin_s = lidar_.anyPoint ? std::min(lidar_.tMin_s, m.stats.t_point_min_s) : m.stats.t_point_min_s;
    lidar_.tMax_s = lidar_.anyPoint ? std::max(lidar_.tMax_s, m.stats.t_point_max_s) : m.stats.t_point_max_s;
    lidar_.anyPoint = true;
  }
}

void Ingester::onImage(const ImageMessage& m) {
  const auto t = cameraCheck_->accept(m.time);
  if (!t) return;
  CameraImageEntry e{};
  e.t_s = *t;
  e.width = m.width;
  e.height = m.height;
  e.step = m.step;
  e.encoding = m.encoding;
  if (m.encoding == ImageEncoding::kJpeg) ++camera_.jpeg;
  else if (m.encoding == ImageEncoding::kPng) ++camera_.png;
  else ++camera_.raw;
  if (static_cast<int>(m.width) != rig_.camera->width || static_cast<int>(m.height) != rig_.camera->height) ++camera_.sizeMismatch;
  writer_.addCameraImage(e, m.data, m.bytes);
}

void Ingester::onGnss(const GnssMessage& m) {
  if (!std::isfinite(m.lat_deg) || !std::isfinite(m.lon_deg) || !std::isfinite(m.h_m)) {
    ++gnss_.nonfinite;
    return;
  }
  const auto t = gnssCheck_->accept(m.time);
  if (!t) return;
  GnssFix f{};
  f.t_s = *t;
  f.lat_deg = m.lat_deg;
  f.lon_deg = m.lon_deg;
  f.h_m = m.h_m;
  for (int i = 0; i < 9; ++i) f.covariance_enu_m2[i] = m.covariance_enu_m2[i];
  f.status = m.status;
  f.covariance_type = m.covariance_type;
  if (m.status < 0) ++gnss_.noFix;
  else if (m.status == 0) ++gnss_.fix;
  else if (m.status == 1) ++gnss_.sbas;
  else ++gnss_.gbas;
  writer_.addGnss(f);
}

void Ingester::onWheel(const WheelMessage& m) {
  if (!std::isfinite(m.speed_m_s)) {
    ++wheel_.nonfinite;
    return;
  }
  const auto t = wheelCheck_->accept(m.time);
  if (!t) return;
  const bool first = writer_.wheelCount() == 0;
  wheel_.min_m_s = first ? m.speed_m_s : std::min(wheel_.min_m_s, m.speed_m_s);
  wheel_.max_m_s = first ? m.speed_m_s : std::max(wheel_.max_m_s, m.speed_m_s);
  writer_.addWheel(WheelSpeed{*t, m.speed_m_s});
}

void Ingester::warnAbout(const std::string& sensor, const StreamCheck& c) {
  auto flag = [&](const char* what, std::uint64_t n, const std::string& text) {
    if (n == 0) return;
    flags_.push_back(sensor + "." + what);
    warnings_.push_back(sensor + ": " + std::to_string(n) + " " + text);
  };
  flag("gaps", c.gaps(), "gaps longer than " + fmt("%g", config_.gap_factor) + " periods");
  flag("duplicates", c.duplicates(), "duplicate stamps (messages dropped)");
  flag("out_of_order", c.outOfOrder(), "out-of-order stamps (messages dropped)");
  flag("clock_jumps", c.clockJumps(), "clock jumps (header stamp and bag time stepped apart by more than " +
                                          fmt("%g", config_.clock_jump_s) + " s)");
  const double nominal = c.nominalRate_hz();
  if (c.kept() >= 2 && std::abs(c.rate_hz() / nominal - 1.0) > config_.rate_tolerance) {
    flags_.push_back(sensor + ".rate");
    warnings_.push_back(sensor + ": " + fmt("measured rate %.3f Hz, the rig says %g Hz", c.rate_hz(), nominal));
  }
  if (c.messages() && std::abs(c.meanBagMinusStamp_s()) > config_.stamp_offset_warn_s) {
    flags_.push_back(sensor + ".stamp_offset");
    warnings_.push_back(sensor + ": " + fmt("bag time - header stamp is %.6f s on average: the header clock is not the recorder's", c.meanBagMinusStamp_s()));
  }
}

json Ingester::finish(const std::vector<BagFileInfo>& bags, const std::filesystem::path& runDir) {
  writer_.close();
  if (lidarCheck_.kept() == 0) throw InputError("topic '" + rig_.lidar.topic + "' (rig lidar.topic): no LiDAR frame in the recording");
  if (imuCheck_.kept() == 0) throw InputError("topic '" + rig_.imu.topic + "' (rig imu.topic): no usable IMU message in the recording");

  // Warnings, in sensor order.
  warnAbout("lidar", lidarCheck_);
  auto count = [&](const std::string& flag, std::uint64_t n, const std::string& text) {
    if (n == 0) return;
    flags_.push_back(flag);
    warnings_.push_back(text);
  };
  count("lidar.nan_points", lidar_.nan, "lidar: " + std::to_string(lidar_.nan) + " NaN points dropped (of " + std::to_string(lidar_.total) + ")");
  count("lidar.zero_points", lidar_.zero, "lidar: " + std::to_string(lidar_.zero) + " zero points dropped");
  count("lidar.bad_point_times", lidar_.bad_time, "lidar: " + std::to_string(lidar_.bad_time) + " points with a non-finite time dropped");
  count("lidar.empty_frames", lidar_.emptyFrames, "lidar: " + std::to_string(lidar_.emptyFrames) + " frames without a point");
  const double tol = config_.point_time_tolerance_s;
  if (lidar_.anyPoint && (lidar_.tMin_s < -tol || lidar_.tMax_s > rig_.lidar.sweep_s + tol)) {
    flags_.push_back("lidar.point_time_range");
    warnings_.push_back("lidar: " + fmt("point times span %.6g .. %.6g s, beyond the sweep (0 .. %g s): is lidar.time_encoding right?",
                                        lidar_.tMin_s, lidar_.tMax_s, rig_.lidar.sweep_s));
  }
  warnAbout("imu", imuCheck_);
  count("imu.saturation", imu_.saturatedSamples, "imu: " + std::to_string(imu_.saturatedSamples) + " saturated samples");
  count("imu.nonfinite", imu_.nonfinite, "imu: " + std::to_string(imu_.nonfinite) + " non-finite readings dropped");
  if (cameraCheck_) {
    warnAbout("camera", *cameraCheck_);
    count("camera.size_mismatch", camera_.sizeMismatch,
          "camera: " + std::to_string(camera_.sizeMismatch) + " images not of the rig's " + std::to_string(rig_.camera->width) + "x" +
              std::to_string(rig_.camera->height));
  }
  if (gnssCheck_) {
    warnAbout("gnss", *gnssCheck_);
    count("gnss.nonfinite", gnss_.nonfinite, "gnss: " + std::to_string(gnss_.nonfinite) + " fixes with non-finite coordinates dropped");
  }
  if (wheelCheck_) {
    warnAbout("wheel", *wheelCheck_);
    count("wheel.nonfinite", wheel_.nonfinite, "wheel: " + std::to_string(wheel_.nonfinite) + " non-finite speeds dropped");
  }

  // The time span of everything kept.
  double t0 = lidarCheck_.firstTime_s(), t1 = lidarCheck_.lastTime_s();
  for (const StreamCheck* c : {&imuCheck_, cameraCheck_.get(), gnssCheck_.get(), wheelCheck_.get()})
    if (c && c->kept()) t0 = std::min(t0, c->firstTime_s()), t1 = std::max(t1, c->lastTime_s());

  // streams.json: what the files hold.
  json streams = json::object();
  streams["imu"] = stream(IngestFileNames::kImu, kMagicImu, sizeof(ImuSample), writer_.imuCount(), imuCheck_, imuLayout());
  streams["lidar"] = stream(IngestFileNames::kLidarIndex, kMagicLidarIndex, sizeof(LidarFrameEntry), writer_.lidarFrameCount(),
                            lidarCheck_, lidarIndexLayout());
  streams["lidar"]["points"] = {{"file", IngestFileNames::kLidarPoints}, {"magic", std::string(kMagicLidarPoints)},
                                {"record_bytes", sizeof(LidarPoint)}, {"count", writer_.lidarPointCount()},
                                {"fields", lidarPointLayout()}};
  if (cameraCheck_) {
    streams["camera"] = stream(IngestFileNames::kCameraIndex, kMagicCameraIndex, sizeof(CameraImageEntry), writer_.cameraImageCount(),
                               *cameraCheck_, cameraIndexLayout());
    streams["camera"]["blobs"] = {{"file", IngestFileNames::kCameraBlobs}, {"magic", std::string(kMagicCameraBlobs)},
                                  {"bytes", writer_.cameraBytes()}};
    streams["camera"]["encodings"] = {{"1", "jpeg"}, {"2", "png"}, {"3", "mono8"}, {"4", "bgr8"}, {"5", "rgb8"}};
  }
  if (gnssCheck_)
    streams["gnss"] = stream(IngestFileNames::kGnss, kMagicGnss, sizeof(GnssFix), writer_.gnssCount(), *gnssCheck_, gnssLayout());
  if (wheelCheck_)
    streams["wheel"] = stream(IngestFileNames::kWheel, kMagicWheel, sizeof(WheelSpeed), writer_.wheelCount(), *wheelCheck_, wheelLayout());
  const json streamsJson = {{"format", "metroloc-ingest"}, {"version", kIngestFormatVersion},
                            {"byte_order", "little-endian"}, {"header_bytes", sizeof(FileHeader)},
                            {"time_base", toString(rig_.stamp_source)}, {"t_first_s", t0}, {"t_last_s", t1},
                            {"rig", "rig.yaml"}, {"streams", streams}};

  // report.json: what was found.
  json bagList = json::array();
  for (const auto& b : bags) {
    json topics = json::array();
    for (const auto& t : b.topics) topics.push_back({{"topic", t.topic}, {"datatype", t.datatype}, {"messages", t.messages}});
    const auto rel = b.path.lexically_relative(runDir);
    bagList.push_back({{"path", (rel.empty() || *rel.begin() == "..") ? b.path.string() : rel.string()},
                       {"bytes", b.file.bytes}, {"chunks", b.file.chunk_count}, {"connections", b.file.connection_count},
                       {"t_first_bag_s", nsToSeconds(b.t_first_bag_ns)}, {"t_last_bag_s", nsToSeconds(b.t_last_bag_ns)},
                       {"topics", topics}});
  }
  json sensors = json::object();
  sensors["lidar"] = lidarCheck_.report();
  sensors["lidar"]["topic"] = rig_.lidar.topic;
  sensors["lidar"]["points"] = {
      {"total", lidar_.total}, {"kept", writer_.lidarPointCount()}, {"nan", lidar_.nan}, {"zero", lidar_.zero},
      {"below_min_range", lidar_.below_min_range}, {"bad_time", lidar_.bad_time}, {"empty_frames", lidar_.emptyFrames},
      {"per_frame", {{"min", lidar_.minPerFrame}, {"max", lidar_.maxPerFrame},
                     {"mean", static_cast<double>(writer_.lidarPointCount()) / writer_.lidarFrameCount()}}},
      {"point_time_s", lidar_.anyPoint ? json{{"min", lidar_.tMin_s}, {"max", lidar_.tMax_s}} : json()},
      {"time_encoding", toString(rig_.lidar.time_encoding)}};
  sensors["imu"] = imuCheck_.report();
  sensors["imu"]["topic"] = rig_.imu.topic;
  sensors["imu"]["nonfinite"] = imu_.nonfinite;
  sensors["imu"]["saturation"] = {{"checked", rig_.imu.saturation.has_value()}, {"samples", imu_.saturatedSamples},
                                  {"gyro_axes", imu_.gyroAxes}, {"accel_axes", imu_.accelAxes}, {"events", imu_.events}};
  if (cameraCheck_) {
    sensors["camera"] = cameraCheck_->report();
    sensors["camera"]["topic"] = rig_.camera->topic;
    sensors["camera"]["time_offset_s"] = rig_.camera->time_offset_s;
    sensors["camera"]["bytes"] = writer_.cameraBytes();
    sensors["camera"]["encodings"] = {{"jpeg", camera_.jpeg}, {"png", camera_.png}, {"raw", camera_.raw}};
    sensors["camera"]["size_mismatch"] = camera_.sizeMismatch;
  }
  if (gnssCheck_) {
    sensors["gnss"] = gnssCheck_->report();
    sensors["gnss"]["topic"] = rig_.gnss->topic;
    sensors["gnss"]["nonfinite"] = gnss_.nonfinite;
    sensors["gnss"]["status"] = {{"no_fix", gnss_.noFix}, {"fix", gnss_.fix}, {"sbas", gnss_.sbas}, {"gbas", gnss_.gbas}};
  }
  if (wheelCheck_) {
    sensors["wheel"] = wheelCheck_->report();
    sensors["wheel"]["topic"] = rig_.wheel->topic;
    sensors["wheel"]["nonfinite"] = wheel_.nonfinite;
    sensors["wheel"]["speed_m_s"] = writer_.wheelCount() ? json{{"min", wheel_.min_m_s}, {"max", wheel_.max_m_s}} : json();
  }
  const json report = {{"format", "metroloc-ingest-report"}, {"version", 1}, {"rig", rig_.name},
                       {"stamp_source", toString(rig_.stamp_source)}, {"bags", bagList},
                       {"time_span_s", {{"first", t0}, {"last", t1}, {"duration", t1 - t0}}},
                       {"sensors", sensors}, {"flags", flags_}, {"warnings", warnings_}};

  writeText(out_ / "rig.yaml", rigToYaml(rig_));
  writeText(out_ / "streams.json", streamsJson.dump(2) + "\n");
  writeText(out_ / "report.json", report.dump(2) + "\n");
  return report;
}

}  // namespace metroloc
