#include "map_tiles.h"

#include <algorithm>

#include <tbb/parallel_for.h>

#include "formats/las/las_reader.h"
#include "georef/georeference.h"
#include "run_files.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {

ExportedMap readExportedMap(const fs::path& dir, const evaluation::GeodeticOrigin& enu_origin) {
  const fs::path meta = dir / "map.json";
  if (!fs::is_regular_file(meta)) throw InputError(meta.string() + ": missing");
  const nlohmann::json doc = readJsonFile(meta);
  auto object = [&](const nlohmann::json& j, const char* key, const std::string& where) -> const nlohmann::json& {
    if (!j.contains(key) || !j[key].is_object()) throw InputError(meta.string() + ": " + where + key + ": missing or not an object");
    return j[key];
  };
  const nlohmann::json& o = object(object(doc, "frame", ""), "origin", "frame.");
  georef::GeodeticPoint origin;
  origin.lat_deg = jsonNumber(o, "lat_deg", meta.string() + ": frame.origin");
  origin.lon_deg = jsonNumber(o, "lon_deg", meta.string() + ": frame.origin");
  origin.h_m = jsonNumber(o, "h_m", meta.string() + ": frame.origin");
  const nlohmann::json& crs = object(doc, "crs", "");
  if (!crs.contains("spec") || !crs["spec"].is_string()) throw InputError(meta.string() + ": crs.spec: missing or not a string");
  georef::GeoreferenceOptions options;
  try {
    options.crs = georef::parseProjectedCrsSpec(crs["spec"].get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw InputError(meta.string() + ": crs.spec: " + e.what());
  }
  if (crs.contains("geoid")) {
    if (!crs["geoid"].is_string()) throw InputError(meta.string() + ": crs.geoid: not a string");
    options.vertical.geoid = crs["geoid"].get<std::string>();
  }
  std::optional<georef::Georeference> map_frame;
  try {
    map_frame.emplace(origin, options);
  } catch (const std::exception& e) {
    throw InputError(meta.string() + ": frame.origin and crs: " + e.what());
  }
  const georef::Georeference target({enu_origin.lat_deg, enu_origin.lon_deg, enu_origin.h_m});

  ExportedMap out;
  if (!doc.contains("tiles") || !doc["tiles"].is_array()) throw InputError(meta.string() + ": tiles: missing or not an array");
  for (std::size_t i = 0; i < doc["tiles"].size(); ++i) {
    const auto& t = doc["tiles"][i];
    const std::string where = "tiles[" + std::to_string(i) + "].files.las.path";
    if (!t.is_object() || !t.contains("files") || !t["files"].is_object()) throw InputError(meta.string() + ": tiles[" + std::to_string(i) + "].files: missing");
    if (!t["files"].contains("las")) continue;  // an empty tile, or a map without LAS
    const auto& las = t["files"]["las"];
    if (!las.is_object() || !las.contains("path") || !las["path"].is_string()) throw InputError(meta.string() + ": " + where + ": missing or not a string");
    const fs::path rel = las["path"].get<std::string>();
    if (rel.is_absolute() || rel.lexically_normal().string().rfind("..", 0) == 0)
      throw InputError(meta.string() + ": " + where + ": '" + rel.string() + "' is not inside export/");
    if (!fs::is_regular_file(dir / rel)) throw InputError((dir / rel).string() + ": missing (listed in map.json)");
    out.tiles.push_back(dir / rel);
  }
  std::vector<LasPoint> chunk;
  std::vector<std::uint32_t> keep;
  for (const auto& tile : out.tiles) {
    LasReader reader(tile);
    out.p_enu.reserve(out.p_enu.size() + reader.pointCount());
    while (reader.readChunk(chunk, 1 << 20) > 0) {
      keep.clear();
      for (std::size_t i = 0; i < chunk.size(); ++i)
        if (chunk[i].classification_flags & LasClassificationFlag::kOverlap) ++out.overlap_skipped;
        else keep.push_back(static_cast<std::uint32_t>(i));
      const std::size_t first = out.p_enu.size();
      out.p_enu.resize(first + keep.size());
      // Projected -> geodetic (the map's CRS and heights) -> the requested ENU.
      tbb::parallel_for(std::size_t(0), keep.size(), [&](std::size_t i) {
        const LasPoint& q = chunk[keep[i]];
        out.p_enu[first + i] = target.enuFromGeodetic(map_frame->geodeticFromProjected({q.x, q.y, q.z}));
      });
    }
  }
  return out;
}

}  // namespace metroloc
