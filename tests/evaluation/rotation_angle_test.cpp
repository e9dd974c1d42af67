#include "evaluation/rotation_angle.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace metroloc::evaluation {
namespace {

TEST(RotationAngle, IsTheAngleOfTheAxisAngleOverTheWholeRange) {
  const Eigen::Vector3d axes[] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),
                                  Eigen::Vector3d(1, -2, 0.5).normalized(), Eigen::Vector3d(-0.3, 0.1, -1).normalized()};
  for (const auto& axis : axes) {
    for (double angle : {0.0, 1e-9, 1e-4, 0.3, 1.0, M_PI / 2, 2.5, M_PI - 1e-4, M_PI - 1e-9, M_PI}) {
      const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      EXPECT_NEAR(rotationAngle_rad(R), angle, 1e-12 + 1e-12 * angle) << "axis " << axis.transpose();
      EXPECT_NEAR(rotationAngle_rad(R.transpose()), angle, 1e-12 + 1e-12 * angle);
    }
  }
}

TEST(RotationAngle, KeepsPrecisionWhereTheTraceFormulaLosesIt) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2e-9, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double from_trace = std::acos(std::min(1.0, (R.trace() - 1.0) / 2.0));
  EXPECT_EQ(from_trace, 0.0);  // cos(2e-9) rounds to 1
  EXPECT_NEAR(rotationAngle_rad(R), 2e-9, 1e-20);
}

TEST(RotationAngle, ToleratesRotationsPrintedToFewDigits) {
  Eigen::Matrix3d R = Eigen::AngleAxisd(0.25, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  for (int i = 0; i < 9; ++i) R.data()[i] = std::round(R.data()[i] * 1e6) / 1e6;
  EXPECT_NEAR(rotationAngle_rad(R), 0.25, 2e-6);
}

}  // namespace
}  // namespace metroloc::evaluation
