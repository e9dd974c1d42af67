#include "formats/trajectory/pose_trajectory.h"

#include <fstream>

#include "formats/trajectory/euroc.h"
#include "formats/trajectory/kitti.h"
#include "formats/trajectory/text_rows.h"
#include "formats/trajectory/tum.h"
#include "stagekit/errors.h"

namespace metroloc {

std::optional<TrajectoryFormat> trajectoryFormatFromName(const std::string& name) {
  if (name == "tum") return TrajectoryFormat::kTum;
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "euroc") return TrajectoryFormat::kEuroc;
  return std::nullopt;
}

const char* trajectoryFormatName(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum: return "tum";
    case TrajectoryFormat::kKitti: return "kitti";
    case TrajectoryFormat::kEuroc: return "euroc";
  }
  return "?";
}

TrajectoryFormat detectTrajectoryFormat(const std::filesystem::path& file) {
  if (file.extension() == ".csv") return TrajectoryFormat::kEuroc;
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot be opened");
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    std::size_t fields = 0;
    bool in_field = false;
    for (char c : line) {
      const bool space = c == ' ' || c == '\t' || c == '\r';
      if (!space && !in_field) ++fields;
      in_field = !space;
    }
    if (fields == 8) return TrajectoryFormat::kTum;
    if (fields == 12) return TrajectoryFormat::kKitti;
    throw InputError(text_rows::where(file, number) + std::to_string(fields) +
                     " columns: neither TUM (8) nor KITTI (12); name the format");
  }
  throw InputError(file.string() + ": no poses (an empty file)");
}

PoseTrajectory readTrajectory(const std::filesystem::path& file, TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum: return readTumTrajectory(file);
    case TrajectoryFormat::kKitti: return readKittiTrajectory(file);
    case TrajectoryFormat::kEuroc: return readEurocTrajectory(file);
  }
  throw InputError(file.string() + ": unknown trajectory format");
}

}  // namespace metroloc
