#pragma once
// The LIO mode's outputs, collected in order and written as they come: trajectory.tum (IMU rate),
// frames.tum, georef.json, diagnostics.json, rail_points.bin, features.bin. The fused mode writes
// the same files through it, with its states in place of the LIO's and its own columns added.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/odometry/feature_records.h"
#include "formats/trajectory/tum.h"
#include "imu/earth_model.h"
#include "odometry/imu_rate_trajectory.h"
#include "odometry/lio_estimator.h"
#include "odometry/start_alignment.h"
#include "odometry_run.h"
#include "stagekit/json_io.h"

namespace metroloc {

namespace fs = std::filesystem;

inline FeatureRecord recordOf(std::uint8_t kind, const odometry::VoxelKey& key, const lidar::PointCluster& c) {
  FeatureRecord r{};
  r.kind = kind;
  r.key[0] = key.x, r.key[1] = key.y, r.key[2] = key.z;
  r.n = c.n;
  for (int i = 0; i < 3; ++i) r.sum[i] = c.sum[i];
  const auto& S = c.sum_outer;
  const double so[6] = {S(0, 0), S(0, 1), S(0, 2), S(1, 1), S(1, 2), S(2, 2)};
  for (int i = 0; i < 6; ++i) r.sum_outer[i] = so[i];
  const auto& N = c.noise_outer;
  const double no[6] = {N(0, 0), N(0, 1), N(0, 2), N(1, 1), N(1, 2), N(2, 2)};
  for (int i = 0; i < 6; ++i) r.noise_outer[i] = no[i];
  r.sum_age_s = c.sum_age_s;
  return r;
}

// Whether an output is a LiDAR frame with points (frames.tum's rows; not the start state).
inline bool isLidarFrame(const odometry::LioOutput& o) {
  return o.diagnostics.frame_index != static_cast<std::size_t>(-1) && o.diagnostics.points > 0;
}

// Collects outputs in order and writes them as they come.
class LioOutputWriter {
 public:
  LioOutputWriter(const fs::path& out, bool writeFeatures, const imu::EarthModel& earth)
      : out_(out), rails_(out / "rail_points.bin"), earth_(earth) {
    if (writeFeatures) features_.emplace(out / "features.bin");
  }

  void add(odometry::LioOutput&& o, double t_start_s) {
    const bool lidarFrame = isLidarFrame(o);
    if (prev_) {
      for (const auto& p : odometry::imuRatePoses(prev_->state, o.state, o.imu_from_previous,
                                                  earth_.gravity_world(prev_->state.T_world_imu.translation()))) {
        imuRate_.stamps_s.push_back(p.t_s);
        imuRate_.T_world_body.push_back(p.T_world_imu);
      }
    } else {
      imuRate_.stamps_s.push_back(o.state.t_s);
      imuRate_.T_world_body.push_back(o.state.T_world_imu);
    }
    if (lidarFrame) {
      frames_.stamps_s.push_back(o.state.t_s);
      frames_.T_world_body.push_back(o.state.T_world_imu);
      rails_.write(t_start_s, static_cast<std::uint32_t>(o.diagnostics.frame_index), o.rail_left, o.rail_right);
      if (features_) {
        std::vector<FeatureRecord> recs;
        recs.reserve(o.features.planes.size() + o.features.lines.size());
        for (const auto& p : o.features.planes) recs.push_back(recordOf(0, p.key, p.cluster_imu));
        for (const auto& l : o.features.lines) recs.push_back(recordOf(static_cast<std::uint8_t>(l.kind), l.key, l.cluster_imu));
        for (const auto& e : o.features.edges) recs.push_back(recordOf(3, {0, 0, 0}, e.cluster_imu));
        FeatureFrameHeader h{o.state.t_s, static_cast<std::uint32_t>(o.diagnostics.frame_index), 0, {}, {}};
        for (int i = 0; i < 3; ++i) {
          h.deskew_v_imu_m_s[i] = o.features.deskew.v_imu_m_s[i];
          h.deskew_gyro_bias_rad_s[i] = o.features.deskew.gyro_bias_rad_s[i];
        }
        features_->write(h, recs);
      }
      diag_.push_back(o.diagnostics);
      biases_.push_back({o.state.accel_bias, o.state.gyro_bias});
    }
    o.features = {};
    o.imu_from_previous.clear();
    prev_ = std::move(o);
  }

