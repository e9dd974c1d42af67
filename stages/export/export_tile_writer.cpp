#include "export_tile_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <tbb/parallel_for.h>

#include "formats/draco/draco_writer.h"
#include "formats/las/las_writer.h"
#include "formats/vdb/vdb_writer.h"
#include "stagekit/digest.h"

namespace fs = std::filesystem;

namespace metroloc {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

nlohmann::json vec(const std::array<double, 3>& a) { return nlohmann::json::array({a[0], a[1], a[2]}); }

nlohmann::json fileEntry(const fs::path& file, const fs::path& relative) {
  return {{"path", relative.generic_string()}, {"bytes", fs::file_size(file)}, {"sha256", sha256File(file)}};
}

std::uint8_t classOf(const mapping::MapVoxel& v) {
  return 2 * v.rail > v.count ? LasClass::kRail : LasClass::kUnclassified;
}

// 8-bit camera colour to LAS's 16 bits; a colour seen is at least 1, so that (0, 0, 0) means none.
std::uint16_t las16(std::uint8_t c) { return std::max<std::uint16_t>(std::uint16_t(c) * 257, 1); }

std::uint16_t intensityOf(const mapping::MapVoxel& v) {
  return static_cast<std::uint16_t>(std::clamp(std::lround(v.intensity), 0L, 65535L));
}

}  // namespace

GpsTimeBase gpsTimeBaseFor(double t_first_s) {
  GpsTimeBase b;
  if (t_first_s > 315964800.0) {
    b.adjusted_standard = true;
    b.offset_s = -315964800.0 + 18.0 - 1e9;
    b.description = "adjusted standard GPS time: recording stamps taken as Unix UTC, minus 315964800 s, plus 18 leap seconds, minus 1e9";
  } else {
    b.adjusted_standard = false;
    b.offset_s = 0.0;
    b.description = "the recording's own clock (stamps before 1980 as Unix time: not an absolute time), LAS week-time bit";
  }
  return b;
}

