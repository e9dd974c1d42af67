// metroloc-ingest end to end on small bags written here with the rosbag C++ API: a simulator-like
// recording round-trips exactly, the report flags what is wrong with a stream, and every kind of
// bad input is a one-line error with the documented exit code and no ingest/ folder left.
#include <cmath>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>
#include <rosbag/bag.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>

#include <gtest/gtest.h>

#include "formats/ingest/reader.h"
#include "formats/ingest/stream_check.h"
#include "sim_bag.h"

namespace fs = std::filesystem;
using namespace metroloc;
using namespace metroloc::test;
using nlohmann::json;

// A message that claims to be a PointCloud2 but whose bytes are too short to be one.
struct BrokenCloud {
  std::vector<std::uint8_t> bytes;
};
namespace ros::message_traits {
template <>
struct MD5Sum<BrokenCloud> {
  static const char* value() { return MD5Sum<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const BrokenCloud&) { return value(); }
};
template <>
struct DataType<BrokenCloud> {
  static const char* value() { return DataType<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const BrokenCloud&) { return value(); }
};
template <>
struct Definition<BrokenCloud> {
  static const char* value() { return Definition<sensor_msgs::PointCloud2>::value(); }
  static const char* value(const BrokenCloud&) { return value(); }
};
}  // namespace ros::message_traits
namespace ros::serialization {
template <>
struct Serializer<BrokenCloud> {
  template <typename Stream>
  static void write(Stream& s, const BrokenCloud& m) {
    for (auto b : m.bytes) s.next(b);
  }
  template <typename Stream>
  static void read(Stream&, BrokenCloud&) {}
  static std::uint32_t serializedLength(const BrokenCloud& m) { return static_cast<std::uint32_t>(m.bytes.size()); }
};
}  // namespace ros::serialization

