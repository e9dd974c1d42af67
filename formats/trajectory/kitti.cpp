#include "formats/trajectory/kitti.h"

#include <string>

#include "formats/trajectory/row_checks.h"
#include "formats/trajectory/text_rows.h"
#include "stagekit/errors.h"

namespace metroloc {

PoseTrajectory readKittiTrajectory(const std::filesystem::path& file) {
  static const char* const kNames[12] = {"r11", "r12", "r13", "tx", "r21", "r22", "r23", "ty", "r31", "r32", "r33", "tz"};
  PoseTrajectory trajectory;
  text_rows::forEachRow(file, ' ', [&](const text_rows::Row& row) {
    if (row.fields.size() != 12) {
      throw InputError(text_rows::where(file, row.line) +
                       "expected 12 columns (the 3x4 pose matrix row by row), found " + std::to_string(row.fields.size()));
    }
    Eigen::Matrix<double, 3, 4> M;
    for (int k = 0; k < 12; ++k) {
      M(k / 4, k % 4) = text_rows::parseFinite(row.fields[static_cast<std::size_t>(k)], file, row.line, kNames[k]);
    }
    row_checks::checkRotationMatrix(M.leftCols<3>(), file, row.line);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = M.leftCols<3>();
    T.translation() = M.col(3);
    trajectory.T_world_body.push_back(T);
  });
  if (trajectory.size() == 0) throw InputError(file.string() + ": no poses (an empty KITTI file)");
  return trajectory;
}

}  // namespace metroloc
