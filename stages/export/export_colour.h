#pragma once
// Camera colour for the export's points (docs/EXPORT.md): the images of one LiDAR sweep (those
// taken during it, or the nearest within 50 ms), each decoded, posed with the refined trajectory
// at its own time and the rig's T_imu_camera, given a depth buffer of the sweep's points, and
// each point's colour the mean over the images that see it (mapping::ViewColourer).
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "formats/ingest/reader.h"
#include "formats/rig.h"
#include "mapping/camera_colour.h"
#include "mapping/trajectory_sampler.h"
#include "mapping/voxel_grid.h"

namespace metroloc {

class ExportColour {
 public:
  // `reader` must outlive this. Throws InputError for a camera in rig.yaml without a usable model.
  ExportColour(const Rig& rig, const IngestReader& reader, const mapping::ColourOptions& options);

  // Colours the points of the sweep [t0, t1] in place (PointSample::coloured, rgb).
  void colourSweep(double t0_s, double t1_s, const mapping::TrajectorySampler& trajectory, double max_gap_s,
                   std::vector<mapping::PointSample>& points);

  std::uint64_t imagesUsed() const { return used_; }
  std::uint64_t imagesUnreadable() const { return unreadable_; }
  std::uint64_t imagesWithoutPose() const { return no_pose_; }
  std::uint64_t pointsColoured() const { return coloured_; }

 private:
  const IngestReader& in_;
  Eigen::Isometry3d T_imu_camera_;
  mapping::ViewColourer view_;
  std::vector<double> stamps_;
  std::vector<Eigen::Vector3d> positions_;
  std::vector<std::uint16_t> sums_;  // 3 a point
  std::vector<std::uint8_t> views_;
  std::uint64_t used_ = 0, unreadable_ = 0, no_pose_ = 0, coloured_ = 0;
  std::size_t released_ = 0;  // images before this one: their mapped pages released (the sweeps go forward)
};

}  // namespace metroloc