  void finish(const odometry::StartAlignment& start) {
    rails_.close();
    if (features_) features_->close();
    writeTumTrajectoryFile(out_ / "trajectory.tum", imuRate_);
    writeTumTrajectoryFile(out_ / "frames.tum", frames_);
    writeGeorefJson(out_ / "georef.json", start);
    nlohmann::json d;
    auto col = [&](const char* name, auto get) {
      nlohmann::json a = nlohmann::json::array();
      for (std::size_t i = 0; i < diag_.size(); ++i) a.push_back(get(i));
      d[name] = std::move(a);
    };
    col("t_s", [&](std::size_t i) { return diag_[i].t_s; });
    col("frame_index", [&](std::size_t i) { return diag_[i].frame_index; });
    col("points", [&](std::size_t i) { return diag_[i].points; });
    col("plane_voxels", [&](std::size_t i) { return diag_[i].plane_voxels; });
    col("planes", [&](std::size_t i) { return diag_[i].planes; });
    col("rail_lines", [&](std::size_t i) { return diag_[i].rail_lines; });
    col("edge_lines", [&](std::size_t i) { return diag_[i].edge_lines; });
    col("plane_matches", [&](std::size_t i) { return diag_[i].plane_matches; });
    col("line_matches", [&](std::size_t i) { return diag_[i].line_matches; });
    col("rail_left_found", [&](std::size_t i) { return diag_[i].rail_left_found; });
    col("rail_right_found", [&](std::size_t i) { return diag_[i].rail_right_found; });
    col("rail_left_length_m", [&](std::size_t i) { return diag_[i].rail_left_length_m; });
    col("rail_right_length_m", [&](std::size_t i) { return diag_[i].rail_right_length_m; });
    col("plane_residual_rms_m", [&](std::size_t i) { return diag_[i].plane_residual_rms_m; });
    col("line_residual_rms_m", [&](std::size_t i) { return diag_[i].line_residual_rms_m; });
    auto vec3 = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    col("position_information", [&](std::size_t i) { return vec3(diag_[i].position_information); });
    col("rotation_information", [&](std::size_t i) { return vec3(diag_[i].rotation_information); });
    col("weakest_direction_world", [&](std::size_t i) { return vec3(diag_[i].weakest_direction_world); });
    col("degenerate", [&](std::size_t i) { return diag_[i].degenerate; });
    col("iterations", [&](std::size_t i) { return diag_[i].iterations; });
    col("accel_bias_m_s2", [&](std::size_t i) { return vec3(biases_[i].first); });
    col("gyro_bias_rad_s", [&](std::size_t i) { return vec3(biases_[i].second); });
    col("time_deskew_ms", [&](std::size_t i) { return diag_[i].time_deskew_ms; });
    col("time_features_ms", [&](std::size_t i) { return diag_[i].time_features_ms; });
    col("time_match_ms", [&](std::size_t i) { return diag_[i].time_match_ms; });
    col("time_solve_ms", [&](std::size_t i) { return diag_[i].time_solve_ms; });
    col("time_total_ms", [&](std::size_t i) { return diag_[i].time_total_ms; });
    col("map_plane_voxels", [&](std::size_t i) { return diag_[i].map_plane_voxels; });
    for (auto& [name, values] : extraColumns_.items()) d[name] = values;
    nlohmann::json doc = {{"frames", diag_.size()}, {"columns", d}};
    for (auto& [name, value] : extraFields_.items()) doc[name] = value;
    writeJsonFile(out_ / "diagnostics.json", doc);
  }

  const std::vector<odometry::LioDiagnostics>& diagnostics() const { return diag_; }
  // A column of diagnostics.json (one value per LiDAR frame written) or a field next to "columns".
  void addColumn(const std::string& name, nlohmann::json values) { extraColumns_[name] = std::move(values); }
  void addField(const std::string& name, nlohmann::json value) { extraFields_[name] = std::move(value); }

 private:
  fs::path out_;
  RailPointsWriter rails_;
  std::optional<FeatureFileWriter> features_;
  const imu::EarthModel& earth_;
  std::optional<odometry::LioOutput> prev_;
  PoseTrajectory imuRate_, frames_;
  std::vector<odometry::LioDiagnostics> diag_;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> biases_;
  nlohmann::json extraColumns_ = nlohmann::json::object(), extraFields_ = nlohmann::json::object();
};

}  // namespace metroloc
