#include "simulate/recording_files.h"

#include <stdexcept>

#include "formats/trajectory/tum.h"

namespace metroloc::simulate {
namespace {
// Receive latencies: the time a real recorder stores each message after its stamp.
constexpr double kImuLatency = 0.001, kLidarLatency = 0.005, kCameraLatency = 0.015, kGnssLatency = 0.05,
                 kWheelLatency = 0.002;

std::FILE* open(const std::filesystem::path& p, const char* mode) {
  std::FILE* f = std::fopen(p.c_str(), mode);
  if (!f) throw std::runtime_error(p.string() + ": cannot open for writing");
  return f;
}
}  // namespace

RecordingFiles::RecordingFiles(const Scenario& sc, const std::filesystem::path& in, const std::filesystem::path& truth)
    : sc_(sc), bag_(in / "recording.bag"), truthDir_(truth) {
  biases_ = open(truth / "imu_biases.txt", "w");
  std::fprintf(biases_, "# t_s gyro_bias_x y z (rad/s) accel_bias_x y z (m/s^2), every 0.1 s\n");
  labels_ = open(truth / "lidar_labels.bin", "wb");
}

RecordingFiles::~RecordingFiles() {
  if (biases_) std::fclose(biases_);
  if (labels_) std::fclose(labels_);
}

void RecordingFiles::imu(const sim::ImuSample& s) {
  bag_.writeImu(sc_.rig.imu.topic, "imu", s.t_s, s.t_s + kImuLatency,
                {s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z()},
                {s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z()},
                sc_.recording.imu.gyro.noise_density * sc_.recording.imu.gyro.noise_density * sc_.recording.imu.rate_hz,
                sc_.recording.imu.accel.noise_density * sc_.recording.imu.accel.noise_density * sc_.recording.imu.rate_hz);
}

void RecordingFiles::truth(const sim::BodyState& b, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) {
  truth_.stamps_s.push_back(b.t_s);
  truth_.T_world_body.push_back(b.T_world_imu());
  const auto every = static_cast<std::uint64_t>(std::max(1.0, std::round(0.1 * sc_.recording.imu.rate_hz)));
  if (imuCount_++ % every == 0)
    std::fprintf(biases_, "%.6f %.9e %.9e %.9e %.9e %.9e %.9e\n", b.t_s, bg.x(), bg.y(), bg.z(), ba.x(), ba.y(), ba.z());
}

void RecordingFiles::lidar(std::uint64_t, double t0, const std::vector<sim::SimLidarPoint>& pts) {
  std::vector<formats::LidarPointRecord> rec(pts.size());
  std::vector<std::uint8_t> labels(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    rec[i] = {pts[i].x, pts[i].y, pts[i].z, pts[i].intensity, pts[i].time_s};
    labels[i] = pts[i].label;
  }
  bag_.writePointCloud(sc_.rig.lidar.topic, "lidar", t0, t0 + sc_.rig.lidar.sweep_s + kLidarLatency, rec);
  const std::uint32_t n = static_cast<std::uint32_t>(pts.size());
  std::fwrite(&t0, sizeof t0, 1, labels_);
  std::fwrite(&n, sizeof n, 1, labels_);
  std::fwrite(labels.data(), 1, labels.size(), labels_);
}

std::vector<std::uint8_t> RecordingFiles::encodeImage(const std::vector<std::uint8_t>& px) const {
  if (!sc_.camera.jpeg) return px;
  return formats::encodeGrayJpeg(sc_.camera.width, sc_.camera.height, px, sc_.camera.jpeg_quality);
}

void RecordingFiles::image(std::uint64_t, double stamp, const std::vector<std::uint8_t>& bytes) {
  if (sc_.camera.jpeg)
    bag_.writeJpegImage(sc_.rig.camera->topic, "camera", stamp, stamp + kCameraLatency, bytes);
  else
    bag_.writeMonoImage(sc_.rig.camera->topic, "camera", stamp, stamp + kCameraLatency, sc_.camera.width,
                        sc_.camera.height, bytes);
}

void RecordingFiles::gnss(const sim::GnssFix& f) {
  bag_.writeNavSatFix(sc_.rig.gnss->topic, "gnss", f.t_s, f.t_s + kGnssLatency, f.lat_deg, f.lon_deg, f.h_m,
                      {f.sigma_enu_m.x(), f.sigma_enu_m.y(), f.sigma_enu_m.z()});
}

void RecordingFiles::wheel(double t, double v) {
  bag_.writeSpeed(sc_.rig.wheel->topic, "base_link", t, t + kWheelLatency, v);
}

void RecordingFiles::finish() {
  bag_.close();
  writeTumTrajectoryFile(truthDir_ / "trajectory.tum", truth_);
  if (std::fclose(biases_) != 0 || std::fclose(labels_) != 0) {
    biases_ = labels_ = nullptr;
    throw std::runtime_error(truthDir_.string() + ": write failed");
  }
  biases_ = labels_ = nullptr;
}

}  // namespace metroloc::simulate
