#pragma once
// Writes one finished tile of the map: outlier filter, ENU -> projected CRS, then the LAS, Draco
// and OpenVDB files, and the tile's entry of map.json.
#include <filesystem>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "georef/georeference.h"
#include "mapping/outlier_filter.h"
#include "mapping/tiled_accumulator.h"

namespace metroloc {

// How point times become LAS GPS times: t_gps = t_s + offset_s, of that kind.
struct GpsTimeBase {
  bool adjusted_standard = true;  // LAS global encoding bit 0; false: the recording's own clock (week time bit)
  double offset_s = 0.0;
  std::string description;
};
// Unix stamps (after 1980) become adjusted standard GPS time (Unix - 315964800 + 18 leap seconds
// - 1e9); smaller stamps (a sensor clock) are kept as they are.
GpsTimeBase gpsTimeBaseFor(double t_first_s);

struct TileWriterConfig {
  std::filesystem::path tiles_dir;    // export.tmp/tiles
  std::set<std::string> formats;      // las, draco, vdb
  double leaf_m = 0.02;
  mapping::OutlierFilterConfig filter;
  double draco_max_error_m = 0.001;
  int draco_compression_level = 7;
  double vdb_point_voxel_m = 0.2;
  GpsTimeBase gps_time;
  std::string crs_spec;               // export.crs as given
  bool colour = false;                // the points carry camera colour: LAS format 7, Draco COLOR, VDB Cd
};

struct TileTotals {
  std::uint64_t points_in = 0, voxels = 0, removed_radius = 0, removed_statistical = 0, written = 0, core = 0, coloured = 0;
  double filter_s = 0.0, georef_s = 0.0, write_s = 0.0;
};

// Filters `tile`'s voxels, writes its files and returns its map.json entry (file digests
// included). Adds to `totals`.
nlohmann::json writeTile(mapping::FinishedTile& tile, int tile_count, const georef::Georeference& geo,
                         const TileWriterConfig& config, TileTotals& totals);

}  // namespace metroloc
