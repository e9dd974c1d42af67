#include "formats/trajectory/tum.h"

#include <charconv>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "formats/trajectory/row_checks.h"
#include "formats/trajectory/text_rows.h"
#include "stagekit/errors.h"

namespace metroloc {

PoseTrajectory readTumTrajectory(const std::filesystem::path& file) {
  static const char* const kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  PoseTrajectory trajectory;
  row_checks::StampOrder order;
  text_rows::forEachRow(file, ' ', [&](const text_rows::Row& row) {
    if (row.fields.size() != 8) {
      throw InputError(text_rows::where(file, row.line) + "expected 8 columns (timestamp tx ty tz qx qy qz qw), found " +
                       std::to_string(row.fields.size()));
    }
    double v[8];
    for (int k = 0; k < 8; ++k) v[k] = text_rows::parseFinite(row.fields[static_cast<std::size_t>(k)], file, row.line, kNames[k]);
    order.check(v[0], file, row.line);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = row_checks::rotationFromQuaternion(v[7], v[4], v[5], v[6], file, row.line);
    T.translation() << v[1], v[2], v[3];
    trajectory.stamps_s.push_back(v[0]);
    trajectory.T_world_body.push_back(T);
  });
  if (trajectory.size() == 0) throw InputError(file.string() + ": no poses (an empty TUM file)");
  return trajectory;
}

namespace {
void put(std::ostream& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.write(buf, r.ptr - buf);
}
}  // namespace

void writeTumTrajectory(std::ostream& out, const PoseTrajectory& trajectory) {
  if (trajectory.stamps_s.size() != trajectory.T_world_body.size()) {
    throw std::invalid_argument("TUM writer: every pose needs a timestamp");
  }
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Eigen::Isometry3d& T = trajectory.T_world_body[i];
    Eigen::Quaterniond q(T.linear());
    q.normalize();
    if (q.w() < 0.0) q.coeffs() = -q.coeffs();
    const double fields[8] = {trajectory.stamps_s[i], T.translation().x(), T.translation().y(), T.translation().z(),
                              q.x(), q.y(), q.z(), q.w()};
    for (int k = 0; k < 8; ++k) {
      if (k > 0) out << ' ';
      put(out, fields[k]);
    }
    out << '\n';
  }
}

void writeTumTrajectoryFile(const std::filesystem::path& file, const PoseTrajectory& trajectory) {
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp.string() + ": cannot be written");
    writeTumTrajectory(out, trajectory);
    out.flush();
    if (!out) {
      out.close();
      std::filesystem::remove(tmp);
      throw std::runtime_error(tmp.string() + ": write failed");
    }
  }
  std::filesystem::rename(tmp, file);
}

}  // namespace metroloc
