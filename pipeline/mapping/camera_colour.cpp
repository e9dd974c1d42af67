#include "mapping/camera_colour.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace metroloc::mapping {

bool projectToPixel(const CameraModel& c, const Eigen::Vector3d& p, double& u, double& v) {
  if (!(p.z() > 0.05)) return false;
  const double x = p.x() / p.z(), y = p.y() / p.z();
  const double r2 = x * x + y * y;
  const auto& d = c.distortion;  // k1 k2 p1 p2
  const double radial = 1.0 + d[0] * r2 + d[1] * r2 * r2;
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  u = c.fx * xd + c.cx;
  v = c.fy * yd + c.cy;
  // Inside the image with room for the bilinear neighbours.
  return u >= 0.0 && v >= 0.0 && u <= c.width - 1.0 && v <= c.height - 1.0;
}

ViewColourer::ViewColourer(const CameraModel& camera, const ColourOptions& options) : camera_(camera), options_(options) {
  if (camera.width <= 1 || camera.height <= 1 || !(camera.fx > 0) || !(camera.fy > 0))
    throw std::invalid_argument("camera colour: the camera needs a size and positive focal lengths");
  if (options.block_px < 1 || !(options.depth_tolerance_m >= 0) || !(options.depth_tolerance_rel >= 0))
    throw std::invalid_argument("camera colour: block_px must be >= 1 and the tolerances >= 0");
  bw_ = (camera.width + options.block_px - 1) / options.block_px;
  bh_ = (camera.height + options.block_px - 1) / options.block_px;
  depth_.assign(std::size_t(bw_) * bh_, std::numeric_limits<float>::infinity());
}

void ViewColourer::prepare(const ImageView& image, const Eigen::Isometry3d& T_world_camera, const Eigen::Vector3d* points,
                           std::size_t n) {
  if (image.width != camera_.width || image.height != camera_.height || !image.data ||
      (image.channels != 1 && image.channels != 3))
    throw std::invalid_argument("camera colour: the image is not of the camera's size, or not 1 or 3 channels");
  image_ = image;
  T_camera_world_ = T_world_camera.inverse();
  std::fill(depth_.begin(), depth_.end(), std::numeric_limits<float>::infinity());
  const int b = options_.block_px;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d pc = T_camera_world_ * points[i];
    double u, v;
    if (!projectToPixel(camera_, pc, u, v)) continue;
    float& d = depth_[std::size_t(int(v + 0.5) / b) * bw_ + std::size_t(int(u + 0.5) / b)];
    d = std::min(d, float(pc.z()));
  }
}

bool ViewColourer::colour(const Eigen::Vector3d& p_world, std::array<std::uint8_t, 3>& rgb) const {
  if (!image_.data) return false;
  const Eigen::Vector3d pc = T_camera_world_ * p_world;
  double u, v;
  if (!projectToPixel(camera_, pc, u, v)) return false;
  const int b = options_.block_px;
  const float nearest = depth_[std::size_t(int(v + 0.5) / b) * bw_ + std::size_t(int(u + 0.5) / b)];
  if (pc.z() > nearest + std::max(options_.depth_tolerance_m, options_.depth_tolerance_rel * pc.z())) return false;
  const int u0 = std::min(int(u), camera_.width - 2), v0 = std::min(int(v), camera_.height - 2);
  const double a = u - u0, c = v - v0;
  const int ch = image_.channels;
  for (int k = 0; k < 3; ++k) {
    // BGR in the image, RGB out; grey: the one channel.
    const int src = ch == 3 ? 2 - k : 0;
    auto px = [&](int x, int y) { return double(image_.data[std::size_t(y) * image_.step + std::size_t(x) * ch + src]); };
    const double value = (1 - a) * (1 - c) * px(u0, v0) + a * (1 - c) * px(u0 + 1, v0) + (1 - a) * c * px(u0, v0 + 1) +
                         a * c * px(u0 + 1, v0 + 1);
    rgb[k] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return true;
}

}  // namespace metroloc::mapping
