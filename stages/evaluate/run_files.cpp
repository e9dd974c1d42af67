#include "run_files.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {

GeorefFile readGeorefFile(const fs::path& file) {
  const nlohmann::json doc = readJsonFile(file);
  GeorefFile g;
  g.origin.lat_deg = jsonNumber(doc, "lat_deg", file);
  g.origin.lon_deg = jsonNumber(doc, "lon_deg", file);
  g.origin.h_m = jsonNumber(doc, "h_m", file);
  if (std::abs(g.origin.lat_deg) > 90.0) throw InputError(file.string() + ": lat_deg: beyond +-90");
  if (std::abs(g.origin.lon_deg) > 180.0) throw InputError(file.string() + ": lon_deg: beyond +-180");
  if (doc.contains("georeferenced")) {
    if (!doc["georeferenced"].is_boolean()) throw InputError(file.string() + ": georeferenced: not true or false");
    g.georeferenced = doc["georeferenced"].get<bool>();
  }
  return g;
}

evaluation::TrackChainage readTrackTable(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::vector<double> s;
  std::vector<Eigen::Vector3d> p;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    double c, x, y, z;
    if (!(row >> c >> x >> y >> z) || !std::isfinite(c) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
      throw InputError(fmt::format("{}:{}: chainage_m x_m y_m z_m: not four numbers", file.string(), n));
    if (!s.empty() && !(c > s.back())) throw InputError(fmt::format("{}:{}: chainage_m: not increasing", file.string(), n));
    s.push_back(c);
    p.emplace_back(x, y, z);
  }
  if (s.size() < 2) throw InputError(file.string() + ": fewer than two rows");
  return evaluation::TrackChainage(std::move(s), std::move(p));
}

LidarLabelsFile::LidarLabelsFile(const fs::path& file) : file_(file) {
  f_ = std::fopen(file.c_str(), "rb");
  if (!f_) throw InputError(file.string() + ": cannot open");
  const std::uint64_t size = fs::file_size(file);
  std::uint64_t pos = 0;
  while (pos < size) {
    double t0;
    std::uint32_t n;
    if (size - pos < 12 || std::fseek(f_, static_cast<long>(pos), SEEK_SET) != 0 || std::fread(&t0, 8, 1, f_) != 1 ||
        std::fread(&n, 4, 1, f_) != 1)
      throw InputError(fmt::format("{}: frame {}: truncated header at byte {}", file.string(), t0_s_.size(), pos));
    if (size - pos - 12 < n) throw InputError(fmt::format("{}: frame {}: {} labels, the file ends first", file.string(), t0_s_.size(), n));
    if (!std::isfinite(t0) || (!t0_s_.empty() && !(t0 > t0_s_.back())))
      throw InputError(fmt::format("{}: frame {}: t0 {} not after the previous frame's", file.string(), t0_s_.size(), t0));
    t0_s_.push_back(t0);
    count_.push_back(n);
    offset_.push_back(pos + 12);
    pos += 12 + n;
  }
}

LidarLabelsFile::~LidarLabelsFile() {
  if (f_) std::fclose(f_);
}

long long LidarLabelsFile::frameAt(double t_s, double tolerance_s) const {
  const auto it = std::lower_bound(t0_s_.begin(), t0_s_.end(), t_s - tolerance_s);
  if (it == t0_s_.end() || *it > t_s + tolerance_s) return -1;
  return it - t0_s_.begin();
}

std::vector<std::uint8_t> LidarLabelsFile::labels(std::size_t frame) {
  std::vector<std::uint8_t> out(count_[frame]);
  if (std::fseek(f_, static_cast<long>(offset_[frame]), SEEK_SET) != 0 || std::fread(out.data(), 1, out.size(), f_) != out.size())
    throw InputError(fmt::format("{}: frame {}: cannot read its labels", file_.string(), frame));
  return out;
}

DegeneracyColumns readDegeneracyColumns(const fs::path& file) {
  const nlohmann::json doc = readJsonFile(file);
  if (!doc.is_object() || !doc.contains("columns") || !doc["columns"].is_object())
    throw InputError(file.string() + ": columns: missing or not an object");
  const auto& c = doc["columns"];
  for (const char* name : {"t_s", "degenerate"})
    if (!c.contains(name) || !c[name].is_array()) throw InputError(file.string() + ": columns." + name + ": missing or not an array");
  const auto& t = c["t_s"];
  const auto& d = c["degenerate"];
  if (t.size() != d.size())
    throw InputError(fmt::format("{}: columns.degenerate: {} values, columns.t_s has {}", file.string(), d.size(), t.size()));
  DegeneracyColumns out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!t[i].is_number()) throw InputError(fmt::format("{}: columns.t_s[{}]: not a number", file.string(), i));
    if (!d[i].is_boolean() && !d[i].is_number()) throw InputError(fmt::format("{}: columns.degenerate[{}]: not a flag", file.string(), i));
    out.t_s.push_back(t[i].get<double>());
    out.degenerate.push_back(d[i].is_boolean() ? d[i].get<bool>() : d[i].get<double>() != 0.0);
  }
  return out;
}

}  // namespace metroloc
