#include "sim/scene/lidar_model.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "sim/scene/counter_rng.h"

namespace metroloc::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kReferenceReflectivity = 0.1;  // of range_at_10pct_m
constexpr std::size_t kPacketsPerTask = 32;

// The poses of one sweep: the caller's function for every ray, or poses sampled evenly over the
// sweep and interpolated (linear in position, spherical in rotation).
class SweepPoses {
 public:
  SweepPoses(const SensorPoseAt& pose, double t0_s, double sweep_s, int samples)
      : pose_(pose), t0_(t0_s), sweep_(sweep_s), samples_(samples) {
    for (int i = 0; i <= samples_; ++i) {
      const Eigen::Isometry3d T = pose_(t0_ + sweep_ * i / samples_);
      positions_.push_back(T.translation());
      rotations_.emplace_back(T.linear());
    }
  }
  Eigen::Isometry3d at(double t_s) const {  // t_s since the sweep start
    if (samples_ == 0) return pose_(t0_ + t_s);
    const double x = t_s / sweep_ * samples_;
    const int i = std::clamp(static_cast<int>(x), 0, samples_ - 1);
    const double a = x - i;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = rotations_[i].slerp(a, rotations_[i + 1]).toRotationMatrix();
    T.translation() = positions_[i] + a * (positions_[i + 1] - positions_[i]);
    return T;
  }

 private:
  const SensorPoseAt& pose_;
  double t0_, sweep_;
  int samples_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<Eigen::Quaterniond> rotations_;
};

}  // namespace

std::string validateLidarConfig(const LidarConfig& c) {
  std::ostringstream out;
  auto bad = [&](const char* field, double value, const char* what) {
    out << field << ": " << what << " (" << value << ")";
    return out.str();
  };
  if (!(c.horizontal_fov_deg > 0 && c.horizontal_fov_deg < 180)) return bad("horizontal_fov_deg", c.horizontal_fov_deg, "must be in (0, 180)");
  if (!(c.vertical_fov_deg > 0 && c.vertical_fov_deg < 180)) return bad("vertical_fov_deg", c.vertical_fov_deg, "must be in (0, 180)");
  if (!(c.points_per_frame >= 100 && c.points_per_frame <= 10000000)) return bad("points_per_frame", c.points_per_frame, "must be in [100, 1e7]");
  if (!(c.sweep_s > 0)) return bad("sweep_s", c.sweep_s, "must be positive");
  if (!(c.min_range_m >= 0)) return bad("min_range_m", c.min_range_m, "must be zero or positive");
  if (!(c.max_range_m > c.min_range_m)) return bad("max_range_m", c.max_range_m, "must be greater than min_range_m");
  if (!(c.range_noise_m >= 0)) return bad("range_noise_m", c.range_noise_m, "must be zero or positive");
  if (!(c.dropout_probability >= 0 && c.dropout_probability <= 1)) return bad("dropout_probability", c.dropout_probability, "must be in [0, 1]");
  if (!(c.max_incidence_deg > 0 && c.max_incidence_deg <= 90)) return bad("max_incidence_deg", c.max_incidence_deg, "must be in (0, 90]");
  if (!(c.range_at_10pct_m > 0)) return bad("range_at_10pct_m", c.range_at_10pct_m, "must be positive");
  if (!(c.intensity_noise >= 0)) return bad("intensity_noise", c.intensity_noise, "must be zero or positive");
  if (!(c.pose_samples_per_sweep >= 0 && c.pose_samples_per_sweep <= 100000)) return bad("pose_samples_per_sweep", c.pose_samples_per_sweep, "must be in [0, 100000]");
  return "";
}