nlohmann::json writeTile(mapping::FinishedTile& tile, int tile_count, const georef::Georeference& geo,
                         const TileWriterConfig& config, TileTotals& totals) {
  auto& v = tile.voxels;
  const auto& r = tile.range;
  totals.points_in += tile.points;
  totals.voxels += v.size();

  // Outliers.
  auto t0 = Clock::now();
  const mapping::OutlierFilterResult filtered = mapping::filterOutliers(v, config.filter);
  totals.removed_radius += filtered.removed_radius;
  totals.removed_statistical += filtered.removed_statistical;
  totals.filter_s += since(t0);

  // Core or overlap, and the projected coordinates.
  t0 = Clock::now();
  const std::size_t n = v.size();
  std::vector<Eigen::Vector3d> projected(n);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) { projected[i] = geo.projectedFromEnu(v[i].p); });
  const double core_begin = r.index == 0 ? -INFINITY : r.begin_m;
  const double core_end = r.index + 1 == tile_count ? INFINITY : r.end_m;
  std::vector<std::uint8_t> core(n);
  std::size_t n_core = 0, n_coloured = 0;
  std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  std::array<double, 3> lo_enu = lo, hi_enu = hi;
  double t_first = INFINITY, t_last = -INFINITY;
  for (std::size_t i = 0; i < n; ++i) {
    core[i] = v[i].chainage_m >= core_begin && v[i].chainage_m < core_end;
    n_core += core[i];
    n_coloured += v[i].coloured;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], projected[i][a]), hi[a] = std::max(hi[a], projected[i][a]);
      lo_enu[a] = std::min(lo_enu[a], v[i].p[a]), hi_enu[a] = std::max(hi_enu[a], v[i].p[a]);
    }
    t_first = std::min(t_first, v[i].t_first_s), t_last = std::max(t_last, v[i].t_last_s);
  }
  totals.georef_s += since(t0);
  totals.written += n;
  totals.core += n_core;
  totals.coloured += n_coloured;

  char name[32];
  std::snprintf(name, sizeof name, "tile_%04d", r.index);
  nlohmann::json j = {{"name", name},
                      {"index", r.index},
                      {"chainage_m", {{"begin", r.begin_m}, {"end", r.end_m}, {"overlap", r.overlap_m}}},
                      {"input_points", tile.points},
                      {"voxels", filtered.input},
                      {"removed_radius", filtered.removed_radius},
                      {"removed_statistical", filtered.removed_statistical},
                      {"points", n},
                      {"core_points", n_core},
                      {"overlap_points", n - n_core},
                      {"coloured_points", n_coloured}};
  if (n == 0) {
    j["bounds"] = nullptr;
    j["bounds_enu"] = nullptr;
    j["time_s"] = nullptr;
    j["files"] = nlohmann::json::object();
    return j;
  }
  j["bounds"] = {{"min", vec(lo)}, {"max", vec(hi)}};
  j["bounds_enu"] = {{"min", vec(lo_enu)}, {"max", vec(hi_enu)}};
  j["time_s"] = {t_first, t_last};
  nlohmann::json files = nlohmann::json::object();
  t0 = Clock::now();
  const double gps = config.gps_time.offset_s;

  nlohmann::json las_entry, drc_entry, vdb_entry;
  auto write_las = [&] {
    if (config.formats.count("las")) {
      const fs::path file = config.tiles_dir / (std::string(name) + ".las");
      LasWriterOptions o;
      o.offset = lasOffsetBelow(lo);
      o.wkt = geo.wkt();
      o.gps_time_type =
          config.gps_time.adjusted_standard ? LasGpsTimeType::kAdjustedStandardGps : LasGpsTimeType::kWeekTime;
      o.system_identifier = "metroloc map";
      o.generating_software = "metroloc-export";
      o.rgb = config.colour;
      if (!lasExtentFits(lo, hi, o.scale, o.offset))
        throw std::runtime_error(file.string() + ": the tile does not fit LAS int32 records at 1 mm");
      LasWriter w(file, o);
      for (std::size_t i = 0; i < n; ++i) {
        LasPoint p;
        p.x = projected[i].x(), p.y = projected[i].y(), p.z = projected[i].z();
        p.intensity = intensityOf(v[i]);
        p.classification = classOf(v[i]);
        if (!core[i]) p.classification_flags = LasClassificationFlag::kOverlap;
        p.user_data = static_cast<std::uint8_t>(std::min<std::uint32_t>(v[i].count, 255));
        p.gps_time_s = v[i].t_first_s + gps;
        if (config.colour && v[i].coloured) p.rgb = {las16(v[i].rgb[0]), las16(v[i].rgb[1]), las16(v[i].rgb[2])};
        w.add(p);
      }
      w.close();
      las_entry = fileEntry(file, fs::path("tiles") / file.filename());
      las_entry["scale"] = vec(o.scale);
      las_entry["offset"] = vec(o.offset);
      las_entry["point_format"] = config.colour ? 7 : 6;
    }
  };

  auto write_draco = [&] {
    if (config.formats.count("draco")) {
      const fs::path file = config.tiles_dir / (std::string(name) + ".drc");
      const std::array<double, 3> origin{std::floor(lo[0]), std::floor(lo[1]), std::floor(lo[2])};
      DracoPointCloud c;
      c.xyz.resize(3 * n);
      c.intensity.resize(n);
      c.classification.resize(n);
      if (config.colour) c.rgb.resize(3 * n);
      double extent = 0, max_abs = 0;
      for (int a = 0; a < 3; ++a)
        extent = std::max(extent, hi[a] - lo[a]), max_abs = std::max(max_abs, hi[a] - origin[a]);
      for (std::size_t i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) c.xyz[3 * i + a] = static_cast<float>(projected[i][a] - origin[a]);
        c.intensity[i] = intensityOf(v[i]);
        c.classification[i] = classOf(v[i]);
        if (config.colour)
          for (int a = 0; a < 3; ++a) c.rgb[3 * i + a] = v[i].coloured ? std::max<std::uint8_t>(v[i].rgb[a], 1) : 0;
      }
      DracoWriteOptions o;
      // The bound per axis so that the 3-D error stays below draco_max_error_m.
    o.position_bits = dracoPositionBitsFor(extent, max_abs, config.draco_max_error_m / std::sqrt(3.0));
      o.compression_level = config.draco_compression_level;
      o.string_metadata = {{"crs_wkt", geo.wkt()},
                           {"crs_name", geo.crs().name},
                           {"tile", name},
                           {"frame", "projected CRS minus origin_x/y/z (metres)"}};
      o.double_metadata = {{"origin_x", origin[0]},
                           {"origin_y", origin[1]},
                           {"origin_z", origin[2]},
                           {"chainage_begin_m", r.begin_m},
                           {"chainage_end_m", r.end_m}};
      writeDracoPointCloud(file, c, o);
      drc_entry = fileEntry(file, fs::path("tiles") / file.filename());
      drc_entry["origin"] = vec(origin);
      drc_entry["position_bits"] = o.position_bits;
      drc_entry["max_error_m"] = config.draco_max_error_m;
    }
  };

  auto write_vdb = [&] {
    if (config.formats.count("vdb")) {
      const fs::path file = config.tiles_dir / (std::string(name) + ".vdb");
      VdbMap m;
      m.voxel_size_m = config.leaf_m;
      m.point_voxel_size_m = config.vdb_point_voxel_m;
      m.ijk.resize(n);
      m.density.resize(n);
      m.points.resize(n);
      m.intensity.resize(n);
      m.count.resize(n);
      m.gps_time.resize(n);
      m.classification.resize(n);
      if (config.colour) m.colour.resize(n), m.coloured.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) {
          m.ijk[i][a] = v[i].ijk[a];
          m.points[i][a] = v[i].p[a];
        }
        m.density[i] = static_cast<float>(v[i].count);
        m.intensity[i] = v[i].intensity;
        m.count[i] = static_cast<std::int32_t>(v[i].count);
        m.gps_time[i] = v[i].t_first_s + gps;
        m.classification[i] = classOf(v[i]);
        if (config.colour) {
          for (int a = 0; a < 3; ++a) m.colour[i][a] = v[i].rgb[a] / 255.0f;
          m.coloured[i] = v[i].coloured;
        }
      }
      const auto& o = geo.origin();
      m.string_metadata = {{"metroloc_frame", "ENU"},
                           {"metroloc_frame_description",
                            "world = local east-north-up metres at enu_origin "
                            "(WGS 84 latitude, longitude, ellipsoidal height)"},
                           {"projected_crs_wkt", geo.wkt()},
                           {"tile", name}};
      m.double_metadata = {{"enu_origin_lat_deg", o.lat_deg}, {"enu_origin_lon_deg", o.lon_deg},
                           {"enu_origin_h_m", o.h_m},         {"voxel_size_m", config.leaf_m},
                           {"chainage_begin_m", r.begin_m},   {"chainage_end_m", r.end_m}};
      writeVdbMap(file, m);
      vdb_entry = fileEntry(file, fs::path("tiles") / file.filename());
      vdb_entry["frame"] = "ENU";
      vdb_entry["grids"] = {"density", "points"};
    }
  };
  // One after the other: writing the three at the same time raised exp3-long-run's peak from
  // 3.72 GB to 3.95 GB (the encoders' buffers of the largest tiles together), too near the 4 GB
  // the issue allows (docs/BENCHMARKS.md).
  write_las();
  write_draco();
  write_vdb();
  if (!las_entry.is_null()) files["las"] = las_entry;
  if (!drc_entry.is_null()) files["drc"] = drc_entry;
  if (!vdb_entry.is_null()) files["vdb"] = vdb_entry;
  totals.write_s += since(t0);
  j["files"] = files;
  return j;
}

}  // namespace metroloc
