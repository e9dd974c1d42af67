#pragma once
// odometry/features.bin and odometry/rail_points.bin: what the odometry leaves for refinement,
// export and evaluation (layout in formats/README.md). Plain records: no estimation here.
//
// features.bin: FileHeader-free stream of frames, little-endian:
//   "MLFEAT2\0" once, then per frame: FeatureFrameHeader, `count` FeatureRecord. (MLFEAT1, before
//   the de-skew motion and the ages, is refused with a clear error: rerun the odometry.)
// rail_points.bin: "MLRAIL1\0" once, then per frame: RailFrameHeader, then n_left + n_right u32
//   point indices into that ingest frame's points (left rail first).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <vector>

namespace metroloc {

struct FeatureFrameHeader {
  double t_s;                 // the frame's state time (frame end)
  std::uint32_t frame_index;  // ingest LiDAR frame
  std::uint32_t count;
  // The motion the points were de-skewed with (odometry::DeskewMotion): the velocity at the
  // frame's end in the IMU frame (m/s) and the gyro bias (rad/s).
  double deskew_v_imu_m_s[3];
  double deskew_gyro_bias_rad_s[3];
};
static_assert(sizeof(FeatureFrameHeader) == 64, "FeatureFrameHeader layout");

// One point cluster in the IMU frame at the frame's end: kind 0 plane voxel, 1 left rail, 2 right
// rail, 3 edge; the world-grid voxel key it was binned in; count, sum, and the upper triangle of
// the sum of outer products and the sum of the range-noise outer products sigma^2 r r^T (each as
// the upper triangle xx xy xz yy yz zz), and the sum of the points' ages (s before the frame's
// end). 152 bytes.
struct FeatureRecord {
  std::uint8_t kind;
  std::uint8_t reserved[3];
  std::int32_t key[3];
  double n;
  double sum[3];
  double sum_outer[6];
  double noise_outer[6];
  double sum_age_s;
};
static_assert(sizeof(FeatureRecord) == 152, "FeatureRecord layout");

struct RailFrameHeader {
  double t_start_s;
  std::uint32_t frame_index;
  std::uint32_t n_left;
  std::uint32_t n_right;
  std::uint32_t reserved;
};
static_assert(sizeof(RailFrameHeader) == 24, "RailFrameHeader layout");

// Streams frames to a file; throws InputError-free std::runtime_error on I/O failure (naming the file).
class FeatureFileWriter {
 public:
  explicit FeatureFileWriter(const std::filesystem::path& file);
  ~FeatureFileWriter();
  void write(const FeatureFrameHeader& header, const std::vector<FeatureRecord>& records);
  void close();

 private:
  std::filesystem::path file_;
  std::FILE* f_ = nullptr;
};

class RailPointsWriter {
 public:
  explicit RailPointsWriter(const std::filesystem::path& file);
  ~RailPointsWriter();
  void write(double t_start_s, std::uint32_t frame_index, const std::vector<std::uint32_t>& left,
             const std::vector<std::uint32_t>& right);
  void close();

 private:
  std::filesystem::path file_;
  std::FILE* f_ = nullptr;
};

struct FeatureFrame {
  FeatureFrameHeader header;
  std::vector<FeatureRecord> records;
};
// Reads a whole features.bin; InputError (file and what) if malformed or truncated.
std::vector<FeatureFrame> readFeatureFile(const std::filesystem::path& file);

// rail_points.bin read back: per frame its header fields and the n_left + n_right point indices,
// left rail first. Throws InputError naming the file and the frame (magic, truncation, time).
struct RailPointsFrame {
  double t_start_s = 0.0;
  std::uint32_t frame_index = 0;
  std::uint32_t n_left = 0, n_right = 0;
  std::vector<std::uint32_t> indices;
};
std::vector<RailPointsFrame> readRailPointsFile(const std::filesystem::path& file);

}  // namespace metroloc
