#include "sim/scene/track_frames.h"

#include <algorithm>
#include <cmath>

namespace metroloc::sim {

namespace {
double clampToLine(const TrackGeometry& track, double s) { return std::clamp(s, 0.0, track.length_m()); }
}  // namespace

Eigen::Isometry3d trackPose(const TrackGeometry& track, double s) {
  const TrackFrame f = track.frameAt(clampToLine(track, s));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = f.R_world_track;
  T.translation() = f.p_world_track;
  return T;
}

Eigen::Isometry3d levelPose(const TrackGeometry& track, double s) {
  const TrackFrame f = track.frameAt(clampToLine(track, s));
  const Eigen::Vector3d x = f.R_world_track.col(0).normalized();
  const Eigen::Vector3d z = (Eigen::Vector3d::UnitZ() - x.z() * x).normalized();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = z.cross(x);
  T.linear().col(2) = z;
  T.translation() = f.p_world_track;
  return T;
}

std::vector<double> chainageSamples(double s0, double s1, double max_step) {
  if (!(s1 > s0)) return {s0};
  const int n = std::max(1, static_cast<int>(std::ceil((s1 - s0) / max_step - 1e-9)));
  std::vector<double> s(n + 1);
  for (int i = 0; i <= n; ++i) s[i] = s0 + (s1 - s0) * i / n;
  s[n] = s1;
  return s;
}

std::vector<Eigen::Isometry3d> posesAlong(const TrackGeometry& track, const std::vector<double>& chainages, bool level) {
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(chainages.size());
  for (double s : chainages) poses.push_back(level ? levelPose(track, s) : trackPose(track, s));
  return poses;
}

}  // namespace metroloc::sim
