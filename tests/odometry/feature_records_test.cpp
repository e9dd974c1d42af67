// odometry/features.bin: what the writer writes, the reader reads back exactly, and a truncated
// or foreign file is an error naming the file.
#include "formats/odometry/feature_records.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "stagekit/errors.h"

namespace metroloc {
namespace {

std::filesystem::path tmpFile(const char* name) {
  return std::filesystem::temp_directory_path() / (std::string("metroloc-") + std::to_string(::getpid()) + "-" + name);
}

FeatureRecord record(int i) {
  FeatureRecord r{};
  r.kind = static_cast<std::uint8_t>(i % 4);
  r.key[0] = i, r.key[1] = -i, r.key[2] = 7;
  r.n = 10.0 + i;
  for (int k = 0; k < 3; ++k) r.sum[k] = i * 0.5 + k;
  for (int k = 0; k < 6; ++k) r.sum_outer[k] = i * 1.5 - k, r.noise_outer[k] = 1e-4 * (k + 1);
  r.sum_age_s = 0.05 * r.n + i;
  return r;
}

TEST(FeatureFile, RoundTripsFramesAndRecords) {
  const auto path = tmpFile("features.bin");
  {
    FeatureFileWriter w(path);
    for (int f = 0; f < 3; ++f) {
      std::vector<FeatureRecord> recs;
      for (int i = 0; i < f * 5; ++i) recs.push_back(record(i + 100 * f));
      w.write({1000.0 + 0.1 * f, static_cast<std::uint32_t>(f + 2), 0, {12.5 + f, -0.1, 0.02}, {1e-5, -2e-5, 3e-5 * f}},
              recs);
    }
    w.close();
  }
  const auto frames = readFeatureFile(path);
  ASSERT_EQ(frames.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    EXPECT_DOUBLE_EQ(frames[f].header.t_s, 1000.0 + 0.1 * f);
    EXPECT_EQ(frames[f].header.frame_index, static_cast<std::uint32_t>(f + 2));
    EXPECT_DOUBLE_EQ(frames[f].header.deskew_v_imu_m_s[0], 12.5 + f);
    EXPECT_DOUBLE_EQ(frames[f].header.deskew_v_imu_m_s[2], 0.02);
    EXPECT_DOUBLE_EQ(frames[f].header.deskew_gyro_bias_rad_s[1], -2e-5);
    EXPECT_DOUBLE_EQ(frames[f].header.deskew_gyro_bias_rad_s[2], 3e-5 * f);
    ASSERT_EQ(frames[f].records.size(), static_cast<std::size_t>(f * 5));
    for (int i = 0; i < f * 5; ++i) {
      const FeatureRecord a = record(i + 100 * f), &b = frames[f].records[i];
      EXPECT_EQ(b.kind, a.kind);
      EXPECT_EQ(b.key[1], a.key[1]);
      EXPECT_DOUBLE_EQ(b.n, a.n);
      EXPECT_DOUBLE_EQ(b.sum_outer[5], a.sum_outer[5]);
      EXPECT_DOUBLE_EQ(b.noise_outer[2], a.noise_outer[2]);
      EXPECT_DOUBLE_EQ(b.sum_age_s, a.sum_age_s);
    }
  }
  // 8 bytes of magic, then per frame a 64-byte header and 152 bytes per record.
  EXPECT_EQ(std::filesystem::file_size(path), 8u + 3 * 64 + (0 + 5 + 10) * 152);
  std::filesystem::remove(path);
}

TEST(FeatureFile, TruncatedOrForeignFilesAreErrorsNamingTheFile) {
  const auto path = tmpFile("features-bad.bin");
  {
    FeatureFileWriter w(path);
    w.write({1.0, 0, 0, {}, {}}, {record(1), record(2)});
    w.close();
  }
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 10);
  try {
    readFeatureFile(path);
    FAIL() << "a truncated file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  // Cut inside the second frame's header.
  {
    FeatureFileWriter w(path);
    w.write({1.0, 0, 0, {}, {}}, {record(1)});
    w.write({2.0, 1, 0, {}, {}}, {record(2)});
    w.close();
  }
  std::filesystem::resize_file(path, 8 + 64 + 152 + 5);
  try {
    readFeatureFile(path);
    FAIL() << "a file cut inside a header was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(header)"), std::string::npos) << e.what();
  }
  { std::ofstream(path, std::ios::binary) << "NOTAFEATURESFILE"; }
  EXPECT_THROW(readFeatureFile(path), InputError);
  // The older layout, without the de-skew motion and ages: refused, saying what to do.
  {
    std::ofstream o(path, std::ios::binary);
    o.write("MLFEAT1\0", 8);
    o << std::string(16, '\0');
  }
  try {
    readFeatureFile(path);
    FAIL() << "an MLFEAT1 file was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rerun the odometry"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace metroloc
