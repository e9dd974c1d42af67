#pragma once
// A pinhole camera with radial-tangential (k1 k2 p1 p2) distortion, optical frame x right, y down,
// z forward, pixel centres at integer coordinates (as OpenCV and the simulator). The estimator
// works in undistorted normalised coordinates (x/z, y/z).
#include <cmath>

#include <Eigen/Core>

namespace metroloc::vision {

struct PinholeCamera {
  int width_px = 0, height_px = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;  // pixels
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;  // radtan

  bool hasDistortion() const { return k1 != 0.0 || k2 != 0.0 || p1 != 0.0 || p2 != 0.0; }

  // Distorted normalised coordinates of undistorted ones.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy) const {
    const double x = xy.x(), y = xy.y(), r2 = x * x + y * y;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
    return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
  }
  // Pixel of a point in the camera frame (z > 0 expected).
  Eigen::Vector2d project(const Eigen::Vector3d& p_cam) const {
    const Eigen::Vector2d d = distort(p_cam.head<2>() / p_cam.z());
    return {fx * d.x() + cx, fy * d.y() + cy};
  }
  // Undistorted normalised coordinates of a pixel (fixed-point iteration, as OpenCV's undistortPoints).
  Eigen::Vector2d normalised(const Eigen::Vector2d& uv_px) const {
    const Eigen::Vector2d xd((uv_px.x() - cx) / fx, (uv_px.y() - cy) / fy);
    if (!hasDistortion()) return xd;
    Eigen::Vector2d x = xd;
    for (int i = 0; i < 10; ++i) x = x - (distort(x) - xd);
    return x;
  }
  bool inside(const Eigen::Vector2d& uv_px, double border_px = 0.0) const {
    return uv_px.x() >= border_px && uv_px.y() >= border_px && uv_px.x() <= width_px - 1 - border_px &&
           uv_px.y() <= height_px - 1 - border_px;
  }
};

}  // namespace metroloc::vision
