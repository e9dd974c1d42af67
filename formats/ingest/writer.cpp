#include "formats/ingest/writer.h"

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace metroloc {

namespace {

// Large stdio buffers: the LiDAR stream is written at tens of MB/s.
constexpr std::size_t kWriteBufferBytes = 1 << 20;

[[noreturn]] void writeFailed(const std::filesystem::path& path) {
  throw std::runtime_error(path.string() + ": write failed: " + std::strerror(errno));
}

}  // namespace

RecordFile::RecordFile(std::filesystem::path path, const char (&magic)[8], std::uint32_t recordBytes)
    : path_(std::move(path)), recordBytes_(recordBytes) {
  file_ = std::fopen(path_.c_str(), "wb");
  if (!file_) writeFailed(path_);
  std::setvbuf(file_, nullptr, _IOFBF, kWriteBufferBytes);
  FileHeader header{};
  std::memcpy(header.magic, magic, sizeof header.magic);
  header.version = kIngestFormatVersion;
  header.record_bytes = recordBytes_;
  if (std::fwrite(&header, sizeof header, 1, file_) != 1) writeFailed(path_);
}

RecordFile::~RecordFile() {
  if (file_) std::fclose(file_);  // not closed(): an error unwinds; the header keeps count 0
}

void RecordFile::append(const void* records, std::size_t count) {
  if (count == 0) return;
  if (std::fwrite(records, recordBytes_, count, file_) != count) writeFailed(path_);
  count_ += count;
}

void RecordFile::close() {
  if (!file_) return;
  const std::uint64_t count = count_;
  if (std::fseek(file_, offsetof(FileHeader, count), SEEK_SET) != 0 ||
      std::fwrite(&count, sizeof count, 1, file_) != 1 || std::fflush(file_) != 0)
    writeFailed(path_);
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) writeFailed(path_);
}

IngestWriter::IngestWriter(const std::filesystem::path& dir, bool camera, bool gnss, bool wheel)
    : imu_(dir / IngestFileNames::kImu, kMagicImu, sizeof(ImuSample)),
      lidarPoints_(dir / IngestFileNames::kLidarPoints, kMagicLidarPoints, sizeof(LidarPoint)),
      lidarIndex_(dir / IngestFileNames::kLidarIndex, kMagicLidarIndex, sizeof(LidarFrameEntry)) {
  if (camera) {
    cameraBlobs_ = std::make_unique<RecordFile>(dir / IngestFileNames::kCameraBlobs, kMagicCameraBlobs, 1);
    cameraIndex_ = std::make_unique<RecordFile>(dir / IngestFileNames::kCameraIndex, kMagicCameraIndex, sizeof(CameraImageEntry));
  }
  if (gnss) gnss_ = std::make_unique<RecordFile>(dir / IngestFileNames::kGnss, kMagicGnss, sizeof(GnssFix));
  if (wheel) wheel_ = std::make_unique<RecordFile>(dir / IngestFileNames::kWheel, kMagicWheel, sizeof(WheelSpeed));
}

IngestWriter::~IngestWriter() = default;

void IngestWriter::addImu(const ImuSample& sample) { imu_.append(&sample, 1); }

void IngestWriter::addLidarFrame(LidarFrameEntry entry, const LidarPoint* points, std::size_t count) {
  entry.first_point = lidarPoints_.count();
  entry.point_count = static_cast<std::uint32_t>(count);
  lidarPoints_.append(points, count);
  lidarIndex_.append(&entry, 1);
}

void IngestWriter::addCameraImage(CameraImageEntry entry, const std::uint8_t* bytes, std::size_t size) {
  if (!cameraIndex_) throw std::logic_error("IngestWriter: the rig has no camera");
  entry.offset = cameraBlobs_->count();
  entry.bytes = size;
  cameraBlobs_->append(bytes, size);
  cameraIndex_->append(&entry, 1);
}

void IngestWriter::addGnss(const GnssFix& fix) {
  if (!gnss_) throw std::logic_error("IngestWriter: the rig has no GNSS");
  gnss_->append(&fix, 1);
}

void IngestWriter::addWheel(const WheelSpeed& speed) {
  if (!wheel_) throw std::logic_error("IngestWriter: the rig has no wheel odometer");
  wheel_->append(&speed, 1);
}

void IngestWriter::close() {
  imu_.close();
  lidarPoints_.close();
  lidarIndex_.close();
  for (auto* f : {cameraBlobs_.get(), cameraIndex_.get(), gnss_.get(), wheel_.get()})
    if (f) f->close();
}

}  // namespace metroloc
