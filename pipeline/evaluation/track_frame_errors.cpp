#include "evaluation/track_frame_errors.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace metroloc::evaluation {

TrackFrameErrors trackFrameErrors(const std::vector<Eigen::Vector3d>& p_world_ref,
                                  const std::vector<Eigen::Vector3d>& p_world_est, const TrackFrameErrorsConfig& config) {
  if (p_world_ref.size() != p_world_est.size()) throw std::invalid_argument("track-frame errors: trajectories differ in length");
  const std::size_t n = p_world_ref.size();
  TrackFrameErrors out;
  if (n == 0) return out;

  // Path length (3D, for the baseline) and chainage (horizontal) along the reference.
  std::vector<double> path_m(n, 0.0);
  out.chainage_m.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const Eigen::Vector3d step = p_world_ref[i] - p_world_ref[i - 1];
    path_m[i] = path_m[i - 1] + step.norm();
    out.chainage_m[i] = out.chainage_m[i - 1] + step.head<2>().norm();
  }

  const double half_m = 0.5 * config.direction_baseline_m;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  out.along_m.resize(n);
  out.cross_m.resize(n);
  out.vertical_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Behind: the last pose at least half a baseline back (else the first); ahead: the first at least
    // half a baseline on (else the last).
    const auto behind_it = std::upper_bound(path_m.begin(), path_m.end(), path_m[i] - half_m);
    const std::size_t behind = behind_it == path_m.begin() ? 0 : static_cast<std::size_t>(behind_it - path_m.begin()) - 1;
    const auto ahead_it = std::lower_bound(path_m.begin(), path_m.end(), path_m[i] + half_m);
    const std::size_t ahead = ahead_it == path_m.end() ? n - 1 : static_cast<std::size_t>(ahead_it - path_m.begin());
    const Eigen::Vector3d chord = p_world_ref[ahead] - p_world_ref[behind];
    const Eigen::Vector3d left = up.cross(chord);
    // No horizontal motion (to rounding): there is no direction of travel to split the error along.
    if (!(left.norm() > 1e-9 * std::max(1.0, chord.norm()))) {
      throw std::invalid_argument("track-frame errors: the reference does not move horizontally around pose " +
                                  std::to_string(i));
    }
    const Eigen::Vector3d x = chord.normalized();
    const Eigen::Vector3d y = left.normalized();
    const Eigen::Vector3d z = x.cross(y);
    const Eigen::Vector3d e = p_world_est[i] - p_world_ref[i];
    out.along_m[i] = e.dot(x);
    out.cross_m[i] = e.dot(y);
    out.vertical_m[i] = e.dot(z);
  }
  return out;
}

std::vector<ChainageBin> binByChainage(const TrackFrameErrors& errors, double bin_length_m) {
  if (!(bin_length_m > 0.0)) throw std::invalid_argument("chainage bins: the bin length must be positive");
  struct Sums {
    std::size_t n = 0;
    double along = 0, cross = 0, vertical = 0;
  };
  std::map<long long, Sums> bins;
  for (std::size_t i = 0; i < errors.chainage_m.size(); ++i) {
    auto& s = bins[static_cast<long long>(std::floor(errors.chainage_m[i] / bin_length_m))];
    ++s.n;
    s.along += errors.along_m[i] * errors.along_m[i];
    s.cross += errors.cross_m[i] * errors.cross_m[i];
    s.vertical += errors.vertical_m[i] * errors.vertical_m[i];
  }
  std::vector<ChainageBin> out;
  for (const auto& [k, s] : bins) {
    ChainageBin b;
    b.start_m = static_cast<double>(k) * bin_length_m;
    b.end_m = b.start_m + bin_length_m;
    b.poses = s.n;
    const double n = static_cast<double>(s.n);
    b.along_rms_m = std::sqrt(s.along / n);
    b.cross_rms_m = std::sqrt(s.cross / n);
    b.vertical_rms_m = std::sqrt(s.vertical / n);
    b.rms_m = std::sqrt((s.along + s.cross + s.vertical) / n);
    out.push_back(b);
  }
  return out;
}

}  // namespace metroloc::evaluation
