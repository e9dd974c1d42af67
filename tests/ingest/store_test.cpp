// The compact on-disk form (formats/ingest/writer.h, reader.h): random streams written and read
// back exactly, time lookups against brute force, and damaged files refused with the file named.
#include <cstring>
#include <fstream>
#include <random>

#include <gtest/gtest.h>

#include "formats/ingest/reader.h"
#include "formats/ingest/writer.h"
#include "sim_bag.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;
using namespace metroloc;
using metroloc::test::makeTempDir;
using metroloc::test::writeText;

namespace {

struct Written {
  std::vector<ImuSample> imu;
  std::vector<LidarFrameEntry> frames;
  std::vector<std::vector<LidarPoint>> points;
  std::vector<CameraImageEntry> images;
  std::vector<std::vector<std::uint8_t>> imageBytes;
  std::vector<GnssFix> gnss;
  std::vector<WheelSpeed> wheel;
};

// Random, strictly increasing streams (irregular steps, some empty frames).
Written writeRandom(const fs::path& dir, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Written w;
  IngestWriter out(dir, true, true, true);
  double t = 100.0 + seed;
  for (int i = 0; i < 2000; ++i) {
    t += 0.001 + 0.009 * u(rng);
    ImuSample s{};
    s.t_s = t;
    for (int k = 0; k < 3; ++k) s.gyro_rad_s[k] = u(rng) - 0.5, s.accel_m_s2[k] = 9.0 * u(rng);
    s.flags = u(rng) < 0.05 ? std::uint32_t{kImuAccelSaturatedZ} : 0u;
    out.addImu(s);
    w.imu.push_back(s);
  }
  t = 100.0 + seed;
  for (int f = 0; f < 40; ++f) {
    t += 0.05 + 0.1 * u(rng);
    const int n = f % 7 == 3 ? 0 : static_cast<int>(500 * u(rng));
    std::vector<LidarPoint> pts(n);
    for (auto& p : pts) p = LidarPoint{float(u(rng)), float(u(rng)), float(u(rng)), float(255 * u(rng)), float(0.1 * u(rng))};
    LidarFrameEntry e{};
    e.t_start_s = t;
    e.t_bag_s = t + 0.01;
    e.dropped_count = f;
    e.sweep_s = 0.1f;
    out.addLidarFrame(e, pts.data(), pts.size());
    e.first_point = 0;
    for (const auto& q : w.points) e.first_point += q.size();
    e.point_count = n;
    w.frames.push_back(e);
    w.points.push_back(pts);
  }
  t = 100.0 + seed;
  for (int i = 0; i < 30; ++i) {
    t += 0.05 * (0.5 + u(rng));
    std::vector<std::uint8_t> bytes(1 + static_cast<int>(3000 * u(rng)));
    for (auto& b : bytes) b = static_cast<std::uint8_t>(256 * u(rng));
    CameraImageEntry e{};
    e.t_s = t;
    e.width = 64, e.height = 48, e.encoding = ImageEncoding::kJpeg;
    out.addCameraImage(e, bytes.data(), bytes.size());
    e.offset = 0;
    for (const auto& b : w.imageBytes) e.offset += b.size();
    e.bytes = bytes.size();
    w.images.push_back(e);
    w.imageBytes.push_back(bytes);
  }
  t = 100.0 + seed;
  for (int i = 0; i < 50; ++i) {
    t += 0.1;
    GnssFix g{};
    g.t_s = t, g.lat_deg = 48 + u(rng), g.lon_deg = 11 + u(rng), g.h_m = 500 * u(rng), g.status = 2, g.covariance_type = 2;
    g.covariance_enu_m2[0] = g.covariance_enu_m2[4] = 4e-4, g.covariance_enu_m2[8] = 16e-4;
    out.addGnss(g);
    w.gnss.push_back(g);
  }
  t = 100.0 + seed;
  for (int i = 0; i < 100; ++i) {
    t += 0.02;
    const WheelSpeed s{t, 12.0 * u(rng)};
    out.addWheel(s);
    w.wheel.push_back(s);
  }
  out.close();
  writeText(dir / "manifest.json", "{}\n");
  return w;
}

template <class T>
bool sameBytes(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Brute-force closed interval [t0, t1] of a time-sorted vector.
template <class T, class F>
std::pair<std::size_t, std::size_t> bruteBetween(const std::vector<T>& v, double t0, double t1, F time) {
  std::size_t first = v.size(), n = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (time(v[i]) >= t0 && time(v[i]) <= t1) first = std::min(first, i), ++n;
  return {n ? first : 0, n};
}

void truncateFile(const fs::path& file, std::uintmax_t bytes) { fs::resize_file(file, bytes); }

std::string openError(const fs::path& dir) {
  try {
    IngestReader r(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(IngestStore, RoundTripsEveryStreamExactly) {
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const fs::path dir = makeTempDir("store");
    const Written w = writeRandom(dir, seed);
    const IngestReader r(dir);
    ASSERT_EQ(r.imu().size(), w.imu.size());
    for (std::size_t i = 0; i < w.imu.size(); ++i) ASSERT_TRUE(sameBytes(r.imu()[i], w.imu[i])) << i;
    ASSERT_EQ(r.lidarFrames().size(), w.frames.size());
    for (std::size_t f = 0; f < w.frames.size(); ++f) {
      ASSERT_TRUE(sameBytes(r.lidarFrames()[f], w.frames[f])) << f;
      const auto pts = r.lidarPoints(f);
      ASSERT_EQ(pts.size(), w.points[f].size());
      for (std::size_t k = 0; k < pts.size(); ++k) ASSERT_TRUE(sameBytes(pts[k], w.points[f][k]));
    }
    ASSERT_TRUE(r.hasCamera());
    ASSERT_EQ(r.cameraImages().size(), w.images.size());
    for (std::size_t i = 0; i < w.images.size(); ++i) {
      ASSERT_TRUE(sameBytes(r.cameraImages()[i], w.images[i]));
      const auto bytes = r.cameraImageBytes(i);
      ASSERT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), w.imageBytes[i]);
    }
    ASSERT_EQ(r.gnss().size(), w.gnss.size());
    for (std::size_t i = 0; i < w.gnss.size(); ++i) ASSERT_TRUE(sameBytes(r.gnss()[i], w.gnss[i]));
    ASSERT_EQ(r.wheel().size(), w.wheel.size());
    for (std::size_t i = 0; i < w.wheel.size(); ++i) ASSERT_TRUE(sameBytes(r.wheel()[i], w.wheel[i]));
    fs::remove_all(dir);
  }
}

TEST(IngestStore, ReleasedPagesReadBackTheSameBytes) {
  // releaseLidarPoints / releaseCameraImages drop mapped pages of a read-only file: what is read
  // after is what was written (the kernel maps the pages again), and out-of-range calls do nothing.
  const fs::path dir = makeTempDir("store");
  const Written w = writeRandom(dir, 7);
  const IngestReader r(dir);
  r.releaseLidarPoints(0, r.lidarFrames().size());
  r.releaseCameraImages(0, r.cameraImages().size());
  r.releaseCameraImages(3, 1);
  r.releaseCameraImages(0, r.cameraImages().size() + 5);
  for (std::size_t f = 0; f < w.frames.size(); ++f) {
    const auto pts = r.lidarPoints(f);
    ASSERT_EQ(pts.size(), w.points[f].size());
    for (std::size_t k = 0; k < pts.size(); ++k) ASSERT_TRUE(sameBytes(pts[k], w.points[f][k]));
  }
  for (std::size_t i = 0; i < w.images.size(); ++i) {
    const auto bytes = r.cameraImageBytes(i);
    ASSERT_EQ(std::vector<std::uint8_t>(bytes.begin(), bytes.end()), w.imageBytes[i]);
  }
  fs::remove_all(dir);
}

TEST(IngestStore, TimeLookupsMatchBruteForce) {
  for (unsigned seed : {4u, 5u, 6u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const fs::path dir = makeTempDir("store");
    const Written w = writeRandom(dir, seed);
    const IngestReader r(dir);
    std::mt19937 rng(seed);
    const double lo = w.imu.front().t_s - 1.0, hi = w.imu.back().t_s + 1.0;
    std::uniform_real_distribution<double> u(lo, hi);
    for (int q = 0; q < 500; ++q) {
      double t0 = u(rng), t1 = u(rng);
      if (q % 10 == 0) t0 = t1 = w.imu[q % w.imu.size()].t_s;  // exact hits: closed interval
      if (t1 < t0) std::swap(t0, t1);
      const auto imu = r.imuBetween(t0, t1);
      const auto [first, n] = bruteBetween(w.imu, t0, t1, [](const ImuSample& s) { return s.t_s; });
      ASSERT_EQ(imu.size(), n);
      if (n) {
        ASSERT_EQ(imu.begin(), r.imu().begin() + first);
      }
      const auto [ff, fn] = bruteBetween(w.frames, t0, t1, [](const LidarFrameEntry& e) { return e.t_start_s; });
      const auto frames = r.lidarFramesBetween(t0, t1);
      ASSERT_EQ(frames.second - frames.first, fn);
      if (fn) {
        ASSERT_EQ(frames.first, ff);
      }
      ASSERT_EQ(r.gnssBetween(t0, t1).size(), bruteBetween(w.gnss, t0, t1, [](const GnssFix& g) { return g.t_s; }).second);
      ASSERT_EQ(r.wheelBetween(t0, t1).size(), bruteBetween(w.wheel, t0, t1, [](const WheelSpeed& g) { return g.t_s; }).second);

      // The frame at t: the last starting at or before it.
      std::optional<std::size_t> at;
      for (std::size_t f = 0; f < w.frames.size(); ++f)
        if (w.frames[f].t_start_s <= t0) at = f;
      ASSERT_EQ(r.lidarFrameAt(t0), at);
      // The nearest image.
      std::size_t best = 0;
      for (std::size_t i = 1; i < w.images.size(); ++i)
        if (std::abs(w.images[i].t_s - t0) < std::abs(w.images[best].t_s - t0)) best = i;
      ASSERT_EQ(r.cameraImageNearest(t0), best);
    }
    EXPECT_TRUE(r.imuBetween(5.0, 4.0).empty());
    fs::remove_all(dir);
  }
}

TEST(IngestStore, OptionalStreamsMayBeAbsent) {
  const fs::path dir = makeTempDir("store");
  {
    IngestWriter out(dir, false, false, false);
    out.addImu(ImuSample{1.0, {0, 0, 0}, {0, 0, 9.8}, 0, 0});
    out.close();
  }
  writeText(dir / "manifest.json", "{}\n");
  const IngestReader r(dir);
  EXPECT_EQ(r.imu().size(), 1u);
  EXPECT_FALSE(r.hasCamera() || r.hasGnss() || r.hasWheel());
  EXPECT_TRUE(r.cameraImages().empty() && r.gnss().empty() && r.wheel().empty());
  EXPECT_FALSE(r.cameraImageNearest(1.0));
  EXPECT_FALSE(r.lidarFrameAt(1.0));
  fs::remove_all(dir);
}

TEST(IngestStore, DamagedFilesAreRefusedNamingTheFile) {
  const fs::path dir = makeTempDir("store");
  writeRandom(dir, 7);
  ASSERT_EQ(openError(dir), "");
  const fs::path backup = makeTempDir("store-backup");
  for (const auto& e : fs::directory_iterator(dir)) fs::copy_file(e.path(), backup / e.path().filename());
  auto restore = [&] {
    for (const auto& e : fs::directory_iterator(backup)) fs::copy_file(e.path(), dir / e.path().filename(), fs::copy_options::overwrite_existing);
  };

  truncateFile(dir / "imu.bin", 32 + 64 * 10 + 5);
  EXPECT_NE(openError(dir).find("imu.bin: 677 bytes, but header.count 2000 needs 128032"), std::string::npos) << openError(dir);
  restore();

  {  // a lidar.bin where imu.bin should be
    fs::copy_file(dir / "lidar.bin", dir / "imu.bin", fs::copy_options::overwrite_existing);
    EXPECT_NE(openError(dir).find("imu.bin: header.magic: not a MLIMU file"), std::string::npos) << openError(dir);
    restore();
  }
  {  // a version from the future
    std::fstream f(dir / "wheel.bin", std::ios::in | std::ios::out | std::ios::binary);
    const std::uint32_t v = 99;
    f.seekp(8);
    f.write(reinterpret_cast<const char*>(&v), 4);
    f.close();
    EXPECT_NE(openError(dir).find("wheel.bin: header.version: 99"), std::string::npos) << openError(dir);
    restore();
  }
  {  // an index pointing past the points
    std::fstream f(dir / "lidar_index.bin", std::ios::in | std::ios::out | std::ios::binary);
    const std::uint32_t n = 1u << 30;
    f.seekp(32 + offsetof(LidarFrameEntry, point_count));
    f.write(reinterpret_cast<const char*>(&n), 4);
    f.close();
    EXPECT_NE(openError(dir).find("lidar_index.bin: frame 0: first_point 0 / point_count 1073741824"), std::string::npos) << openError(dir);
    restore();
  }
  {  // time going backwards
    std::fstream f(dir / "gnss.bin", std::ios::in | std::ios::out | std::ios::binary);
    const double t = 0.0;
    f.seekp(32 + sizeof(GnssFix) * 3);
    f.write(reinterpret_cast<const char*>(&t), 8);
    f.close();
    EXPECT_NE(openError(dir).find("gnss.bin: record 3: t_s 0.000000 is not after the previous record's"), std::string::npos) << openError(dir);
    restore();
  }
  fs::remove(dir / "manifest.json");
  EXPECT_NE(openError(dir).find("manifest.json: missing"), std::string::npos);
  fs::remove_all(dir);
  fs::remove_all(backup);
}