namespace {

json readJson(const fs::path& p) { return json::parse(readText(p)); }

// Every run folder a test made, removed when the test program ends (failed cases keep theirs
// until then, for a look).
std::vector<fs::path>& madeRuns() {
  static std::vector<fs::path> runs;
  return runs;
}
struct RemoveRuns : ::testing::Environment {
  void TearDown() override {
    for (const auto& d : madeRuns()) fs::remove_all(d);
  }
};
[[maybe_unused]] ::testing::Environment* const kRemoveRuns = ::testing::AddGlobalTestEnvironment(new RemoveRuns);

fs::path newRun(const std::string& name) {
  const fs::path run = makeTempDir(name) / "run";
  fs::create_directories(run / "input");
  madeRuns().push_back(run.parent_path());
  return run;
}

// A run with a simulator-like recording; returns what the bag holds.
SimBagTruth simRun(const fs::path& run, const SimBagOptions& o) {
  const SimBagTruth truth = writeSimBag(run / "input" / "recording.bag", o);
  writeText(run / "input" / "rig.yaml", simRigYaml(o));
  return truth;
}

sensor_msgs::PointCloud2 cloud(double stamp_s, int n, std::uint32_t pointStep = 20, bool withTime = true) {
  sensor_msgs::PointCloud2 c;
  c.header.stamp = ros::Time(stamp_s);
  const char* names[] = {"x", "y", "z", "intensity", "time"};
  for (int i = 0; i < (withTime ? 5 : 4); ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.height = 1;
  c.width = n;
  c.point_step = pointStep;
  c.row_step = n * pointStep;
  c.data.assign(c.row_step, 0);
  for (int i = 0; i < n; ++i) {
    const float p[5] = {1.0f + i, 2.0f, 3.0f, 50.0f, 0.001f * i};
    std::memcpy(&c.data[i * pointStep], p, std::min<std::uint32_t>(20, pointStep));
  }
  return c;
}

sensor_msgs::Imu imu(double stamp_s, double az = 9.81, double gx = 0.0) {
  sensor_msgs::Imu m;
  m.header.stamp = ros::Time(stamp_s);
  m.linear_acceleration.z = az;
  m.angular_velocity.x = gx;
  return m;
}

// A bag of LiDAR frames at 10 Hz and IMU at 200 Hz from t0 for `seconds`, with `edit` applied.
void writeBag(const fs::path& path, double seconds, const std::function<void(rosbag::Bag&)>& extra = {},
              bool lidar = true, bool withImu = true) {
  rosbag::Bag bag(path.string(), rosbag::bagmode::Write);
  for (int i = 0; withImu && i < seconds * 200; ++i) bag.write("/imu/data", ros::Time(100.0 + i * 0.005 + 0.001), imu(100.0 + i * 0.005));
  for (int i = 0; lidar && i < seconds * 10; ++i) bag.write("/lidar/points", ros::Time(100.0 + i * 0.1 + 0.002), cloud(100.0 + i * 0.1, 10));
  if (extra) extra(bag);
  bag.close();
}

std::string minimalRig() {
  SimBagOptions o;
  o.camera = o.gnss = o.wheel = false;
  return simRigYaml(o);
}

// The stage failed with `code`, one line on stderr that contains `what`, and left nothing.
void expectFailure(const fs::path& run, int code, const std::string& what) {
  const StageResult r = runIngest(run);
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.rfind("metroloc-ingest: error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << "expected: " << what << "\n     got: " << r.err;
  EXPECT_FALSE(fs::exists(run / "ingest")) << "partial output left";
  EXPECT_FALSE(fs::exists(run / "ingest.tmp")) << "temporary output left";
}

}  // namespace

TEST(IngestStage, SimulatedRecordingRoundTripsExactly) {
  for (unsigned seed : {11u, 12u, 13u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    SimBagOptions o;
    o.seed = seed;
    o.duration_s = 1.0 + 0.5 * (seed - 11);
    o.t0_s = 1000.0 + 1000.0 * seed;
    const fs::path run = newRun("ingest-sim");
    const SimBagTruth truth = simRun(run, o);
    const StageResult r = runIngest(run);
    ASSERT_EQ(r.code, 0) << r.err;

    const IngestReader in(run / "ingest");
    ASSERT_EQ(in.imu().size(), truth.imu.size());
    for (std::size_t i = 0; i < truth.imu.size(); ++i) {
      ASSERT_EQ(in.imu()[i].t_s, truth.imu[i].t_s) << i;
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(in.imu()[i].gyro_rad_s[k], truth.imu[i].gyro[k]);
        ASSERT_EQ(in.imu()[i].accel_m_s2[k], truth.imu[i].accel[k]);
      }
      ASSERT_EQ(in.imu()[i].flags, 0u);
    }
    ASSERT_EQ(in.lidarFrames().size(), truth.frames.size());
    for (std::size_t f = 0; f < truth.frames.size(); ++f) {
      const auto& e = in.lidarFrames()[f];
      EXPECT_EQ(e.t_start_s, truth.frames[f].t_s);
      EXPECT_EQ(e.t_bag_s, truth.frames[f].t_bag_s);
      EXPECT_EQ(e.dropped_count, 0u);
      EXPECT_FLOAT_EQ(e.sweep_s, 0.1f);
      const auto pts = in.lidarPoints(f);
      ASSERT_EQ(pts.size(), truth.frames[f].points.size());
      for (std::size_t k = 0; k < pts.size(); ++k) {
        const auto& p = truth.frames[f].points[k];
        ASSERT_EQ(pts[k].x_m, p.x);
        ASSERT_EQ(pts[k].y_m, p.y);
        ASSERT_EQ(pts[k].z_m, p.z);
        ASSERT_EQ(pts[k].intensity, p.intensity);
        ASSERT_EQ(pts[k].t_s, p.t);
      }
      EXPECT_EQ(e.t_point_min_s, pts[0].t_s);
      EXPECT_EQ(e.t_point_max_s, pts[pts.size() - 1].t_s);
    }
    ASSERT_EQ(in.cameraImages().size(), truth.images.size());
    for (std::size_t i = 0; i < truth.images.size(); ++i) {
      EXPECT_EQ(in.cameraImages()[i].t_s, truth.images[i].t_s);
      EXPECT_EQ(in.cameraImages()[i].encoding, ImageEncoding::kJpeg);
      EXPECT_EQ(in.cameraImages()[i].width, static_cast<std::uint32_t>(o.image_width));
      EXPECT_EQ(in.cameraImages()[i].height, static_cast<std::uint32_t>(o.image_height));
      const auto b = in.cameraImageBytes(i);
      ASSERT_EQ(std::vector<std::uint8_t>(b.begin(), b.end()), truth.images[i].bytes);
    }
    ASSERT_EQ(in.gnss().size(), truth.fixes.size());
    for (std::size_t i = 0; i < truth.fixes.size(); ++i) {
      const auto& g = in.gnss()[i];
      EXPECT_EQ(g.t_s, truth.fixes[i].t_s);
      EXPECT_EQ(g.lat_deg, truth.fixes[i].lat);
      EXPECT_EQ(g.lon_deg, truth.fixes[i].lon);
      EXPECT_EQ(g.h_m, truth.fixes[i].h);
      EXPECT_EQ(g.covariance_enu_m2[8], truth.fixes[i].cov[8]);
      EXPECT_EQ(g.status, 2);
      EXPECT_EQ(g.covariance_type, 2u);
    }
    ASSERT_EQ(in.wheel().size(), truth.wheel.size());
    for (std::size_t i = 0; i < truth.wheel.size(); ++i) {
      EXPECT_EQ(in.wheel()[i].t_s, truth.wheel[i].t_s);
      EXPECT_EQ(in.wheel()[i].speed_m_s, truth.wheel[i].speed);
    }

    // Counts in the manifest, streams.json and report.json agree with the bag.
    const json m = readJson(run / "ingest" / "manifest.json");
    EXPECT_EQ(m["counts"]["imu_samples"].get<double>(), truth.imu.size());
    EXPECT_EQ(m["counts"]["lidar_frames"].get<double>(), truth.frames.size());
    EXPECT_EQ(m["counts"]["camera_images"].get<double>(), truth.images.size());
    EXPECT_EQ(m["counts"]["gnss_fixes"].get<double>(), truth.fixes.size());
    EXPECT_EQ(m["counts"]["wheel_speeds"].get<double>(), truth.wheel.size());
    std::set<std::string> inputs;
    for (const auto& i : m["inputs"]) inputs.insert(i["path"].get<std::string>());
    EXPECT_EQ(inputs, (std::set<std::string>{"input/recording.bag", "input/rig.yaml"}));
    const json s = readJson(run / "ingest" / "streams.json");
    EXPECT_EQ(s["streams"]["imu"]["count"], truth.imu.size());
    EXPECT_EQ(s["streams"]["lidar"]["points"]["count"], truth.frames.size() * o.points_per_frame);
    EXPECT_EQ(s["t_first_s"].get<double>(), o.t0_s);
    const json rep = readJson(run / "ingest" / "report.json");
    EXPECT_EQ(rep["flags"], json::array()) << rep["warnings"];
    EXPECT_NEAR(rep["sensors"]["imu"]["rate_hz"].get<double>(), 200.0, 1e-6);
    EXPECT_NEAR(rep["sensors"]["lidar"]["bag_minus_stamp_s"]["mean"].get<double>(), o.bag_delay_s, 1e-6);
    EXPECT_EQ(rep["sensors"]["camera"]["encodings"]["jpeg"], truth.images.size());
    EXPECT_EQ(rep["sensors"]["gnss"]["status"]["gbas"], truth.fixes.size());
    // The normalised rig is beside the data.
    EXPECT_NE(readText(run / "ingest" / "rig.yaml").find("time_encoding: relative_s"), std::string::npos);
    fs::remove_all(run.parent_path());
  }
}

TEST(IngestStage, RawImagesOfEachEncodingAreKeptAsRecorded) {
  const std::map<std::string, ImageEncoding> encodings = {
      {"mono8", ImageEncoding::kMono8}, {"bgr8", ImageEncoding::kBgr8}, {"rgb8", ImageEncoding::kRgb8}};
  for (const auto& [name, encoding] : encodings) {
    SCOPED_TRACE(name);
    SimBagOptions o;
    o.raw_image_encoding = name;
    o.gnss = o.wheel = false;
    o.duration_s = 0.3;
    const fs::path run = newRun("ingest-raw");
    const SimBagTruth truth = simRun(run, o);
    const StageResult r = runIngest(run);
    ASSERT_EQ(r.code, 0) << r.err;
    const IngestReader in(run / "ingest");
    ASSERT_EQ(in.cameraImages().size(), truth.images.size());
    const int channels = name == "mono8" ? 1 : 3;
    for (std::size_t i = 0; i < truth.images.size(); ++i) {
      const auto& e = in.cameraImages()[i];
      EXPECT_EQ(e.encoding, encoding);
      EXPECT_EQ(e.width, 64u);
      EXPECT_EQ(e.height, 48u);
      EXPECT_EQ(e.step, 64u * channels + 4);
      const auto b = in.cameraImageBytes(i);
      ASSERT_EQ(std::vector<std::uint8_t>(b.begin(), b.end()), truth.images[i].bytes);
    }
    EXPECT_EQ(readJson(run / "ingest" / "report.json")["sensors"]["camera"]["encodings"]["raw"], truth.images.size());
    fs::remove_all(run.parent_path());
  }
}

TEST(IngestStage, BagTimeBaseAndCameraTimeOffset) {
  SimBagOptions o;
  o.stamp_source = "bag";
  o.bag_delay_s = 0.0123;
  o.camera_time_offset_s = -0.004;
  o.duration_s = 0.5;
  const fs::path run = newRun("ingest-bagtime");
  const SimBagTruth truth = simRun(run, o);
  ASSERT_EQ(runIngest(run).code, 0);
  const IngestReader in(run / "ingest");
  for (std::size_t i = 0; i < truth.imu.size(); ++i)
    EXPECT_NEAR(in.imu()[i].t_s, truth.imu[i].t_s + o.bag_delay_s, 1e-9);
  for (std::size_t i = 0; i < truth.images.size(); ++i)
    EXPECT_NEAR(in.cameraImages()[i].t_s, truth.images[i].t_s + o.bag_delay_s + o.camera_time_offset_s, 1e-9);
  // Point times stay relative to the frame start whatever the time base.
  EXPECT_EQ(in.lidarPoints(0)[0].t_s, truth.frames[0].points[0].t);
  EXPECT_EQ(readJson(run / "ingest" / "streams.json")["time_base"], "bag");
  fs::remove_all(run.parent_path());
}

TEST(IngestStage, TwoRunsOnTheSameRecordingWriteTheSameBytes) {
  SimBagOptions o;
  o.seed = 5;
  const fs::path a = newRun("ingest-det-a"), b = newRun("ingest-det-b");
  simRun(a, o);
  fs::copy_file(a / "input" / "recording.bag", b / "input" / "recording.bag");
  fs::copy_file(a / "input" / "rig.yaml", b / "input" / "rig.yaml");
  ASSERT_EQ(runIngest(a).code, 0);
  ASSERT_EQ(runIngest(b).code, 0);
  auto digests = [](const fs::path& run) {
    std::map<std::string, std::string> d;
    const json manifest = readJson(run / "ingest" / "manifest.json");
    for (const auto& f : manifest["outputs"]) d[f["path"].get<std::string>()] = f["sha256"].get<std::string>();
    return d;
  };
  const auto da = digests(a);
  EXPECT_EQ(da, digests(b));
  for (const char* f : {"imu.bin", "lidar.bin", "lidar_index.bin", "camera.bin", "camera_index.bin", "gnss.bin", "wheel.bin",
                        "report.json", "streams.json", "rig.yaml"})
    EXPECT_EQ(da.count(f), 1u) << f;
  fs::remove_all(a.parent_path());
  fs::remove_all(b.parent_path());
}

// NaN points, a gap, a duplicate stamp and IMU saturation, each flagged with its numbers.
TEST(IngestStage, ReportFlagsNanPointsAGapADuplicateAndSaturation) {
  const fs::path run = newRun("ingest-flags");
  const int nanPerFrame = 7;
  {
    rosbag::Bag bag((run / "input" / "recording.bag").string(), rosbag::bagmode::Write);
    for (int i = 0; i < 400; ++i) {
      if (i >= 100 && i < 110) continue;  // a 55 ms gap: 11 periods of 5 ms
      double az = 9.81, gx = 0.0;
      if (i == 200) az = -60.0;             // beyond 49 m/s2
      if (i == 300) gx = 7.5, az = 49.0;    // beyond 6.98 rad/s, and accel exactly at its limit
      const double t = 100.0 + i * 0.005;
      bag.write("/imu/data", ros::Time(t + 0.001), imu(t, az, gx));
      if (i == 250) bag.write("/imu/data", ros::Time(t + 0.002), imu(t));  // the same stamp again
    }
    for (int f = 0; f < 20; ++f) {
      sensor_msgs::PointCloud2 c = cloud(100.0 + f * 0.1, 30);
      for (int k = 0; k < nanPerFrame; ++k) {
        const float nan = std::nanf("");
        std::memcpy(&c.data[(3 * k + 1) * 20 + 4 * (k % 3)], &nan, 4);  // x, y or z NaN
      }
      bag.write("/lidar/points", ros::Time(100.0 + f * 0.1 + 0.002), c);
    }
  }
  writeText(run / "input" / "rig.yaml",
            std::regex_replace(minimalRig(), std::regex("  rate_hz: 200\n"),
                               "  rate_hz: 200\n  saturation: {accel_m_s2: 49.0, gyro_rad_s: 6.98}\n"));
  const StageResult r = runIngest(run);
  ASSERT_EQ(r.code, 0) << r.err;
  const json rep = readJson(run / "ingest" / "report.json");
  const auto flags = rep["flags"].get<std::set<std::string>>();
  for (const char* f : {"lidar.nan_points", "imu.gaps", "imu.duplicates", "imu.saturation"}) EXPECT_EQ(flags.count(f), 1u) << f;
  EXPECT_EQ(flags.size(), 4u) << rep["flags"];
  const json& lidar = rep["sensors"]["lidar"];
  EXPECT_EQ(lidar["points"]["nan"], 20 * nanPerFrame);
  EXPECT_EQ(lidar["points"]["total"], 20 * 30);
  EXPECT_EQ(lidar["points"]["kept"], 20 * (30 - nanPerFrame));
  const json& imu = rep["sensors"]["imu"];
  EXPECT_EQ(imu["messages"], 391);
  EXPECT_EQ(imu["kept"], 390);
  EXPECT_EQ(imu["gaps"]["count"], 1);
  EXPECT_NEAR(imu["gaps"]["events"][0]["t_s"].get<double>(), 100.0 + 99 * 0.005, 1e-9);
  EXPECT_NEAR(imu["gaps"]["events"][0]["dt_s"].get<double>(), 0.055, 1e-9);
  EXPECT_EQ(imu["duplicates"]["count"], 1);
  EXPECT_NEAR(imu["duplicates"]["events"][0]["t_s"].get<double>(), 100.0 + 250 * 0.005, 1e-9);
  EXPECT_EQ(imu["saturation"]["samples"], 2);
  EXPECT_EQ(imu["saturation"]["accel_axes"], 2);
  EXPECT_EQ(imu["saturation"]["gyro_axes"], 1);
  EXPECT_EQ(imu["saturation"]["events"][0]["axes"], json::array({"accel_z"}));
  EXPECT_EQ(imu["saturation"]["events"][1]["axes"], json::array({"gyro_x", "accel_z"}));
  // The flags are in imu.bin too, on exactly those samples; the duplicate is not stored.
  const IngestReader in(run / "ingest");
  ASSERT_EQ(in.imu().size(), 390u);
  std::vector<std::pair<double, std::uint32_t>> flagged;
  for (const auto& s : in.imu())
    if (s.flags) flagged.emplace_back(s.t_s, s.flags);
  ASSERT_EQ(flagged.size(), 2u);
  EXPECT_NEAR(flagged[0].first, 101.0, 1e-9);
  EXPECT_EQ(flagged[0].second, kImuAccelSaturatedZ);
  EXPECT_NEAR(flagged[1].first, 101.5, 1e-9);
  EXPECT_EQ(flagged[1].second, kImuGyroSaturatedX | kImuAccelSaturatedZ);
  const json m = readJson(run / "ingest" / "manifest.json");
  EXPECT_EQ(m["warnings"].size(), rep["warnings"].size());
  fs::remove_all(run.parent_path());
}

TEST(IngestStage, MissingRequiredTopicIsExit3NamingIt) {
  const fs::path run = newRun("ingest-missing");
  writeBag(run / "input" / "recording.bag", 1.0, {}, true, false);
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "recording.bag: topic '/imu/data' (rig imu.topic) is not in the recording; it has: /lidar/points (sensor_msgs/PointCloud2)");
}

TEST(IngestStage, MissingTopicOfAnOptionalSensorTheRigHasIsExit3) {
  const fs::path run = newRun("ingest-missing-cam");
  writeBag(run / "input" / "recording.bag", 1.0);
  SimBagOptions o;
  o.gnss = o.wheel = false;
  writeText(run / "input" / "rig.yaml", simRigYaml(o));
  expectFailure(run, 3, "topic '/camera/image/compressed' (rig camera.topic) is not in the recording");
}

TEST(IngestStage, WrongMessageTypeOnATopicIsExit3) {
  const fs::path run = newRun("ingest-type");
  rosbag::Bag bag((run / "input" / "recording.bag").string(), rosbag::bagmode::Write);
  for (int i = 0; i < 10; ++i) bag.write("/imu/data", ros::Time(100.0 + 0.005 * i), imu(100.0 + 0.005 * i));
  std_msgs::String s;
  s.data = "not a cloud";
  bag.write("/lidar/points", ros::Time(100.0), s);
  bag.close();
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "topic '/lidar/points' (rig lidar.topic) carries std_msgs/String, expected sensor_msgs/PointCloud2");
}

