#pragma once
// Writes an OpenVDB file (.vdb) of a voxel map: a float grid "density" (points per voxel, each
// voxel of the map an active voxel) at the map's voxel size, and a point data grid "points" with
// one point per map voxel and its attributes, both with the same linear transform (index ->
// world metres; a voxel's centre at (ijk + 0.5) * voxel size) and the georeferencing as grid
// metadata. OpenVDB's headers stay in vdb_writer.cpp.
//
// Written as `path`.partial and renamed when complete; failures throw std::runtime_error naming
// the file and leave nothing at `path`.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace metroloc {

struct VdbMap {
  double voxel_size_m = 0.02;
  // Density grid: the index of each voxel (floor(world / voxel_size)) and its value.
  std::vector<std::array<std::int32_t, 3>> ijk;
  std::vector<float> density;
  // Point data grid: world positions and per-point attributes (each empty or one per point).
  double point_voxel_size_m = 0.16;  // the point grid's voxels (about 64 map voxels each)
  std::vector<std::array<double, 3>> points;
  std::vector<float> intensity;
  std::vector<std::int32_t> count;
  std::vector<double> gps_time;
  std::vector<std::int32_t> classification;
  std::vector<std::array<float, 3>> colour;  // "Cd": linear 0..1 of the 8-bit camera colour (r, g, b)
  std::vector<std::int32_t> coloured;        // "coloured": 1 where a camera saw the point, else 0 (Cd 0)
  // Metadata on both grids.
  std::map<std::string, std::string> string_metadata;
  std::map<std::string, double> double_metadata;
};

// Throws std::invalid_argument for sizes that do not match, std::runtime_error on failure.
void writeVdbMap(const std::filesystem::path& path, const VdbMap& map);

}  // namespace metroloc
