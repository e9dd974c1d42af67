#include "formats/ros/bag_file.h"

#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "stagekit/errors.h"

namespace metroloc {

namespace {

constexpr char kVersionLine[] = "#ROSBAG V2.0\n";
constexpr std::size_t kVersionLineBytes = sizeof(kVersionLine) - 1;
constexpr std::uint8_t kOpBagHeader = 0x03;
// A record header longer than this is not a header but damage.
constexpr std::uint32_t kMaxHeaderBytes = 1u << 24;

std::uint32_t u32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// The value of field `name` in a record header, if present.
bool headerField(const std::vector<char>& header, const std::string& name, std::string& value) {
  std::size_t pos = 0;
  while (pos + 4 <= header.size()) {
    const std::uint32_t len = u32(header.data() + pos);
    pos += 4;
    if (len > header.size() - pos) return false;
    const std::string field(header.data() + pos, len);
    pos += len;
    const auto eq = field.find('=');
    if (eq != std::string::npos && field.compare(0, eq, name) == 0 && eq == name.size()) {
      value = field.substr(eq + 1);
      return true;
    }
  }
  return false;
}

}  // namespace

BagFileSummary checkBagFile(const std::filesystem::path& bag) {
  const std::string name = bag.string();
  std::ifstream in(bag, std::ios::binary);
  if (!in) throw InputError(name + ": cannot open");
  BagFileSummary s;
  std::error_code ec;
  s.bytes = std::filesystem::file_size(bag, ec);
  if (ec) throw InputError(name + ": cannot stat: " + ec.message());

  char version[kVersionLineBytes];
  if (!in.read(version, kVersionLineBytes) || std::memcmp(version, kVersionLine, kVersionLineBytes) != 0)
    throw InputError(name + ": byte 0: not a ROS1 bag 2.0 (no '#ROSBAG V2.0' line)");

  std::uint64_t pos = kVersionLineBytes;
  bool first = true, indexFound = false;
  while (pos < s.bytes) {
    if (pos == s.index_pos) indexFound = true;
    auto truncated = [&](std::uint64_t end) {
      return InputError(name + ": truncated at byte " + std::to_string(s.bytes) + ": the record at byte " +
                        std::to_string(pos) + " runs to byte " + std::to_string(end));
    };
    char len[4];
    if (pos + 4 > s.bytes) throw truncated(pos + 4);
    in.seekg(static_cast<std::streamoff>(pos));
    in.read(len, 4);
    const std::uint32_t headerBytes = u32(len);
    if (headerBytes > kMaxHeaderBytes)
      throw InputError(name + ": byte " + std::to_string(pos) + ": damaged record (header length " + std::to_string(headerBytes) + ")");
    if (pos + 8 + headerBytes > s.bytes) throw truncated(pos + 8 + headerBytes);
    std::vector<char> header;
    if (first) {
      header.resize(headerBytes);
      in.read(header.data(), headerBytes);
    } else {
      in.seekg(static_cast<std::streamoff>(pos + 4 + headerBytes));
    }
    in.read(len, 4);
    if (!in) throw InputError(name + ": byte " + std::to_string(pos) + ": read failed");
    const std::uint64_t end = pos + 8 + headerBytes + u32(len);
    if (end > s.bytes) throw truncated(end);
    if (first) {
      std::string op, indexPos, conns, chunks;
      if (!headerField(header, "op", op) || op.size() != 1 || static_cast<std::uint8_t>(op[0]) != kOpBagHeader)
        throw InputError(name + ": byte " + std::to_string(pos) + ": the first record is not a bag header");
      if (!headerField(header, "index_pos", indexPos) || indexPos.size() != 8 || !headerField(header, "conn_count", conns) ||
          conns.size() != 4 || !headerField(header, "chunk_count", chunks) || chunks.size() != 4)
        throw InputError(name + ": byte " + std::to_string(pos) + ": bag header lacks index_pos, conn_count or chunk_count");
      std::memcpy(&s.index_pos, indexPos.data(), 8);
      s.connection_count = u32(conns.data());
      s.chunk_count = u32(chunks.data());
      if (s.index_pos == 0)
        throw InputError(name + ": not indexed (bag header index_pos is 0: the recorder did not finish); run 'rosbag reindex'");
      if (s.index_pos >= s.bytes)
        throw InputError(name + ": truncated at byte " + std::to_string(s.bytes) + ": its index should start at byte " +
                         std::to_string(s.index_pos));
      first = false;
    }
    ++s.records;
    pos = end;
  }
  if (first) throw InputError(name + ": byte " + std::to_string(pos) + ": no bag header record");
  if (!indexFound)
    throw InputError(name + ": damaged: no record starts at the index position, byte " + std::to_string(s.index_pos));
  return s;
}

}  // namespace metroloc
