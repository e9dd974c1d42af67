#include "formats/trajectory/row_checks.h"

#include <cmath>
#include <charconv>
#include <string>

#include "formats/trajectory/text_rows.h"
#include "stagekit/errors.h"

namespace metroloc::row_checks {

namespace {
// Shortest digits that read back to the same double.
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}
}  // namespace

Eigen::Matrix3d rotationFromQuaternion(double w, double x, double y, double z, const std::filesystem::path& file,
                                       std::size_t line) {
  const Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!(std::abs(norm - 1.0) <= kRotationTolerance)) {
    throw InputError(text_rows::where(file, line) + "quaternion: norm " + number(norm) + " is not 1");
  }
  return q.normalized().toRotationMatrix();
}

void checkRotationMatrix(const Eigen::Matrix3d& R, const std::filesystem::path& file, std::size_t line) {
  const double off = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off <= kRotationTolerance) || !(R.determinant() > 0.0)) {
    throw InputError(text_rows::where(file, line) + "rotation: the 3x3 part is not a rotation matrix");
  }
}

void StampOrder::check(double stamp_s, const std::filesystem::path& file, std::size_t line) {
  if (!first_ && stamp_s < previous_s_) {
    throw InputError(text_rows::where(file, line) + "timestamp: " + number(stamp_s) + " is before " +
                     number(previous_s_) + " on line " + std::to_string(previous_line_) + " (time must not go back)");
  }
  first_ = false;
  previous_s_ = stamp_s;
  previous_line_ = line;
}

}  // namespace metroloc::row_checks
