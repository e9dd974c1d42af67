#include "vision/lidar_depth.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace metroloc::vision {

LidarDepthImage::LidarDepthImage(const LidarDepthConfig& config, const PinholeCamera& camera)
    : config_(config), camera_(camera) {
  const double cell = std::max(1.0, config.search_radius_px);
  cellsX_ = static_cast<int>(std::ceil(camera.width_px / cell));
  cellsY_ = static_cast<int>(std::ceil(camera.height_px / cell));
  cellStart_.assign(static_cast<std::size_t>(cellsX_) * cellsY_ + 1, 0);
}

void LidarDepthImage::setPoints(const std::vector<Eigen::Vector3f>& pts) {
  const double cell = std::max(1.0, config_.search_radius_px);
  std::vector<std::uint32_t> cellOf;
  std::vector<Eigen::Vector2f> uv;
  std::vector<Eigen::Vector3f> xyz;
  cellOf.reserve(pts.size());
  uv.reserve(pts.size());
  xyz.reserve(pts.size());
  for (const auto& p : pts) {
    if (!(p.z() > config_.min_depth_m) || p.z() > config_.max_depth_m) continue;
    const Eigen::Vector2d q = camera_.project(p.cast<double>());
    if (!camera_.inside(q)) continue;
    const int cx = std::min(cellsX_ - 1, static_cast<int>(q.x() / cell));
    const int cy = std::min(cellsY_ - 1, static_cast<int>(q.y() / cell));
    cellOf.push_back(static_cast<std::uint32_t>(cy * cellsX_ + cx));
    uv.push_back(q.cast<float>());
    xyz.push_back(p);
  }
  std::fill(cellStart_.begin(), cellStart_.end(), 0);
  for (auto c : cellOf) ++cellStart_[c + 1];
  for (std::size_t i = 1; i < cellStart_.size(); ++i) cellStart_[i] += cellStart_[i - 1];
  std::vector<std::uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
  uv_.resize(uv.size());
  xyz_.resize(xyz.size());
  for (std::size_t i = 0; i < uv.size(); ++i) {
    const std::uint32_t k = fill[cellOf[i]]++;
    uv_[k] = uv[i];
    xyz_[k] = xyz[i];
  }
}

PointDepth LidarDepthImage::depthAt(const Eigen::Vector2d& uv_px, const Eigen::Vector2d& xy) const {
  PointDepth out;
  if (uv_.empty()) return out;
  const double cell = std::max(1.0, config_.search_radius_px);
  const double r2 = config_.search_radius_px * config_.search_radius_px;
  const int cx = static_cast<int>(std::floor(uv_px.x() / cell)), cy = static_cast<int>(std::floor(uv_px.y() / cell));
  thread_local std::vector<std::uint32_t> near;
  near.clear();
  double zmin = std::numeric_limits<double>::infinity();
  for (int y = std::max(0, cy - 1); y <= std::min(cellsY_ - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(cellsX_ - 1, cx + 1); ++x) {
      const std::size_t c = static_cast<std::size_t>(y) * cellsX_ + x;
      for (std::uint32_t k = cellStart_[c]; k < cellStart_[c + 1]; ++k)
        if ((uv_[k].cast<double>() - uv_px).squaredNorm() <= r2) {
          near.push_back(k);
          zmin = std::min(zmin, static_cast<double>(xyz_[k].z()));
        }
    }
  if (static_cast<int>(near.size()) < config_.min_points) return out;
  // The nearest surface; refuse a neighbourhood that mixes it with a background.
  const double zcut = zmin * (1.0 + config_.max_depth_spread);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int n = 0;
  for (auto k : near)
    if (xyz_[k].z() <= zcut) mean += xyz_[k].cast<double>(), ++n;
  const int background = static_cast<int>(near.size()) - n;
  if (n < config_.min_points || background > config_.max_background_share * near.size()) return out;
  mean /= n;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (auto k : near)
    if (xyz_[k].z() <= zcut) {
      const Eigen::Vector3d d = xyz_[k].cast<double>() - mean;
      C += d * d.transpose();
    }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C / n);
  const Eigen::Vector3d normal = es.eigenvectors().col(0);
  // A collinear neighbourhood (two smallest spreads tiny) defines no plane.
  if (es.eigenvalues()[1] < 1e-8) return out;
  if (std::sqrt(std::max(0.0, es.eigenvalues()[0])) > config_.max_plane_rms_m) return out;
  const Eigen::Vector3d ray(xy.x(), xy.y(), 1.0);
  const double denom = normal.dot(ray);
  if (std::abs(denom) < 0.1 * ray.norm()) return out;  // plane seen edge-on: unreliable
  const double z = normal.dot(mean) / denom;
  if (!(z > config_.min_depth_m) || z > config_.max_depth_m) return out;
  // The intersection must stay on the surface the points describe (not extrapolated far behind it).
  if (z < zmin * (1.0 - config_.max_depth_spread) || z > zcut * (1.0 + config_.max_depth_spread)) return out;
  out.depth_m = z;
  out.support = n;
  return out;
}

}  // namespace metroloc::vision
