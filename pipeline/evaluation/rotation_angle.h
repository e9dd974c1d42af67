#pragma once
// The angle of a rotation matrix, robust over [0, pi] and for matrices read from text files, which
// are orthonormal only to the digits printed.
#include <Eigen/Core>

namespace metroloc::evaluation {

// Radians in [0, pi]: 2 atan2(|v|, |w|) of the unit quaternion (w, v) of R, found with Markley's
// method (the branch of the largest of trace, R00, R11, R22, then normalised). This is the angle
// evo reports (it goes through scipy's Rotation.from_matrix, which uses the same method); unlike
// acos((trace - 1) / 2) it keeps full precision near 0 and pi.
double rotationAngle_rad(const Eigen::Matrix3d& R);

}  // namespace metroloc::evaluation
