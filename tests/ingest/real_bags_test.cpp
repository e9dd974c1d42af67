// metroloc-ingest on the five real driver layouts of one Ouster OS-1-128 capture
// (../shared/data/real/ouster-os1-128, README.md there), each with its rig in config/rigs/:
// counts, stamps, first points, point counts after dropping NaN, per-point times and IMU values
// against expected.json, and the same returns from every layout.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "formats/ingest/reader.h"
#include "sim_bag.h"

namespace fs = std::filesystem;
using namespace metroloc;
using namespace metroloc::test;
using nlohmann::json;

namespace {

const fs::path kData = METROLOC_REAL_DATA_DIR;
const char* kLayouts[] = {"ouster_ros", "velodyne_pointcloud", "hesai_lidar", "hesai_ros_driver", "livox_ros_driver2"};
constexpr double kStandardGravity = 9.80665;

// Each layout ingested once for the whole suite.
class RealBags : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Not a skip: CI has shared/ beside the repository, so its absence is a failure.
    ASSERT_TRUE(fs::is_regular_file(kData / "expected.json")) << kData << " is missing";
    expected_ = json::parse(readText(kData / "expected.json"));
    root_ = makeTempDir("real-bags");
    for (const char* name : kLayouts) {
      const fs::path run = root_ / name;
      fs::create_directories(run / "input");
      fs::create_symlink(kData / (std::string(name) + ".bag"), run / "input" / "recording.bag");
      fs::copy_file(fs::path(METROLOC_SOURCE_DIR) / "config" / "rigs" / (std::string(name) + ".yaml"), run / "input" / "rig.yaml");
      const StageResult r = runIngest(run);
      ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static IngestReader reader(const std::string& name) { return IngestReader(root_ / name / "ingest"); }
  static json report(const std::string& name) { return json::parse(readText(root_ / name / "ingest" / "report.json")); }

  static json expected_;
  static fs::path root_;
};
json RealBags::expected_;
fs::path RealBags::root_;

double stampOf(const json& secNsec) { return secNsec[0].get<double>() + secNsec[1].get<double>() * 1e-9; }

}  // namespace

TEST_F(RealBags, CountsAndStampsMatchExpected) {
  for (const char* name : kLayouts) {
    SCOPED_TRACE(name);
    const json& bag = expected_["bags"][name];
    const IngestReader in = reader(name);
    ASSERT_EQ(in.lidarFrames().size(), bag["cloud_msgs"].get<std::size_t>());
    ASSERT_EQ(in.imu().size(), bag["imu_msgs"].get<std::size_t>());
    for (std::size_t f = 0; f < in.lidarFrames().size(); ++f) {
      const auto& e = in.lidarFrames()[f];
      EXPECT_NEAR(e.t_start_s, stampOf(bag["cloud_stamps"][f]), 1e-9);
      EXPECT_NEAR(e.t_bag_s, expected_["scans"][f]["host_ns_last_packet"].get<double>() * 1e-9, 1e-6);
      // Every valid return kept, every NaN pixel (ouster-ros only) dropped.
      EXPECT_EQ(e.point_count, expected_["scans"][f]["valid_returns"].get<std::uint32_t>());
      EXPECT_EQ(e.point_count + e.dropped_count, bag["points_per_cloud"][f].get<std::uint32_t>());
    }
    const json rep = report(name);
    EXPECT_EQ(rep["sensors"]["lidar"]["points"]["nan"], std::string(name) == "ouster_ros" ? 131072 * 3 - (107647 + 107357 + 107532) : 0);
    for (const char* sensor : {"lidar", "imu"})
      for (const char* kind : {"gaps", "duplicates", "out_of_order", "clock_jumps"}) EXPECT_EQ(rep["sensors"][sensor][kind]["count"], 0);
    // The header clock is the sensor's (about 992 s), the bag's the host's: reported, not hidden.
    EXPECT_GT(rep["sensors"]["imu"]["bag_minus_stamp_s"]["mean"].get<double>(), 1.6e9);
  }
}