TEST(IngestStage, CloudWithoutTheTimeFieldIsExit3NamingTheField) {
  const fs::path run = newRun("ingest-field");
  writeBag(run / "input" / "recording.bag", 0.5, [](rosbag::Bag& bag) {
    bag.write("/lidar/points", ros::Time(100.6), cloud(100.55, 10, 16, false));
  });
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "recording.bag: /lidar/points: message 5 (bag time 100.600000000 s): PointCloud2 has no field 'time' (rig lidar.fields.time)");
}

TEST(IngestStage, PointStepTooSmallIsExit3) {
  const fs::path run = newRun("ingest-step");
  writeBag(run / "input" / "recording.bag", 0.5, [](rosbag::Bag& bag) {
    bag.write("/lidar/points", ros::Time(100.6), cloud(100.55, 10, 18));
  });
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "PointCloud2 field 'time' (FLOAT32 at offset 16) does not fit in point_step 18");
}

TEST(IngestStage, UndecodableMessageIsExit3) {
  const fs::path run = newRun("ingest-undecodable");
  writeBag(run / "input" / "recording.bag", 0.5, [](rosbag::Bag& bag) {
    bag.write("/lidar/points", ros::Time(100.6), BrokenCloud{{1, 2, 3, 4, 5, 6, 7}});
  });
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "/lidar/points: message 5 (bag time 100.600000000 s): cannot decode sensor_msgs/PointCloud2: Buffer Overrun");
}

