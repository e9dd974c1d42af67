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
// What it is worth (docs/REFINE.md, "The de-skew"): with the exact de-skew, seed 109 of exp2 started
// at the truth keeps its along-track error at 0.034 m instead of 0.153 m; this first-order
// correction with the refined motion moves the three fresh seeds by at most 6 mm: the odometry's
// velocity error is small (6 mm/s) and the refined one is not much smaller.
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
