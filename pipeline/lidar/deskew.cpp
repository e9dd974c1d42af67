#include "lidar/deskew.h"

#include <algorithm>
#include <cmath>

namespace metroloc::lidar {

void deskewPoints(const imu::ImuPropagator& prop, const Eigen::Isometry3d& T_imu_lidar, double t0, double tRef,
                  const std::vector<float>& tRel, std::vector<Eigen::Vector3f>& xyz, const DeskewOptions& opt) {
  if (xyz.empty()) return;
  const float tMax = *std::max_element(tRel.begin(), tRel.end());
  const float tMin = *std::min_element(tRel.begin(), tRel.end());
  const int n = std::max(1, static_cast<int>(std::ceil((tMax - tMin) / opt.step_s)));
  const Eigen::Isometry3d T_ref_world = (prop.stateAt(tRef).T_world_imu() * T_imu_lidar).inverse();
  // T_ref_lidar(t) at the sample times, as rotation and translation.
  std::vector<Eigen::Quaterniond> q(n + 1);
  std::vector<Eigen::Vector3d> p(n + 1);
  for (int k = 0; k <= n; ++k) {
    const Eigen::Isometry3d T = T_ref_world * prop.stateAt(t0 + tMin + (tMax - tMin) * k / n).T_world_imu() * T_imu_lidar;
    q[k] = Eigen::Quaterniond(T.linear());
    p[k] = T.translation();
  }
  const double scale = tMax > tMin ? n / double(tMax - tMin) : 0.0;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const double u = (tRel[i] - tMin) * scale;
    const int k = std::clamp(static_cast<int>(u), 0, std::max(0, n - 1));
    const double a = n > 0 ? std::clamp(u - k, 0.0, 1.0) : 0.0;
    const int k1 = std::min(k + 1, n);
    const Eigen::Quaterniond qi = q[k].slerp(a, q[k1]);
    const Eigen::Vector3d pi = (1 - a) * p[k] + a * p[k1];
    xyz[i] = (qi * xyz[i].cast<double>() + pi).cast<float>();
  }
}

}  // namespace metroloc::lidar