TEST(IngestStage, StampJumpingBackBeyondTheLimitIsExit3) {
  const fs::path run = newRun("ingest-backward");
  writeBag(run / "input" / "recording.bag", 0.5, [](rosbag::Bag& bag) {
    bag.write("/lidar/points", ros::Time(100.6), cloud(100.25, 10));  // 0.15 s before the last frame
  });
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "/lidar/points: message 5 (bag time 100.600000000 s): header stamp goes back by 0.150000000 s");
  // Within the limit it is dropped and reported instead.
  ASSERT_EQ(runIngest(run, "--set ingest.max_backward_jump_s=0.2").code, 0);
  EXPECT_EQ(readJson(run / "ingest" / "report.json")["sensors"]["lidar"]["out_of_order"]["count"], 1);
}

TEST(IngestStage, TruncatedRealBagIsExit3NamingTheByte) {
  const fs::path real = fs::path(METROLOC_REAL_DATA_DIR) / "velodyne_pointcloud.bag";
  ASSERT_TRUE(fs::exists(real)) << real << " is missing: the shared data must be beside the repository";
  const fs::path run = newRun("ingest-truncated");
  const fs::path bag = run / "input" / "recording.bag";
  fs::copy_file(real, bag);
  const auto cut = fs::file_size(bag) / 2;
  fs::resize_file(bag, cut);
  fs::copy_file(fs::path(METROLOC_SOURCE_DIR) / "config" / "rigs" / "velodyne_pointcloud.yaml", run / "input" / "rig.yaml");
  expectFailure(run, 3, "recording.bag: truncated at byte " + std::to_string(cut));
}