// The first stored point of each frame is the first return of the unorganized layouts.
TEST_F(RealBags, FirstPointsAndTheirTimesMatchExpected) {
  for (const char* name : kLayouts) {
    SCOPED_TRACE(name);
    const IngestReader in = reader(name);
    for (std::size_t f = 0; f < 3; ++f) {
      const json& scan = expected_["scans"][f];
      const double start = in.lidarFrames()[f].t_start_s;
      // The first and last columns' times bound the frame's point times.
      EXPECT_NEAR(in.lidarFrames()[f].t_point_max_s, scan["last_col_ts_ns"].get<double>() * 1e-9 - start, 2e-8);
      EXPECT_NEAR(in.lidarFrames()[f].t_point_min_s, scan["stamp_ns"].get<double>() * 1e-9 - start, 2e-9);
      if (std::string(name) == "ouster_ros") continue;  // organized and destaggered: its points are compared below
      const json& p = scan["first_unorganized_point"];
      const LidarPoint& q = in.lidarPoints(f)[0];
      EXPECT_EQ(q.x_m, p["xyz"][0].get<float>());
      EXPECT_EQ(q.y_m, p["xyz"][1].get<float>());
      EXPECT_EQ(q.z_m, p["xyz"][2].get<float>());
      EXPECT_EQ(q.intensity, p["refl"].get<float>());
      // Point time relative to the frame start (the header stamp, truncated to us by hesai_lidar).
      EXPECT_NEAR(q.t_s, p["ts"].get<double>() * 1e-9 - start, 2e-9);
    }
  }
}

TEST_F(RealBags, ImuValuesAndStampsMatchExpectedInSiUnits) {
  for (const char* name : kLayouts) {
    SCOPED_TRACE(name);
    const IngestReader in = reader(name);
    for (std::size_t i = 0; i < in.imu().size(); ++i) {
      const json& e = expected_["imu"][i];
      const ImuSample& s = in.imu()[i];
      EXPECT_NEAR(s.t_s, e["accel_ts"].get<double>() * 1e-9, 1e-9);
      for (int k = 0; k < 3; ++k) {
        // ouster-ros converts in float32; the others hold the raw values in double.
        EXPECT_NEAR(s.accel_m_s2[k], e["accel_g"][k].get<double>() * kStandardGravity, 2e-6);
        EXPECT_NEAR(s.gyro_rad_s[k], e["gyro_dps"][k].get<double>() * M_PI / 180.0, 2e-7);
      }
      EXPECT_EQ(s.flags, 0u);
    }
  }
}

// Every layout yields the same returns: identical points in the same order for the four
// unorganized ones, the same set (with reflectivity as intensity) from organized ouster-ros.
TEST_F(RealBags, EveryLayoutYieldsTheSameReturns) {
  const IngestReader ref = reader("velodyne_pointcloud");
  using Key = std::tuple<float, float, float, float>;  // x, y, z, intensity
  for (const char* name : kLayouts) {
    SCOPED_TRACE(name);
    const IngestReader in = reader(name);
    for (std::size_t f = 0; f < 3; ++f) {
      const auto a = ref.lidarPoints(f), b = in.lidarPoints(f);
      ASSERT_EQ(a.size(), b.size());
      std::vector<std::pair<Key, float>> ka, kb;  // with the point's time
      for (const auto& p : a) ka.push_back({{p.x_m, p.y_m, p.z_m, p.intensity}, p.t_s});
      for (const auto& p : b) kb.push_back({{p.x_m, p.y_m, p.z_m, p.intensity}, p.t_s});
      if (std::string(name) == "ouster_ros") {  // another order: match the points first
        std::sort(ka.begin(), ka.end());
        std::sort(kb.begin(), kb.end());
      }
      // The same points; their times agree to float precision, relative to each layout's own frame start.
      const double shift = in.lidarFrames()[f].t_start_s - ref.lidarFrames()[f].t_start_s;
      std::size_t differentPoints = 0;
      double worstTime = 0.0;
      for (std::size_t k = 0; k < ka.size(); ++k) {
        differentPoints += ka[k].first != kb[k].first;
        worstTime = std::max(worstTime, std::abs((kb[k].second + shift) - ka[k].second));
      }
      EXPECT_EQ(differentPoints, 0u);
      EXPECT_LT(worstTime, 1e-8);
    }
  }
}
