#include "refine/deskew_correction.h"

#include "geometry/so3.h"

namespace metroloc::refine {

Eigen::Isometry3d deskewCorrection(const odometry::DeskewMotion& from, const odometry::DeskewMotion& to,
                                   double age_s) {
  const Eigen::Vector3d angle = (to.gyro_bias_rad_s - from.gyro_bias_rad_s) * age_s;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = geometry::expSO3(angle);
  // p = Exp(-w a) p_raw - v a for both motions: p' = Exp(-w' a) Exp(w a) (p + v a) - v' a.
  T.translation() = T.linear() * from.v_imu_m_s * age_s - to.v_imu_m_s * age_s;
  return T;
}

void redeskew(FrameFeatures& frame, const odometry::DeskewMotion& to) {
  auto move = [&](std::vector<lidar::PointCluster>& clusters) {
    for (auto& c : clusters) c = c.transformed(deskewCorrection(frame.deskew, to, c.meanAge()));
  };
  move(frame.planes);
  move(frame.rails[0]);
  move(frame.rails[1]);
  move(frame.edges);
  frame.deskew = to;
}

}  // namespace metroloc::refine
