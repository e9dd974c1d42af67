#pragma once
// Writes a Draco point cloud (.drc): positions as float32 in a local frame (Draco has no doubles
// for attributes), quantized, with named generic attributes, and the georeferencing (the local
// frame's origin in the CRS, the CRS's WKT, ...) as the file's metadata entries. Draco headers
// stay in draco_writer.cpp.
//
// The file is written as `path`.partial and renamed to `path` when complete; a failure throws
// std::runtime_error naming the file and leaves nothing at `path`.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace metroloc {

struct DracoPointCloud {
  std::vector<float> xyz;                  // 3 per point, metres in the local frame
  std::vector<std::uint16_t> intensity;    // empty or one per point ("intensity")
  std::vector<std::uint8_t> rgb;           // empty or 3 per point (COLOR attribute)
  std::vector<std::uint8_t> classification;  // empty or one per point ("classification", ASPRS classes)
  std::size_t size() const { return xyz.size() / 3; }
};

struct DracoWriteOptions {
  int position_bits = 16;     // quantization of positions over the cloud's extent (1..30)
  int compression_level = 7;  // 0 (fastest) .. 10 (smallest): Draco's speed 10 - level
  std::map<std::string, std::string> string_metadata;
  std::map<std::string, double> double_metadata;
};

// The fewest position bits (at most 30) for which Draco's quantization error over an extent of
// `extent_m` (the largest side of the bounding box) plus float32 rounding at `max_abs_m` stays
// below `max_error_m`. Throws std::invalid_argument when even 30 bits do not reach it.
int dracoPositionBitsFor(double extent_m, double max_abs_m, double max_error_m);

// Throws std::invalid_argument for attribute sizes that do not match, std::runtime_error on an
// encoding or write failure.
void writeDracoPointCloud(const std::filesystem::path& path, const DracoPointCloud& cloud, const DracoWriteOptions& options);

}  // namespace metroloc
