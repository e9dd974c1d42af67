#include "stagekit/manifest.h"

#include <fstream>
#include <regex>

#include <gtest/gtest.h>

#include "stagekit/digest.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace {

TEST(Digest, KnownVectors) {
  // FIPS 180-2 test vectors.
  EXPECT_EQ(metroloc::sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(metroloc::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Digest, FileMatchesText) {
  const fs::path f = fs::temp_directory_path() / ("metroloc-digest-" + std::to_string(::getpid()));
  std::string big(3 << 20, 'q');  // over the 1 MiB read buffer
  std::ofstream(f, std::ios::binary) << big;
  EXPECT_EQ(metroloc::sha256File(f), metroloc::sha256Hex(big));
  fs::remove(f);
  EXPECT_THROW(metroloc::sha256File(f), metroloc::InputError);
}

TEST(Manifest, RecordsInputsOutputsAndResources) {
  const fs::path run = fs::temp_directory_path() / ("metroloc-manifest-" + std::to_string(::getpid()));
  fs::remove_all(run);
  fs::create_directories(run / "input");
  fs::create_directories(run / "export.tmp" / "tiles");
  std::ofstream(run / "input" / "recording.bag") << "abc";
  std::ofstream(run / "export.tmp" / "tiles" / "t0.las") << "abc";

  metroloc::Manifest m("export", "metroloc-export");
  m.setConfig({{"voxel_leaf_m", 0.02}}, "voxel_leaf_m: 0.02\n");
  m.addInput(run, run / "input");
  m.setCount("points", 42);
  m.addWarning("something to look at");
  const auto j = m.finish(run / "export.tmp");

  EXPECT_EQ(j["stage"], "export");
  EXPECT_EQ(j["inputs"].size(), 1u);
  EXPECT_EQ(j["inputs"][0]["path"], "input/recording.bag");
  EXPECT_EQ(j["inputs"][0]["sha256"], metroloc::sha256Hex("abc"));
  EXPECT_EQ(j["outputs"][0]["path"], "tiles/t0.las");
  EXPECT_EQ(j["outputs"][0]["bytes"], 3);
  EXPECT_EQ(j["config_sha256"], metroloc::sha256Hex("voxel_leaf_m: 0.02\n"));
  EXPECT_EQ(j["counts"]["points"], 42);
  EXPECT_EQ(j["warnings"][0], "something to look at");
  EXPECT_GT(j["peak_rss_bytes"].get<double>(), 0);
  EXPECT_GE(j["wall_s"].get<double>(), 0);
  EXPECT_TRUE(std::regex_match(j["started_utc"].get<std::string>(),
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")));
  EXPECT_THROW(m.addInput(run, run / "missing.bag"), metroloc::InputError);
  fs::remove_all(run);
}

}  // namespace
