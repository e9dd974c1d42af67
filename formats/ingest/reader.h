#pragma once
// Reads the ingest stage's compact on-disk form (RUN/ingest/, formats/README.md) in place: every
// file is memory-mapped, so opening costs no copying, records are used where they lie, and memory
// is the page cache's. Lookups by time are binary searches (every stream is strictly increasing
// in t_s). Opening validates each file (magic, version, record size, count against the file size,
// index offsets, increasing times) and throws InputError naming the file and what is wrong.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "formats/ingest/records.h"

namespace metroloc {

// A view of consecutive records inside a mapped file. Valid while the IngestReader lives.
template <class T>
class Records {
 public:
  Records() = default;
  Records(const T* data, std::size_t size) : data_(data), size_(size) {}
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }
  const T* data() const { return data_; }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  const T& front() const { return data_[0]; }
  const T& back() const { return data_[size_ - 1]; }

 private:
  const T* data_ = nullptr;
  std::size_t size_ = 0;
};

class IngestReader {
 public:
  // `dir` is RUN/ingest (a committed ingest output).
  explicit IngestReader(const std::filesystem::path& dir);
  ~IngestReader();
  IngestReader(IngestReader&&) noexcept;
  IngestReader& operator=(IngestReader&&) noexcept;

  const std::filesystem::path& dir() const;

  // IMU samples, all or those with t0_s <= t_s <= t1_s.
  Records<ImuSample> imu() const;
  Records<ImuSample> imuBetween(double t0_s, double t1_s) const;

  // LiDAR frames in time order, and the points of one frame (by its index).
  Records<LidarFrameEntry> lidarFrames() const;
  Records<LidarPoint> lidarPoints(std::size_t frame) const;
  // Lets the kernel drop the mapped pages of frames [first, last) (they are read again from the
  // file if used later): a stage streaming through a long run keeps its resident memory bounded.
  void releaseLidarPoints(std::size_t first, std::size_t last) const;
  // The last frame that starts at or before t_s; nullopt before the first frame.
  std::optional<std::size_t> lidarFrameAt(double t_s) const;
  // Frames with t0_s <= t_start_s <= t1_s, as [first, last) indices.
  std::pair<std::size_t, std::size_t> lidarFramesBetween(double t0_s, double t1_s) const;

  // Camera images (empty when the rig has no camera), and the bytes of one image.
  bool hasCamera() const;
  Records<CameraImageEntry> cameraImages() const;
  Records<std::uint8_t> cameraImageBytes(std::size_t image) const;
  // Lets the kernel drop the mapped pages of images [first, last), as releaseLidarPoints.
  void releaseCameraImages(std::size_t first, std::size_t last) const;
  // The image closest in time to t_s; nullopt when there are none.
  std::optional<std::size_t> cameraImageNearest(double t_s) const;

  // GNSS fixes and wheel speeds (empty when the rig has no such sensor).
  bool hasGnss() const;
  Records<GnssFix> gnss() const;
  Records<GnssFix> gnssBetween(double t0_s, double t1_s) const;
  bool hasWheel() const;
  Records<WheelSpeed> wheel() const;
  Records<WheelSpeed> wheelBetween(double t0_s, double t1_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc
