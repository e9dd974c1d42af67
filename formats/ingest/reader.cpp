#include "formats/ingest/reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>

#include "formats/ingest/writer.h"
#include "stagekit/errors.h"

namespace metroloc {

namespace {

// One read-only mapping of a whole file.
class MappedFile {
 public:
  MappedFile() = default;
  explicit MappedFile(const std::filesystem::path& path) : path_(path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
      ::close(fd);
      throw InputError(path.string() + ": cannot stat: " + std::strerror(errno));
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
      if (p == MAP_FAILED) {
        ::close(fd);
        throw InputError(path.string() + ": cannot map: " + std::strerror(errno));
      }
      data_ = static_cast<const std::uint8_t*>(p);
    }
    ::close(fd);
  }
  ~MappedFile() {
    if (data_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
  }
  MappedFile(MappedFile&& o) noexcept { *this = std::move(o); }
  MappedFile& operator=(MappedFile&& o) noexcept {
    std::swap(path_, o.path_);
    std::swap(data_, o.data_);
    std::swap(size_, o.size_);
    return *this;
  }
  const std::filesystem::path& path() const { return path_; }
  const std::uint8_t* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  std::filesystem::path path_;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
};

// A mapped record file with its header checked.
template <class T>
struct RecordStream {
  MappedFile file;
  Records<T> records;

  void open(const std::filesystem::path& path, const char (&magic)[8], std::uint32_t recordBytes) {
    file = MappedFile(path);
    const std::string name = path.string();
    if (file.size() < sizeof(FileHeader)) throw InputError(name + ": shorter than its 32-byte header");
    FileHeader h;
    std::memcpy(&h, file.data(), sizeof h);
    if (std::memcmp(h.magic, magic, sizeof h.magic) != 0) throw InputError(name + ": header.magic: not a " + std::string(magic) + " file");
    if (h.version != kIngestFormatVersion)
      throw InputError(name + ": header.version: " + std::to_string(h.version) + ", this build reads " +
                       std::to_string(kIngestFormatVersion) + " (rerun metroloc-ingest)");
    if (h.record_bytes != recordBytes)
      throw InputError(name + ": header.record_bytes: " + std::to_string(h.record_bytes) + ", expected " + std::to_string(recordBytes));
    const std::uint64_t expected = sizeof(FileHeader) + h.count * recordBytes;
    if (file.size() != expected)
      throw InputError(name + ": " + std::to_string(file.size()) + " bytes, but header.count " + std::to_string(h.count) +
                       " needs " + std::to_string(expected) + " (truncated or not closed)");
    records = Records<T>(reinterpret_cast<const T*>(file.data() + sizeof(FileHeader)), h.count);
  }
};

double timeOf(const ImuSample& s) { return s.t_s; }
double timeOf(const LidarFrameEntry& s) { return s.t_start_s; }
double timeOf(const CameraImageEntry& s) { return s.t_s; }
double timeOf(const GnssFix& s) { return s.t_s; }
double timeOf(const WheelSpeed& s) { return s.t_s; }

// Every record's t_s is finite and later than the one before.
template <class T>
void checkIncreasing(const Records<T>& r, const std::filesystem::path& file) {
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double t = timeOf(r[i]);
    if (!std::isfinite(t) || (i > 0 && !(t > timeOf(r[i - 1]))))
      throw InputError(file.string() + ": record " + std::to_string(i) + ": t_s " + std::to_string(t) +
                       " is not after the previous record's");
  }
}

struct ByTime {
  template <class T>
  bool operator()(const T& r, double t) const { return timeOf(r) < t; }
  template <class T>
  bool operator()(double t, const T& r) const { return t < timeOf(r); }
};

template <class T>
Records<T> between(const Records<T>& r, double t0, double t1) {
  if (!(t0 <= t1)) return {};
  const T* lo = std::lower_bound(r.begin(), r.end(), t0, ByTime{});
  const T* hi = std::upper_bound(lo, r.end(), t1, ByTime{});
  return Records<T>(lo, static_cast<std::size_t>(hi - lo));
}

}  // namespace

struct IngestReader::Impl {
  std::filesystem::path dir;
  RecordStream<ImuSample> imu;
  RecordStream<LidarPoint> lidarPoints;
  RecordStream<LidarFrameEntry> lidarIndex;
  RecordStream<std::uint8_t> cameraBlobs;
  RecordStream<CameraImageEntry> cameraIndex;
  RecordStream<GnssFix> gnss;
  RecordStream<WheelSpeed> wheel;
  bool camera = false, hasGnss = false, hasWheel = false;
};

IngestReader::IngestReader(const std::filesystem::path& dir) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.dir = dir;
  if (!std::filesystem::is_regular_file(dir / "manifest.json"))
    throw InputError((dir / "manifest.json").string() + ": missing; is " + dir.string() + " a completed ingest output?");
  m.imu.open(dir / IngestFileNames::kImu, kMagicImu, sizeof(ImuSample));
  checkIncreasing(m.imu.records, m.imu.file.path());
  m.lidarPoints.open(dir / IngestFileNames::kLidarPoints, kMagicLidarPoints, sizeof(LidarPoint));
  m.lidarIndex.open(dir / IngestFileNames::kLidarIndex, kMagicLidarIndex, sizeof(LidarFrameEntry));
  checkIncreasing(m.lidarIndex.records, m.lidarIndex.file.path());
  std::uint64_t next = 0;
  for (std::size_t i = 0; i < m.lidarIndex.records.size(); ++i) {
    const auto& e = m.lidarIndex.records[i];
    if (e.first_point != next || e.first_point + e.point_count > m.lidarPoints.records.size())
      throw InputError(m.lidarIndex.file.path().string() + ": frame " + std::to_string(i) + ": first_point " +
                       std::to_string(e.first_point) + " / point_count " + std::to_string(e.point_count) +
                       " do not match lidar.bin (" + std::to_string(m.lidarPoints.records.size()) + " points)");
    next += e.point_count;
  }
  if (next != m.lidarPoints.records.size())
    throw InputError(m.lidarPoints.file.path().string() + ": holds " + std::to_string(m.lidarPoints.records.size()) +
                     " points, the index accounts for " + std::to_string(next));

  if (std::filesystem::exists(dir / IngestFileNames::kCameraIndex)) {
    m.camera = true;
    m.cameraBlobs.open(dir / IngestFileNames::kCameraBlobs, kMagicCameraBlobs, 1);
    m.cameraIndex.open(dir / IngestFileNames::kCameraIndex, kMagicCameraIndex, sizeof(CameraImageEntry));
    checkIncreasing(m.cameraIndex.records, m.cameraIndex.file.path());
    for (std::size_t i = 0; i < m.cameraIndex.records.size(); ++i) {
      const auto& e = m.cameraIndex.records[i];
      if (e.offset > m.cameraBlobs.records.size() || e.bytes > m.cameraBlobs.records.size() - e.offset)
        throw InputError(m.cameraIndex.file.path().string() + ": image " + std::to_string(i) + ": offset " +
                         std::to_string(e.offset) + " + bytes " + std::to_string(e.bytes) + " beyond camera.bin");
    }
  }
  if (std::filesystem::exists(dir / IngestFileNames::kGnss)) {
    m.hasGnss = true;
    m.gnss.open(dir / IngestFileNames::kGnss, kMagicGnss, sizeof(GnssFix));
    checkIncreasing(m.gnss.records, m.gnss.file.path());
  }
  if (std::filesystem::exists(dir / IngestFileNames::kWheel)) {
    m.hasWheel = true;
    m.wheel.open(dir / IngestFileNames::kWheel, kMagicWheel, sizeof(WheelSpeed));
    checkIncreasing(m.wheel.records, m.wheel.file.path());
  }
}

IngestReader::~IngestReader() = default;
IngestReader::IngestReader(IngestReader&&) noexcept = default;
IngestReader& IngestReader::operator=(IngestReader&&) noexcept = default;

const std::filesystem::path& IngestReader::dir() const { return impl_->dir; }

Records<ImuSample> IngestReader::imu() const { return impl_->imu.records; }
Records<ImuSample> IngestReader::imuBetween(double t0_s, double t1_s) const { return between(impl_->imu.records, t0_s, t1_s); }

Records<LidarFrameEntry> IngestReader::lidarFrames() const { return impl_->lidarIndex.records; }

