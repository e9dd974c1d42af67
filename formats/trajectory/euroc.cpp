#include "formats/trajectory/euroc.h"

#include <string>

#include "formats/trajectory/row_checks.h"
#include "formats/trajectory/text_rows.h"
#include "stagekit/errors.h"

namespace metroloc {

PoseTrajectory readEurocTrajectory(const std::filesystem::path& file) {
  static const char* const kNames[8] = {"timestamp", "p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
  PoseTrajectory trajectory;
  row_checks::StampOrder order;
  std::size_t columns = 0, first_line = 0;
  text_rows::forEachRow(file, ',', [&](const text_rows::Row& row) {
    if (row.fields.size() < 8) {
      throw InputError(text_rows::where(file, row.line) +
                       "expected at least 8 columns (timestamp, p_x, p_y, p_z, q_w, q_x, q_y, q_z), found " +
                       std::to_string(row.fields.size()));
    }
    if (columns == 0) {
      columns = row.fields.size();
      first_line = row.line;
    } else if (row.fields.size() != columns) {
      throw InputError(text_rows::where(file, row.line) + std::to_string(row.fields.size()) + " columns, but " +
                       std::to_string(columns) + " on line " + std::to_string(first_line));
    }
    // Nanoseconds to seconds as a double, then divided (evo's conversion).
    const long long stamp_ns = text_rows::parseInteger(row.fields[0], file, row.line, kNames[0]);
    const double stamp_s = static_cast<double>(stamp_ns) / 1e9;
    double v[8];
    for (int k = 1; k < 8; ++k) v[k] = text_rows::parseFinite(row.fields[static_cast<std::size_t>(k)], file, row.line, kNames[k]);
    order.check(stamp_s, file, row.line);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = row_checks::rotationFromQuaternion(v[4], v[5], v[6], v[7], file, row.line);
    T.translation() << v[1], v[2], v[3];
    trajectory.stamps_s.push_back(stamp_s);
    trajectory.T_world_body.push_back(T);
  });
  if (trajectory.size() == 0) throw InputError(file.string() + ": no poses (an empty EuRoC file)");
  return trajectory;
}

}  // namespace metroloc
