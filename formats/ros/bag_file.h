#pragma once
// The record structure of a ROS1 bag file (format 2.0), checked before rosbag opens it, so that a
// truncated or damaged file is reported with the byte offset where it breaks rather than as a
// bare "error reading from file".
#include <cstdint>
#include <filesystem>

namespace metroloc {

struct BagFileSummary {
  std::uint64_t bytes = 0;
  std::uint64_t index_pos = 0;  // where the connection and chunk index records begin
  std::uint32_t connection_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t records = 0;    // top-level records walked (bag header, chunks, index records)
};

// Walks every top-level record of `bag` (each: u32 header length, header, u32 data length, data)
// and checks that the file is a ROS1 bag 2.0, that no record runs past the end of the file, that
// the bag is indexed, and that the index lies inside the file. Throws InputError naming the file
// and the byte offset otherwise.
BagFileSummary checkBagFile(const std::filesystem::path& bag);

}  // namespace metroloc