LidarModel::LidarModel(const LidarConfig& config) : config_(config) {
  const std::string error = validateLidarConfig(config);
  if (!error.empty()) throw std::invalid_argument(error);
  const double h = config.horizontal_fov_deg * kDeg, v = config.vertical_fov_deg * kDeg;
  cols_ = std::max(1, static_cast<int>(std::lround(std::sqrt(config.points_per_frame * h / v))));
  rows_ = std::max(1, static_cast<int>(std::lround(static_cast<double>(config.points_per_frame) / cols_)));
  directions_.resize(static_cast<std::size_t>(rows_) * cols_);
  for (int r = 0; r < rows_; ++r) {
    const double el = v / 2 - (r + 0.5) * v / rows_;
    for (int c = 0; c < cols_; ++c) {
      const double az = h / 2 - (c + 0.5) * h / cols_;
      directions_[r * cols_ + c] =
          Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)).cast<float>();
    }
  }
}

std::vector<LidarPoint> LidarModel::scan(const SceneWindow& scene, const SensorPoseAt& T_world_lidar, double t0_s,
                                         std::uint64_t frame, std::uint64_t seed) const {
  const int n = rays();
  const int packets = (n + SceneWindow::kPacketSize - 1) / SceneWindow::kPacketSize;
  const double cos_max_incidence = std::cos(config_.max_incidence_deg * kDeg);
  const double r10 = config_.range_at_10pct_m;
  std::vector<LidarPoint> all(n);
  std::vector<char> kept(n, 0);
  const SweepPoses poses(T_world_lidar, t0_s, config_.sweep_s, config_.pose_samples_per_sweep);

  tbb::parallel_for(tbb::blocked_range<int>(0, packets, kPacketsPerTask), [&](const tbb::blocked_range<int>& range) {
    Eigen::Vector3d origins[SceneWindow::kPacketSize];
    Eigen::Vector3f dirs[SceneWindow::kPacketSize];
    RayHit hits[SceneWindow::kPacketSize];
    for (int p = range.begin(); p < range.end(); ++p) {
      const int first = p * SceneWindow::kPacketSize;
      const int count = std::min(SceneWindow::kPacketSize, n - first);
      for (int i = 0; i < count; ++i) {
        const Eigen::Isometry3d T = poses.at(rayTime_s(first + i));
        origins[i] = T.translation();
        dirs[i] = (T.linear() * directions_[first + i].cast<double>()).normalized().cast<float>();
      }
      scene.castPacket(origins, dirs, count, static_cast<float>(config_.max_range_m), hits, true);
      for (int i = 0; i < count; ++i) {
        const int k = first + i;
        const RayHit& hit = hits[i];
        if (!hit.hit() || hit.distance_m < config_.min_range_m) continue;
        const double r = hit.distance_m;
        const double cos_inc = std::abs(hit.normal_world.dot(dirs[i]));
        if (cos_inc < cos_max_incidence) continue;
        const double rho = materialProperties(hit.tag.material).lidar_reflectivity;
        if (rho * cos_inc / kReferenceReflectivity * (r10 / r) * (r10 / r) < 1.0) continue;
        if (uniform01(counterHash(seed, RngStream::kLidarDropout, frame, k)) < config_.dropout_probability) continue;
        double range_noise, intensity_noise;
        standardNormalPair(counterHash(seed, RngStream::kLidarNoise, frame, k), range_noise, intensity_noise);
        const double measured = r + config_.range_noise_m * range_noise;
        if (measured < config_.min_range_m || measured > config_.max_range_m) continue;
        const double intensity = 255.0 * std::min(1.0, rho * cos_inc) + config_.intensity_noise * intensity_noise;
        const Eigen::Vector3f xyz = (directions_[k].cast<double>() * measured).cast<float>();
        all[k] = LidarPoint{xyz.x(), xyz.y(), xyz.z(), static_cast<float>(std::clamp(intensity, 0.0, 255.0)),
                            static_cast<float>(rayTime_s(k)), static_cast<float>(r),
                            static_cast<std::uint8_t>(hit.tag.label), static_cast<std::uint16_t>(k / cols_)};
        kept[k] = 1;
      }
    }
  });

  std::vector<LidarPoint> out;
  out.reserve(n);
  for (int k = 0; k < n; ++k)
    if (kept[k]) out.push_back(all[k]);
  return out;
}

}  // namespace metroloc::sim
