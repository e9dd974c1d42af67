#include "mapping/trajectory_sampler.h"

#include <algorithm>
#include <stdexcept>

namespace metroloc::mapping {

TrajectorySampler::TrajectorySampler(std::vector<double> stamps_s, std::vector<Eigen::Isometry3d> T_world_body)
    : stamps_(std::move(stamps_s)), T_(std::move(T_world_body)) {
  if (stamps_.size() != T_.size()) throw std::invalid_argument("trajectory: stamps and poses differ in number");
  if (stamps_.size() < 2) throw std::invalid_argument("trajectory: fewer than two poses");
  chainage_.resize(stamps_.size());
  chainage_[0] = 0.0;
  for (std::size_t i = 1; i < stamps_.size(); ++i) {
    if (!(stamps_[i] > stamps_[i - 1])) throw std::invalid_argument("trajectory: stamps not strictly increasing");
    chainage_[i] = chainage_[i - 1] + (T_[i].translation() - T_[i - 1].translation()).norm();
  }
}

std::size_t TrajectorySampler::segmentAt(double t_s) const {
  const auto it = std::upper_bound(stamps_.begin(), stamps_.end(), t_s);
  const std::size_t i = it == stamps_.begin() ? 0 : static_cast<std::size_t>(it - stamps_.begin()) - 1;
  return std::min(i, stamps_.size() - 2);
}

std::optional<Eigen::Isometry3d> TrajectorySampler::at(double t_s, double max_gap_s) const {
  if (!(t_s >= stamps_.front() && t_s <= stamps_.back())) return std::nullopt;
  const std::size_t i = segmentAt(t_s);
  const double dt = stamps_[i + 1] - stamps_[i];
  if (dt > max_gap_s) return std::nullopt;
  const double a = (t_s - stamps_[i]) / dt;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond q0(T_[i].linear()), q1(T_[i + 1].linear());
  T.linear() = q0.slerp(a, q1).toRotationMatrix();
  T.translation() = (1.0 - a) * T_[i].translation() + a * T_[i + 1].translation();
  return T;
}

double TrajectorySampler::chainageAt(double t_s) const {
  if (t_s <= stamps_.front()) return 0.0;
  if (t_s >= stamps_.back()) return chainage_.back();
  const std::size_t i = segmentAt(t_s);
  const double a = (t_s - stamps_[i]) / (stamps_[i + 1] - stamps_[i]);
  return chainage_[i] + a * (chainage_[i + 1] - chainage_[i]);
}

Eigen::Vector3d TrajectorySampler::positionAtChainage(double s_m) const {
  if (s_m <= 0.0) return T_.front().translation();
  if (s_m >= chainage_.back()) return T_.back().translation();
  const auto it = std::upper_bound(chainage_.begin(), chainage_.end(), s_m);
  const std::size_t i = std::min(static_cast<std::size_t>(it - chainage_.begin()) - 1, chainage_.size() - 2);
  const double len = chainage_[i + 1] - chainage_[i];
  const double a = len > 0 ? (s_m - chainage_[i]) / len : 0.0;
  return (1.0 - a) * T_[i].translation() + a * T_[i + 1].translation();
}

Eigen::Vector3d TrajectorySampler::directionAtChainage(double s_m, double half_window_m) const {
  const Eigen::Vector3d d = positionAtChainage(s_m + half_window_m) - positionAtChainage(s_m - half_window_m);
  if (d.norm() < 1e-3) return T_.front().linear().col(0);
  return d.normalized();
}

}  // namespace metroloc::mapping
