#pragma once
// The records of the ingest stage's compact on-disk form (RUN/ingest/*.bin; formats/README.md
// documents them byte by byte). Every file is a 32-byte FileHeader followed by `count` records of
// one fixed size, little-endian, so a reader maps the file and uses the records in place.
//
// Times: t_s is seconds in the recording's one time base (rig.stamp_source: the header stamps, or
// the bag record times), as float64 (resolution about 0.24 us for epoch-sized stamps). Every
// stream is strictly increasing in t_s. Units and frames are in the names.
#include <cstddef>
#include <cstdint>

namespace metroloc {

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the ingest files are little-endian and are used in place: a big-endian host needs byte swapping"
#endif

// 32 bytes at the start of every file.
struct FileHeader {
  char magic[8];              // names the file's kind, e.g. "MLIMU\0\0\0" (see kMagic*)
  std::uint32_t version;      // kIngestFormatVersion
  std::uint32_t record_bytes; // size of one record (1 for the camera blob file)
  std::uint64_t count;        // number of records (bytes, for the camera blob file)
  std::uint64_t reserved;     // 0
};
static_assert(sizeof(FileHeader) == 32, "FileHeader layout");

constexpr std::uint32_t kIngestFormatVersion = 1;
constexpr char kMagicImu[8] = {'M', 'L', 'I', 'M', 'U', 0, 0, 0};
constexpr char kMagicLidarPoints[8] = {'M', 'L', 'L', 'I', 'D', 'P', 'T', 0};
constexpr char kMagicLidarIndex[8] = {'M', 'L', 'L', 'I', 'D', 'I', 'X', 0};
constexpr char kMagicCameraBlobs[8] = {'M', 'L', 'C', 'A', 'M', 'B', 'L', 0};
constexpr char kMagicCameraIndex[8] = {'M', 'L', 'C', 'A', 'M', 'I', 'X', 0};
constexpr char kMagicGnss[8] = {'M', 'L', 'G', 'N', 'S', 'S', 0, 0};
constexpr char kMagicWheel[8] = {'M', 'L', 'W', 'H', 'E', 'E', 'L', 0};

// Saturation bits of ImuSample::flags: the reading of that axis was at or beyond the rig's limit.
enum ImuFlag : std::uint32_t {
  kImuGyroSaturatedX = 1u << 0,
  kImuGyroSaturatedY = 1u << 1,
  kImuGyroSaturatedZ = 1u << 2,
  kImuAccelSaturatedX = 1u << 3,
  kImuAccelSaturatedY = 1u << 4,
  kImuAccelSaturatedZ = 1u << 5,
  kImuGyroSaturated = kImuGyroSaturatedX | kImuGyroSaturatedY | kImuGyroSaturatedZ,
  kImuAccelSaturated = kImuAccelSaturatedX | kImuAccelSaturatedY | kImuAccelSaturatedZ,
};

// imu.bin: one IMU reading in the IMU frame, SI units. 64 bytes.
struct ImuSample {
  double t_s;
  double gyro_rad_s[3];
  double accel_m_s2[3];
  std::uint32_t flags;    // ImuFlag bits
  std::uint32_t reserved; // 0
};
static_assert(sizeof(ImuSample) == 64, "ImuSample layout");

// lidar.bin: one return in the LiDAR frame. 20 bytes. NaN, all-zero and too-close returns are
// not stored (they are counted in the frame's entry and the report).
struct LidarPoint {
  float x_m, y_m, z_m;
  float intensity;  // the driver's intensity field times rig lidar.intensity_scale
  float t_s;        // time of the return since the frame's start (LidarFrameEntry::t_start_s)
};
static_assert(sizeof(LidarPoint) == 20, "LidarPoint layout");

// lidar_index.bin: one LiDAR frame (one PointCloud2 message). 48 bytes.
struct LidarFrameEntry {
  double t_start_s;          // the frame's time: the header stamp (or the bag time, rig.stamp_source=bag)
  double t_bag_s;            // the bag record time of the message
  std::uint64_t first_point; // index of the frame's first point in lidar.bin (not a byte offset)
  std::uint32_t point_count; // points stored
  std::uint32_t dropped_count;  // points of the message not stored (NaN, zero, below min range, bad time)
  float t_point_min_s;       // earliest stored point time, relative to t_start_s (0 if no points)
  float t_point_max_s;       // latest stored point time, relative to t_start_s (0 if no points)
  float sweep_s;             // the rig's nominal sweep duration
  std::uint32_t reserved;    // 0
};
static_assert(sizeof(LidarFrameEntry) == 48, "LidarFrameEntry layout");

// How the bytes of one camera image are encoded.
enum class ImageEncoding : std::uint32_t {
  kJpeg = 1,   // sensor_msgs/CompressedImage, format "jpeg": the JPEG file as recorded
  kPng = 2,    // sensor_msgs/CompressedImage, format "png"
  kMono8 = 3,  // sensor_msgs/Image: raw, `step` bytes a row
  kBgr8 = 4,
  kRgb8 = 5,
};

// camera_index.bin: one camera image; its bytes are in camera.bin. 40 bytes.
struct CameraImageEntry {
  double t_s;               // stamp + rig camera.time_offset_s
  std::uint64_t offset;     // byte offset of the image in camera.bin, counted after its header
  std::uint64_t bytes;      // size of the image's bytes
  std::uint32_t width;      // pixels (from the JPEG/PNG header for compressed images)
  std::uint32_t height;
  std::uint32_t step;       // bytes a row for raw images, 0 for compressed ones
  ImageEncoding encoding;
};
static_assert(sizeof(CameraImageEntry) == 40, "CameraImageEntry layout");

// gnss.bin: one sensor_msgs/NavSatFix. 112 bytes.
struct GnssFix {
  double t_s;
  double lat_deg, lon_deg;     // WGS 84
  double h_m;                  // altitude as the receiver gives it (NavSatFix: ellipsoidal)
  double covariance_enu_m2[9]; // row-major, east-north-up, as in NavSatFix
  std::int32_t status;         // NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS (RTK)
  std::uint32_t covariance_type; // 0 unknown, 1 approximated, 2 diagonal known, 3 known
};
static_assert(sizeof(GnssFix) == 112, "GnssFix layout");

// wheel.bin: one wheel speed (geometry_msgs/TwistStamped twist.linear.x). 16 bytes.
struct WheelSpeed {
  double t_s;
  double speed_m_s;
};
static_assert(sizeof(WheelSpeed) == 16, "WheelSpeed layout");

}  // namespace metroloc
