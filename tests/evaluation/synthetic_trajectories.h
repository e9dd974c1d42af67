#pragma once
// Synthetic trajectories with known answers for the evaluation unit tests.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

namespace metroloc::evaluation::testing {

// A gently curving, climbing path, 1 m between poses, heading along the path.
inline std::vector<Eigen::Isometry3d> curvingPath(int n) {
  std::vector<Eigen::Isometry3d> T;
  for (int i = 0; i < n; ++i) {
    const double s = i;
    Eigen::Isometry3d P = Eigen::Isometry3d::Identity();
    P.translation() << s, 20.0 * std::sin(s / 40.0), 0.02 * s;
    const double yaw = std::atan2(0.5 * std::cos(s / 40.0), 1.0);
    P.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.push_back(P);
  }
  return T;
}

// A straight line along x, `step_m` between poses, identity orientation.
inline std::vector<Eigen::Isometry3d> straightLine(int n, double step_m = 1.0) {
  std::vector<Eigen::Isometry3d> T(static_cast<std::size_t>(n), Eigen::Isometry3d::Identity());
  for (int i = 0; i < n; ++i) T[static_cast<std::size_t>(i)].translation() << step_m * i, 0.0, 0.0;
  return T;
}

}  // namespace metroloc::evaluation::testing