TEST(IngestStage, BadRigYamlIsExit2NamingTheKey) {
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"  sweep_s: 0.1\n", "  sweep_s: 0.1\n  sweeps: 2\n", "rig.yaml:10: lidar.sweeps: unknown key"},
      {"  rate_hz: 200\n", "  rate_hz: fast\n", "rig.yaml:15: imu.rate_hz: expected a number, got 'fast'"},
      {"  topic: /imu/data\n", "", "rig.yaml:11: imu.topic: missing (required)"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.expected);
    const fs::path run = newRun("ingest-rig");
    writeBag(run / "input" / "recording.bag", 0.5);
    writeText(run / "input" / "rig.yaml", std::regex_replace(minimalRig(), std::regex(c.from), c.to));
    expectFailure(run, 2, "input/rig.yaml:" + c.expected.substr(9));
  }
}

TEST(IngestStage, MissingBagOrRigIsExit3) {
  const fs::path run = newRun("ingest-nobag");
  writeText(run / "input" / "rig.yaml", minimalRig());
  expectFailure(run, 3, "input: no *.bag file");
  fs::remove(run / "input" / "rig.yaml");
  writeBag(run / "input" / "recording.bag", 0.5);
  expectFailure(run, 3, "rig.yaml: cannot read the rig description");
}

