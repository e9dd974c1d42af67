#pragma once
// A rig.yaml pose (formats/rig.h RigPose: translation, quaternion x y z w) as an Eigen isometry:
// the sensor's pose in the IMU frame, x_imu = T * x_sensor. Header only (Eigen).
#include <Eigen/Geometry>

#include "formats/rig.h"

namespace metroloc {

inline Eigen::Isometry3d isometryOf(const RigPose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation_xyzw[3], p.rotation_xyzw[0], p.rotation_xyzw[1], p.rotation_xyzw[2])
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.translation_m[0], p.translation_m[1], p.translation_m[2]);
  return T;
}

}  // namespace metroloc
