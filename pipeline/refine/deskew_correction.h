#pragma once
// Re-de-skewing a frame's point clusters with a better estimate of the motion during its sweep.
//
// The odometry de-skewed each point to the frame's end once, with its motion at the time. To
// first order over a sweep that motion is the body rate (gyro reading less the gyro bias bg) and
// the velocity v at the end, in the IMU frame: a point measured `a` seconds before the end is
// placed at p = Exp(-w a) p_raw - v a. The same point under a better estimate (bg', v') is at
//   p' = Exp(-w' a) Exp(w a) (p + v a) - v' a = Exp((bg' - bg) a) (p + v a) - v' a
// (the two exponentials combined to first order in the bias difference).
// A cluster is one voxel of one sweep, measured over a small part of it, so the correction is the
// rigid motion at the cluster's mean age (PointCluster::sum_age_s), exact for its statistics.
//
// Why it matters: a gyro bias error of 1e-5 rad/s twists every sweep the same way, and a twist
// that is the same in every frame reads as a heading drift of the whole run to the landmarks that
// chain the frames (measured: docs/REFINE.md, "The de-skew, not the geometry").
#include <Eigen/Geometry>

#include "odometry/frame_features.h"
#include "refine/refine_problem.h"

namespace metroloc::refine {

// The rigid motion that moves a point de-skewed with `from`, measured age_s before the frame's
// end, to where `to` puts it.
Eigen::Isometry3d deskewCorrection(const odometry::DeskewMotion& from, const odometry::DeskewMotion& to,
                                   double age_s);

// Moves every cluster of `frame` from the motion it was de-skewed with (frame.deskew) to `to`,
// and records `to` as frame.deskew.
void redeskew(FrameFeatures& frame, const odometry::DeskewMotion& to);

}  // namespace metroloc::refine