TEST(IngestStage, ARunSplitOverSeveralBagsIsReadInOrder) {
  const fs::path run = newRun("ingest-split");
  for (int part = 0; part < 3; ++part) {
    rosbag::Bag bag((run / "input" / ("recording_" + std::to_string(part) + ".bag")).string(), rosbag::bagmode::Write);
    for (int i = 0; i < 100; ++i) {
      const double t = 100.0 + part * 0.5 + i * 0.005;
      bag.write("/imu/data", ros::Time(t), imu(t));
    }
    for (int f = 0; f < 5; ++f) bag.write("/lidar/points", ros::Time(100.0 + part * 0.5 + f * 0.1), cloud(100.0 + part * 0.5 + f * 0.1, 4));
  }
  writeText(run / "input" / "rig.yaml", minimalRig());
  const StageResult r = runIngest(run);
  ASSERT_EQ(r.code, 0) << r.err;
  const IngestReader in(run / "ingest");
  EXPECT_EQ(in.imu().size(), 300u);
  EXPECT_EQ(in.lidarFrames().size(), 15u);
  const json rep = readJson(run / "ingest" / "report.json");
  EXPECT_EQ(rep["bags"].size(), 3u);
  EXPECT_EQ(rep["flags"], json::array());
  fs::remove_all(run.parent_path());
}
