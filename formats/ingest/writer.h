#pragma once
// Writes the ingest stage's compact on-disk form (records.h, formats/README.md) one record at a
// time: memory stays bounded by the write buffers whatever the length of the recording.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "formats/ingest/records.h"

namespace metroloc {

// One file: the 32-byte FileHeader, then records appended through a buffer. close() writes the
// final count into the header and flushes; a file not closed keeps count 0, which readers reject
// unless the file is exactly a header (so a half-written file is never mistaken for a whole one).
class RecordFile {
 public:
  RecordFile(std::filesystem::path path, const char (&magic)[8], std::uint32_t recordBytes);
  ~RecordFile();
  RecordFile(const RecordFile&) = delete;
  RecordFile& operator=(const RecordFile&) = delete;

  void append(const void* records, std::size_t count);
  std::uint64_t count() const { return count_; }
  const std::filesystem::path& path() const { return path_; }
  void close();

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  std::uint32_t recordBytes_;
  std::uint64_t count_ = 0;
};

// The files of RUN/ingest/ (names in IngestFileNames): imu and lidar always, camera, gnss and wheel
// when the rig has those sensors.
struct IngestFileNames {
  static constexpr const char* kImu = "imu.bin";
  static constexpr const char* kLidarPoints = "lidar.bin";
  static constexpr const char* kLidarIndex = "lidar_index.bin";
  static constexpr const char* kCameraBlobs = "camera.bin";
  static constexpr const char* kCameraIndex = "camera_index.bin";
  static constexpr const char* kGnss = "gnss.bin";
  static constexpr const char* kWheel = "wheel.bin";
};

class IngestWriter {
 public:
  IngestWriter(const std::filesystem::path& dir, bool camera, bool gnss, bool wheel);
  ~IngestWriter();

  void addImu(const ImuSample& sample);
  // Appends one frame: `entry.first_point` and `entry.point_count` are set here.
  void addLidarFrame(LidarFrameEntry entry, const LidarPoint* points, std::size_t count);
  // Appends one image: `entry.offset` and `entry.bytes` are set here.
  void addCameraImage(CameraImageEntry entry, const std::uint8_t* bytes, std::size_t size);
  void addGnss(const GnssFix& fix);
  void addWheel(const WheelSpeed& speed);

  std::uint64_t imuCount() const { return imu_.count(); }
  std::uint64_t lidarFrameCount() const { return lidarIndex_.count(); }
  std::uint64_t lidarPointCount() const { return lidarPoints_.count(); }
  std::uint64_t cameraImageCount() const { return cameraIndex_ ? cameraIndex_->count() : 0; }
  std::uint64_t cameraBytes() const { return cameraBlobs_ ? cameraBlobs_->count() : 0; }
  std::uint64_t gnssCount() const { return gnss_ ? gnss_->count() : 0; }
  std::uint64_t wheelCount() const { return wheel_ ? wheel_->count() : 0; }
  bool hasCamera() const { return cameraIndex_ != nullptr; }
  bool hasGnss() const { return gnss_ != nullptr; }
  bool hasWheel() const { return wheel_ != nullptr; }

  // Writes the counts into the headers and flushes every file.
  void close();

 private:
  RecordFile imu_, lidarPoints_, lidarIndex_;
  std::unique_ptr<RecordFile> cameraBlobs_, cameraIndex_, gnss_, wheel_;
};

}  // namespace metroloc