namespace {

// The whole pages of a mapped, read-only file between begin and end go back to the kernel: clean
// pages, so dropping them loses nothing, and a later read maps them again.
void releaseMappedPages(const void* begin, const void* end) {
  const std::uintptr_t page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const std::uintptr_t a = (reinterpret_cast<std::uintptr_t>(begin) + page - 1) / page * page;
  const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(end) / page * page;
  if (b > a) ::madvise(reinterpret_cast<void*>(a), b - a, MADV_DONTNEED);
}

}  // namespace

void IngestReader::releaseLidarPoints(std::size_t first, std::size_t last) const {
  const auto& index = impl_->lidarIndex.records;
  if (first >= last || last > index.size()) return;
  releaseMappedPages(impl_->lidarPoints.records.data() + index[first].first_point,
                     impl_->lidarPoints.records.data() + index[last - 1].first_point + index[last - 1].point_count);
}

void IngestReader::releaseCameraImages(std::size_t first, std::size_t last) const {
  const auto& index = impl_->cameraIndex.records;
  if (first >= last || last > index.size()) return;
  releaseMappedPages(impl_->cameraBlobs.records.data() + index[first].offset,
                     impl_->cameraBlobs.records.data() + index[last - 1].offset + index[last - 1].bytes);
}

Records<LidarPoint> IngestReader::lidarPoints(std::size_t frame) const {
  const auto& index = impl_->lidarIndex.records;
  if (frame >= index.size()) throw std::out_of_range("IngestReader::lidarPoints: frame " + std::to_string(frame));
  return Records<LidarPoint>(impl_->lidarPoints.records.data() + index[frame].first_point, index[frame].point_count);
}

std::optional<std::size_t> IngestReader::lidarFrameAt(double t_s) const {
  const auto& index = impl_->lidarIndex.records;
  const auto* it = std::upper_bound(index.begin(), index.end(), t_s, ByTime{});
  if (it == index.begin()) return std::nullopt;
  return static_cast<std::size_t>(it - index.begin()) - 1;
}

std::pair<std::size_t, std::size_t> IngestReader::lidarFramesBetween(double t0_s, double t1_s) const {
  const auto& index = impl_->lidarIndex.records;
  const auto r = between(index, t0_s, t1_s);
  const std::size_t first = r.empty() ? 0 : static_cast<std::size_t>(r.begin() - index.begin());
  return {first, first + r.size()};
}

bool IngestReader::hasCamera() const { return impl_->camera; }
Records<CameraImageEntry> IngestReader::cameraImages() const { return impl_->cameraIndex.records; }

Records<std::uint8_t> IngestReader::cameraImageBytes(std::size_t image) const {
  const auto& index = impl_->cameraIndex.records;
  if (image >= index.size()) throw std::out_of_range("IngestReader::cameraImageBytes: image " + std::to_string(image));
  return Records<std::uint8_t>(impl_->cameraBlobs.records.data() + index[image].offset, index[image].bytes);
}

std::optional<std::size_t> IngestReader::cameraImageNearest(double t_s) const {
  const auto& index = impl_->cameraIndex.records;
  if (index.empty()) return std::nullopt;
  const auto* it = std::lower_bound(index.begin(), index.end(), t_s, ByTime{});
  if (it == index.end()) return index.size() - 1;
  const std::size_t i = static_cast<std::size_t>(it - index.begin());
  if (i > 0 && t_s - index[i - 1].t_s <= index[i].t_s - t_s) return i - 1;
  return i;
}

bool IngestReader::hasGnss() const { return impl_->hasGnss; }
Records<GnssFix> IngestReader::gnss() const { return impl_->gnss.records; }
Records<GnssFix> IngestReader::gnssBetween(double t0_s, double t1_s) const { return between(impl_->gnss.records, t0_s, t1_s); }
bool IngestReader::hasWheel() const { return impl_->hasWheel; }
Records<WheelSpeed> IngestReader::wheel() const { return impl_->wheel.records; }
Records<WheelSpeed> IngestReader::wheelBetween(double t0_s, double t1_s) const { return between(impl_->wheel.records, t0_s, t1_s); }

}  // namespace metroloc
