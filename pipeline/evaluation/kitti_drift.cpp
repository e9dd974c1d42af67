#include "evaluation/kitti_drift.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace metroloc::evaluation {

namespace {

// The devkit's rotationError: the angle from the trace, clamped.
double angleFromTrace_rad(const Eigen::Matrix4d& E) {
  const double d = 0.5 * (E(0, 0) + E(1, 1) + E(2, 2) - 1.0);
  return std::acos(std::max(std::min(d, 1.0), -1.0));
}

}  // namespace

KittiDrift kittiDrift(const std::vector<Eigen::Isometry3d>& T_world_ref, const std::vector<Eigen::Isometry3d>& T_world_est,
                      const KittiDriftConfig& config) {
  if (T_world_ref.size() != T_world_est.size()) throw std::invalid_argument("KITTI drift: trajectories differ in length");
  if (config.step_frames == 0) throw std::invalid_argument("KITTI drift: step_frames must be positive");
  const std::size_t n = T_world_ref.size();

  // Path distance on the reference from its first pose.
  std::vector<double> distance_m(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    distance_m[i] = distance_m[i - 1] + (T_world_ref[i].translation() - T_world_ref[i - 1].translation()).norm();
  }

  KittiDrift drift;
  double sum_t = 0.0, sum_r = 0.0;
  std::vector<KittiSegmentLengthDrift> per_length(config.segment_lengths_m.size());
  for (std::size_t first = 0; first < n; first += config.step_frames) {
    const Eigen::Matrix4d Q_first_inv = T_world_ref[first].matrix().inverse();
    const Eigen::Matrix4d P_first_inv = T_world_est[first].matrix().inverse();
    for (std::size_t k = 0; k < config.segment_lengths_m.size(); ++k) {
      const double length_m = config.segment_lengths_m[k];
      // The first frame (at or after `first`) strictly farther than length_m along the path.
      const auto it = std::upper_bound(distance_m.begin() + static_cast<std::ptrdiff_t>(first), distance_m.end(),
                                       distance_m[first] + length_m);
      if (it == distance_m.end()) continue;
      const auto last = static_cast<std::size_t>(it - distance_m.begin());
      const Eigen::Matrix4d delta_ref = Q_first_inv * T_world_ref[last].matrix();
      const Eigen::Matrix4d delta_est = P_first_inv * T_world_est[last].matrix();
      const Eigen::Matrix4d E = delta_est.inverse() * delta_ref;
      const double t_err = E.block<3, 1>(0, 3).norm() / length_m;
      const double r_err = angleFromTrace_rad(E) / length_m;
      sum_t += t_err;
      sum_r += r_err;
      ++drift.segments;
      auto& L = per_length[k];
      L.length_m = length_m;
      ++L.segments;
      L.translation_percent += t_err;
      L.rotation_deg_per_m += r_err;
    }
  }
  const double rad_to_deg = 180.0 / M_PI;
  if (drift.segments > 0) {
    drift.translation_percent = 100.0 * sum_t / static_cast<double>(drift.segments);
    drift.rotation_deg_per_m = rad_to_deg * sum_r / static_cast<double>(drift.segments);
  }
  for (auto& L : per_length) {
    if (L.segments == 0) continue;
    L.translation_percent = 100.0 * L.translation_percent / static_cast<double>(L.segments);
    L.rotation_deg_per_m = rad_to_deg * L.rotation_deg_per_m / static_cast<double>(L.segments);
    drift.by_length.push_back(L);
  }
  return drift;
}

}  // namespace metroloc::evaluation
