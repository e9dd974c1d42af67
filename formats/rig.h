#pragma once
// rig.yaml: the sensors of a recording (docs/RIG.md): topics, how each driver encodes its data,
// extrinsics, rates and noise figures. Parsed strictly: an unknown key, a value of the wrong type,
// a missing required key or an out-of-range value is a ConfigError "<file>:<line>: <key>: <what>".
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace metroloc {

// T_a_b: the pose of frame b in frame a (x_a = R * x_b + t).
struct RigPose {
  std::array<double, 3> translation_m{0.0, 0.0, 0.0};
  std::array<double, 4> rotation_xyzw{0.0, 0.0, 0.0, 1.0};  // Hamilton, unit
};

// Which time is a message's time.
enum class StampSource { kHeader, kBag };

// How the per-point time field of a PointCloud2 is encoded.
enum class PointTimeEncoding {
  kRelativeS,   // float seconds since header.stamp (velodyne, metroloc-sim)
  kRelativeNs,  // nanoseconds since header.stamp (ouster-ros 't')
  kAbsoluteS,   // seconds, the clock of header.stamp (hesai)
  kAbsoluteNs,  // nanoseconds, the clock of header.stamp (livox)
  kNone,        // no per-point time: every point at header.stamp
};

// Names of the PointCloud2 fields that hold each quantity.
struct LidarFieldNames {
  std::string x = "x", y = "y", z = "z";
  std::string intensity = "intensity";  // empty: the cloud has none, intensity 0
  std::string time = "time";            // unused with PointTimeEncoding::kNone
};

struct LidarRig {
  std::string topic;                    // sensor_msgs/PointCloud2
  RigPose T_imu_lidar;
  LidarFieldNames fields;
  double intensity_scale = 1.0;         // multiplies the intensity field
  PointTimeEncoding time_encoding = PointTimeEncoding::kRelativeS;
  double sweep_s = 0.1;                 // duration of one frame
  double rate_hz = 10.0;
  double min_range_m = 0.0;             // closer returns are dropped at ingest
  std::optional<double> range_noise_m;  // 1-sigma
};

enum class AccelUnit { kMetresPerSecond2, kStandardGravity };
enum class GyroUnit { kRadiansPerSecond, kDegreesPerSecond };

// Readings at or beyond a limit (absolute value, per axis, in SI units) are flagged.
struct ImuSaturation {
  double accel_m_s2 = 0.0;
  double gyro_rad_s = 0.0;
};

// Continuous-time noise densities and bias instabilities.
struct ImuNoise {
  double gyro_noise_rad_s_sqrt_hz = 0.0;
  double gyro_bias_instability_rad_s = 0.0;
  double gyro_bias_random_walk_rad_s2_sqrt_hz = 0.0;
  double accel_noise_m_s2_sqrt_hz = 0.0;
  double accel_bias_instability_m_s2 = 0.0;
  double accel_bias_random_walk_m_s3_sqrt_hz = 0.0;
};

struct ImuRig {
  std::string topic;  // sensor_msgs/Imu
  AccelUnit accel_unit = AccelUnit::kMetresPerSecond2;
  GyroUnit gyro_unit = GyroUnit::kRadiansPerSecond;
  double rate_hz = 200.0;
  std::optional<ImuSaturation> saturation;
  std::optional<ImuNoise> noise;
};

struct CameraIntrinsics {
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
};

struct CameraRig {
  std::string topic;  // sensor_msgs/CompressedImage or sensor_msgs/Image
  RigPose T_imu_camera;
  int width = 0, height = 0;
  CameraIntrinsics intrinsics;
  std::array<double, 4> distortion{0.0, 0.0, 0.0, 0.0};  // radtan k1 k2 p1 p2
  double time_offset_s = 0.0;                           // t_imu = t_stamp + time_offset_s
  double rate_hz = 20.0;
};

struct GnssRig {
  std::string topic;  // sensor_msgs/NavSatFix
  std::array<double, 3> lever_arm_m{0.0, 0.0, 0.0};  // antenna phase centre in the IMU frame
  double rate_hz = 10.0;
};

struct WheelRig {
  std::string topic;  // geometry_msgs/TwistStamped, twist.linear.x in m/s
  double rate_hz = 50.0;
};

struct Rig {
  std::string name;
  StampSource stamp_source = StampSource::kHeader;
  LidarRig lidar;
  ImuRig imu;
  std::optional<CameraRig> camera;
  std::optional<GnssRig> gnss;
  std::optional<WheelRig> wheel;
};

// Parses a rig.yaml file. ConfigError names the file, line and key; InputError if unreadable.
Rig readRigFile(const std::filesystem::path& file);
// Parses rig.yaml text; `source` names it in errors.
Rig parseRig(const std::string& yaml, const std::string& source);
// The rig with every key written out (defaults filled in), in the key order of docs/RIG.md.
// parseRig(rigToYaml(r)) == r.
std::string rigToYaml(const Rig& rig);

// Names as written in rig.yaml.
const char* toString(StampSource s);
const char* toString(PointTimeEncoding e);
const char* toString(AccelUnit u);
const char* toString(GyroUnit u);

}  // namespace metroloc
