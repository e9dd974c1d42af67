// metroloc-ingest: reads the recording (RUN/input/*.bag, RUN/input/rig.yaml) message by message
// into the compact form later stages read by time (formats/README.md), and reports what it found
// in each sensor's stream (RUN/ingest/report.json).
#include <algorithm>

#include "formats/ingest/ingester.h"
#include "formats/rig.h"
#include "formats/ros/bag_reader.h"
#include "stagekit/errors.h"
#include "stagekit/stage.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

IngestConfig ingestConfig(const Config& c) {
  IngestConfig k;
  k.max_backward_jump_s = c.getDouble("max_backward_jump_s");
  k.gap_factor = c.getDouble("gap_factor");
  k.clock_jump_s = c.getDouble("clock_jump_s");
  k.rate_tolerance = c.getDouble("rate_tolerance");
  k.stamp_offset_warn_s = c.getDouble("stamp_offset_warn_s");
  k.point_time_tolerance_s = c.getDouble("point_time_tolerance_s");
  k.max_listed_events = c.getInt("max_listed_events");
  return k;
}

// RUN/input/*.bag in name order (split recordings: oldest first).
std::vector<fs::path> bagFiles(const fs::path& input) {
  std::vector<fs::path> bags;
  if (fs::is_directory(input))
    for (const auto& e : fs::directory_iterator(input))
      if (e.is_regular_file() && e.path().extension() == ".bag") bags.push_back(e.path());
  std::sort(bags.begin(), bags.end());
  if (bags.empty()) throw InputError(input.string() + ": no *.bag file (the recording)");
  return bags;
}

}  // namespace

int main(int argc, char** argv) {
  const StageSpec spec{"ingest", "Reads a recording's ROS1 bags into the compact form the later stages read by time",
                       "input/*.bag, input/rig.yaml (docs/RIG.md)",
                       "ingest/: imu.bin lidar.bin lidar_index.bin [camera.bin camera_index.bin gnss.bin wheel.bin] "
                       "rig.yaml streams.json report.json (formats/README.md)"};
  return runStage(argc, argv, spec, [](StageContext& ctx) {
    const fs::path input = ctx.runDir() / "input";
    const Rig rig = readRigFile(input / "rig.yaml");
    const IngestConfig config = ingestConfig(ctx.stageConfig());
    const std::vector<fs::path> bags = bagFiles(input);
    ctx.readInput("input/rig.yaml");
    for (const auto& bag : bags) ctx.readInput(fs::path("input") / bag.filename());

    RosbagRecording recording(bags, rig);
    Ingester ingester(ctx.out(), rig, config);
    Progress progress = ctx.progress("messages", recording.messageCount());
    recording.read(ingester, [&](std::uint64_t done) { progress.update(done); });
    progress.finish();
    ingester.finish(recording.files(), ctx.runDir());

    for (const auto& w : ingester.warnings()) ctx.warn(w);
    const IngestWriter& w = ingester.writer();
    ctx.count("bags", static_cast<double>(bags.size()));
    ctx.count("messages", static_cast<double>(recording.messageCount()));
    ctx.count("imu_samples", static_cast<double>(w.imuCount()));
    ctx.count("lidar_frames", static_cast<double>(w.lidarFrameCount()));
    ctx.count("lidar_points", static_cast<double>(w.lidarPointCount()));
    if (w.hasCamera()) ctx.count("camera_images", static_cast<double>(w.cameraImageCount()));
    if (w.hasGnss()) ctx.count("gnss_fixes", static_cast<double>(w.gnssCount()));
    if (w.hasWheel()) ctx.count("wheel_speeds", static_cast<double>(w.wheelCount()));
  });
}
