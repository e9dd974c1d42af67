#pragma once
// The exported map read back for evaluation: export/map.json (the map's ENU origin, its projected
// CRS, its tiles) and the LAS 1.4 tiles it lists (export/tiles/<tile>.las), every point converted
// from the projected CRS into a given ENU frame (the truth's) through geodetic coordinates
// (pipeline/georef). Points a tile holds only as overlap with its neighbour (the LAS overlap
// classification flag) are skipped: each map point is counted once.
//
// export/map.json, as read here (output_schema/export_map.schema.json): "frame": {"origin":
// {"lat_deg", "lon_deg", "h_m"}} (WGS 84, ellipsoidal), "crs": {"spec": the export.crs text the map
// was written in ("utm", "utm:50N", "tm:..."), "geoid": the geoid model of the heights ("":
// ellipsoidal)}, "tiles": [{"files": {"las": {"path": relative to export/}}}].
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "evaluation/enu_conversion.h"

namespace metroloc {

struct ExportedMap {
  std::vector<std::filesystem::path> tiles;   // the LAS tiles of map.json, in its order
  std::vector<Eigen::Vector3d> p_enu;         // every point (overlap copies skipped), in the requested ENU frame
  std::size_t overlap_skipped = 0;            // points skipped as a neighbour tile's overlap
};

// Throws InputError naming the file and field for a bad map.json or tile; ConfigError-free.
ExportedMap readExportedMap(const std::filesystem::path& export_dir, const evaluation::GeodeticOrigin& enu_origin);

}  // namespace metroloc
