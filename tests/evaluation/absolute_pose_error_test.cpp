#include "evaluation/absolute_pose_error.h"

#include <cmath>

#include <gtest/gtest.h>

#include "evaluation/error_statistics.h"
#include "synthetic_trajectories.h"

namespace metroloc::evaluation {
namespace {

using testing::curvingPath;

std::vector<Eigen::Isometry3d> moved(const Eigen::Isometry3d& M, const std::vector<Eigen::Isometry3d>& T) {
  std::vector<Eigen::Isometry3d> out;
  for (const auto& P : T) out.push_back(M * P);
  return out;
}

const Eigen::Isometry3d kOffset = [] {
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  M.translation() << 30.0, -12.0, 4.0;
  return M;
}();

TEST(AbsolutePoseError, AKnownRigidOffsetIsRemovedBySE3AndMeasuredWithout) {
  const auto ref = curvingPath(300);
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() << 1.0, 2.0, 2.0;  // 3 m
  const AbsoluteErrors none = absolutePoseErrors(ref, moved(shift, ref), Alignment::kNone);
  const ErrorStatistics s = computeStatistics(none.translation_m);
  EXPECT_NEAR(s.rmse, 3.0, 1e-12);
  EXPECT_NEAR(s.std, 0.0, 1e-12);
  EXPECT_NEAR(computeStatistics(none.rotation_deg).max, 0.0, 1e-12);

  const AbsoluteErrors se3 = absolutePoseErrors(ref, moved(kOffset, ref), Alignment::kSE3);
  EXPECT_LT(computeStatistics(se3.translation_m).max, 1e-9);
  EXPECT_LT(computeStatistics(se3.rotation_deg).max, 1e-9);
  // The alignment found is the inverse of the offset.
  EXPECT_LT((se3.alignment.R - kOffset.linear().transpose()).norm(), 1e-12);
  EXPECT_LT((se3.alignment.t - kOffset.inverse().translation()).norm(), 1e-10);
}

TEST(AbsolutePoseError, AKnownScaleIsRemovedOnlyBySim3) {
  const auto ref = curvingPath(300);
  std::vector<Eigen::Isometry3d> est = moved(kOffset, ref);
  for (auto& P : est) P.translation() *= 0.25;  // a monocular estimate a quarter of the size
  const AbsoluteErrors sim3 = absolutePoseErrors(ref, est, Alignment::kSim3);
  EXPECT_NEAR(sim3.alignment.scale, 4.0, 1e-12);
  EXPECT_LT(computeStatistics(sim3.translation_m).max, 1e-9);
  EXPECT_LT(computeStatistics(sim3.rotation_deg).max, 1e-9);
  const AbsoluteErrors se3 = absolutePoseErrors(ref, est, Alignment::kSE3);
  EXPECT_GT(computeStatistics(se3.translation_m).rmse, 10.0);
}

TEST(AbsolutePoseError, AKnownOrientationErrorIsItsAngle) {
  const auto ref = curvingPath(100);
  auto est = ref;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(2.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& P : est) P.linear() = P.linear() * tilt;  // a mounting error in the body frame
  const AbsoluteErrors e = absolutePoseErrors(ref, est, Alignment::kSE3);  // positions agree: identity alignment
  const ErrorStatistics r = computeStatistics(e.rotation_deg);
  EXPECT_NEAR(r.min, 2.0, 1e-9);
  EXPECT_NEAR(r.max, 2.0, 1e-9);
  EXPECT_LT(computeStatistics(e.translation_m).max, 1e-9);
}

TEST(AbsolutePoseError, MismatchedLengthsAreAnError) {
  EXPECT_THROW(absolutePoseErrors(curvingPath(10), curvingPath(11), Alignment::kNone), std::invalid_argument);
}

}  // namespace
}  // namespace metroloc::evaluation
