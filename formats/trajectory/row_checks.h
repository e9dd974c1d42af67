#pragma once
// Checks the trajectory readers share (internal): a rotation that is one, time that does not go back.
#include <cstddef>
#include <filesystem>

#include <Eigen/Geometry>

namespace metroloc::row_checks {

// How far from unit a quaternion's norm, or from orthonormal a rotation matrix (largest entry of
// R^T R - I), may be. Files print 6 to 18 digits, so real rows are off by 1e-4 at most; a row off by
// more than this is not a rotation (a wrong column, a wrong format).
constexpr double kRotationTolerance = 1e-2;

// The rotation of the unit quaternion (w, x, y, z), normalised; InputError naming the line if its
// norm is off by more than kRotationTolerance.
Eigen::Matrix3d rotationFromQuaternion(double w, double x, double y, double z, const std::filesystem::path& file,
                                       std::size_t line);

// InputError naming the line if R is not a proper rotation to kRotationTolerance. R is kept as is.
void checkRotationMatrix(const Eigen::Matrix3d& R, const std::filesystem::path& file, std::size_t line);

// Tracks the previous stamp; InputError naming both lines if `stamp_s` is before it.
class StampOrder {
 public:
  void check(double stamp_s, const std::filesystem::path& file, std::size_t line);

 private:
  bool first_ = true;
  double previous_s_ = 0.0;
  std::size_t previous_line_ = 0;
};

}  // namespace metroloc::row_checks
