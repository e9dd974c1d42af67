#pragma once
// Turns a recording's decoded messages into the compact on-disk form: checks each sensor's stamps
// (stream_check.h), keeps each stream strictly increasing in one time base, flags IMU saturation,
// counts dropped LiDAR points, and at the end writes streams.json (what the files hold),
// report.json (what was found) and rig.yaml (the normalised rig) beside the binary files.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/ingest/ingest_config.h"
#include "formats/ingest/stream_check.h"
#include "formats/ingest/writer.h"
#include "formats/rig.h"
#include "formats/ros/bag_reader.h"
#include "formats/ros/messages.h"

namespace metroloc {

class Ingester : public MessageSink {
 public:
  Ingester(const std::filesystem::path& outDir, const Rig& rig, const IngestConfig& config);
  ~Ingester() override;

  void onImu(const ImuMessage& m) override;
  void onLidar(const LidarMessage& m) override;
  void onImage(const ImageMessage& m) override;
  void onGnss(const GnssMessage& m) override;
  void onWheel(const WheelMessage& m) override;

  // Closes the binary files and writes streams.json, report.json and rig.yaml. `bags` are listed
  // in the report with paths relative to `runDir`. Throws InputError if the LiDAR or IMU stream
  // kept no message. Returns the report.
  nlohmann::ordered_json finish(const std::vector<BagFileInfo>& bags, const std::filesystem::path& runDir);

  // What the report flags, one line each (after finish()).
  const std::vector<std::string>& warnings() const { return warnings_; }
  const IngestWriter& writer() const { return writer_; }

 private:
  struct LidarTotals {
    std::uint64_t total = 0, nan = 0, zero = 0, below_min_range = 0, bad_time = 0, emptyFrames = 0;
    std::uint64_t minPerFrame = 0, maxPerFrame = 0;
    double tMin_s = 0.0, tMax_s = 0.0;
    bool anyPoint = false;
  };
  struct ImuTotals {
    std::uint64_t saturatedSamples = 0, nonfinite = 0;
    std::uint64_t gyroAxes = 0, accelAxes = 0;
    nlohmann::ordered_json events = nlohmann::ordered_json::array();
  };
  struct CameraTotals {
    std::uint64_t jpeg = 0, png = 0, raw = 0, sizeMismatch = 0;
  };
  struct GnssTotals {
    std::uint64_t noFix = 0, fix = 0, sbas = 0, gbas = 0, nonfinite = 0;
  };
  struct WheelTotals {
    std::uint64_t nonfinite = 0;
    double min_m_s = 0.0, max_m_s = 0.0;
  };
  void warnAbout(const std::string& sensor, const StreamCheck& c);

  std::filesystem::path out_;
  Rig rig_;
  IngestConfig config_;
  IngestWriter writer_;
  StreamCheck lidarCheck_, imuCheck_;
  std::unique_ptr<StreamCheck> cameraCheck_, gnssCheck_, wheelCheck_;
  LidarTotals lidar_;
  ImuTotals imu_;
  CameraTotals camera_;
  GnssTotals gnss_;
  WheelTotals wheel_;
  std::vector<std::string> warnings_, flags_;
};

}  // namespace metroloc
