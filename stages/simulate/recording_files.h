#pragma once
// The files metroloc-simulate writes: input/recording.bag through the bag writer, and truth/
// (trajectory, biases, LiDAR point labels) as the messages come.
#include <cstdio>
#include <filesystem>
#include <string>

#include "formats/recording/bag_writer.h"
#include "formats/trajectory/pose_trajectory.h"
#include "sim/recording_simulator.h"
#include "simulate/scenario.h"

namespace metroloc::simulate {

class RecordingFiles : public sim::RecordingSink {
 public:
  RecordingFiles(const Scenario& scenario, const std::filesystem::path& inputDir, const std::filesystem::path& truthDir);
  ~RecordingFiles() override;

  void imu(const sim::ImuSample& s) override;
  void truth(const sim::BodyState& b, const Eigen::Vector3d& bg, const Eigen::Vector3d& ba) override;
  void lidar(std::uint64_t frame, double t0_s, const std::vector<sim::SimLidarPoint>& points) override;
  std::vector<std::uint8_t> encodeImage(const std::vector<std::uint8_t>& pixels) const override;
  void image(std::uint64_t frame, double stamp_s, const std::vector<std::uint8_t>& encoded) override;
  void gnss(const sim::GnssFix& fix) override;
  void wheel(double t_s, double speed_mps) override;

  // Writes the trajectory and closes every file.
  void finish();

 private:
  const Scenario& sc_;
  formats::BagWriter bag_;
  PoseTrajectory truth_;
  std::filesystem::path truthDir_;
  std::FILE* biases_ = nullptr;
  std::FILE* labels_ = nullptr;
  std::uint64_t imuCount_ = 0;
};

}  // namespace metroloc::simulate
