#pragma once
// The run-folder files metroloc-evaluate reads besides trajectories: georef.json and
// truth/origin.json, truth/track.txt, truth/lidar_labels.bin, odometry/diagnostics.json and the stage manifests. Malformed files throw InputError naming the
// file and the field (exit 3).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "evaluation/enu_conversion.h"
#include "evaluation/track_chainage.h"
#include "stagekit/json_io.h"  // readJsonFile, jsonNumber

namespace metroloc {


// lat_deg, lon_deg, h_m of a georef.json or truth/origin.json. `georeferenced`: the file's
// "georeferenced" flag (true when the file has none, as truth/origin.json).
struct GeorefFile {
  evaluation::GeodeticOrigin origin;
  bool georeferenced = true;
};
GeorefFile readGeorefFile(const std::filesystem::path& file);

// truth/track.txt: "chainage_m x_m y_m z_m heading_rad grade cant_rad" every metre.
evaluation::TrackChainage readTrackTable(const std::filesystem::path& file);

// truth/lidar_labels.bin, per simulated LiDAR frame: f64 t0, u32 n, n u8 labels. The frame table
// is read at open; the labels of one frame on request.
class LidarLabelsFile {
 public:
  explicit LidarLabelsFile(const std::filesystem::path& file);
  ~LidarLabelsFile();
  LidarLabelsFile(const LidarLabelsFile&) = delete;
  LidarLabelsFile& operator=(const LidarLabelsFile&) = delete;

  std::size_t frames() const { return t0_s_.size(); }
  double t0_s(std::size_t frame) const { return t0_s_[frame]; }
  std::uint32_t count(std::size_t frame) const { return count_[frame]; }
  // The frame whose t0 is within tolerance_s of t_s, or -1.
  long long frameAt(double t_s, double tolerance_s) const;
  std::vector<std::uint8_t> labels(std::size_t frame);

 private:
  std::filesystem::path file_;
  std::FILE* f_ = nullptr;
  std::vector<double> t0_s_;
  std::vector<std::uint32_t> count_;
  std::vector<std::uint64_t> offset_;
};

// odometry/diagnostics.json: {"frames": N, "columns": {"t_s": [...], "degenerate": [...], ...}}.
struct DegeneracyColumns {
  std::vector<double> t_s;
  std::vector<bool> degenerate;
};
DegeneracyColumns readDegeneracyColumns(const std::filesystem::path& file);

}  // namespace metroloc
