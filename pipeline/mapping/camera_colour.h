#pragma once
// Camera colour for map points: a point seen by the LiDAR is projected into a camera image taken
// at about the same time (pinhole with radial-tangential distortion, the camera's pose from the
// trajectory at the image's own time) and takes the image's colour there, bilinearly
// interpolated, unless something nearer hides it from the camera. Occlusion is decided with a
// depth buffer of the LiDAR points of that time projected into the same image: blocks of
// `block_px` pixels keep their nearest depth, and a point more than the tolerance behind the
// nearest depth of its block is hidden (conservative at depth edges: a background point in a
// block with foreground is left without colour). Knows nothing about files or image encodings.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace metroloc::mapping {

struct CameraModel {
  int width = 0, height = 0;                          // pixels
  double fx = 0, fy = 0, cx = 0, cy = 0;              // pixels; pixel centres at integers (OpenCV)
  std::array<double, 4> distortion{0.0, 0.0, 0.0, 0.0};  // radtan k1 k2 p1 p2
};

// Pixel coordinates of a point in the camera's optical frame (x right, y down, z forward); false
// when it is not in front of the camera (z below 0.05 m) or falls outside the image.
bool projectToPixel(const CameraModel& camera, const Eigen::Vector3d& p_camera, double& u, double& v);

// An 8-bit image, grey (1 channel) or BGR (3 channels, as OpenCV decodes), rows `step` bytes apart.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0, channels = 1;
  std::size_t step = 0;
};

struct ColourOptions {
  int block_px = 8;                 // depth buffer cell, pixels
  double depth_tolerance_m = 0.10;  // a point this far behind its block's nearest depth is still seen ...
  double depth_tolerance_rel = 0.03;  // ... or this share of its depth, whichever is more
};

class ViewColourer {
 public:
  // Throws std::invalid_argument for a camera without size or focal length, or bad options.
  ViewColourer(const CameraModel& camera, const ColourOptions& options = {});

  // One view: the image, the camera's pose in the world at the image's time, and the world
  // positions of the LiDAR points of that time (for the depth buffer). The image must stay
  // valid while colour() is used. Throws std::invalid_argument for an image not of the camera's size.
  void prepare(const ImageView& image, const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d* points,
               std::size_t n);
  // The colour (r, g, b) of a world point in the prepared view; false when the camera does not
  // see it (behind, outside the image, or hidden).
  bool colour(const Eigen::Vector3d& p_world, std::array<std::uint8_t, 3>& rgb) const;
  const CameraModel& camera() const { return camera_; }

 private:
  CameraModel camera_;
  ColourOptions options_;
  ImageView image_;
  Eigen::Isometry3d T_camera_world_ = Eigen::Isometry3d::Identity();
  int bw_ = 0, bh_ = 0;
  std::vector<float> depth_;  // nearest depth per block, +inf where none
};

}  // namespace metroloc::mapping
