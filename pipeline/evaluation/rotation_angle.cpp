#include "evaluation/rotation_angle.h"

#include <cmath>

namespace metroloc::evaluation {

double rotationAngle_rad(const Eigen::Matrix3d& R) {
  // Candidates for the largest quaternion component: |x|, |y|, |z| grow with R00, R11, R22, |w| with the trace.
  const double decision[4] = {R(0, 0), R(1, 1), R(2, 2), R.trace()};
  int choice = 0;
  for (int c = 1; c < 4; ++c) {
    if (decision[c] > decision[choice]) choice = c;
  }
  Eigen::Vector3d v;
  double w;
  if (choice == 3) {
    v << R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1);
    w = 1.0 + decision[3];
  } else {
    const int i = choice, j = (i + 1) % 3, k = (j + 1) % 3;
    v(i) = 1.0 - decision[3] + 2.0 * R(i, i);
    v(j) = R(j, i) + R(i, j);
    v(k) = R(k, i) + R(i, k);
    w = R(k, j) - R(j, k);
  }
  const double norm = std::sqrt(v.squaredNorm() + w * w);
  return 2.0 * std::atan2(v.norm() / norm, std::abs(w) / norm);
}

}  // namespace metroloc::evaluation
