#include "formats/odometry/feature_records.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <stdexcept>

#include "stagekit/errors.h"

namespace metroloc {

namespace {
constexpr char kFeatMagic[8] = {'M', 'L', 'F', 'E', 'A', 'T', '2', 0};
constexpr char kFeatMagicV1[8] = {'M', 'L', 'F', 'E', 'A', 'T', '1', 0};
constexpr char kRailMagic[8] = {'M', 'L', 'R', 'A', 'I', 'L', '1', 0};

std::FILE* openOut(const std::filesystem::path& p, const char* magic) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f || std::fwrite(magic, 1, 8, f) != 8) throw std::runtime_error(p.string() + ": cannot write");
  return f;
}
void put(std::FILE* f, const void* d, std::size_t n, const std::filesystem::path& p) {
  if (n && std::fwrite(d, 1, n, f) != n) throw std::runtime_error(p.string() + ": write failed (disk full?)");
}
void closeOut(std::FILE*& f, const std::filesystem::path& p) {
  if (!f) return;
  const bool ok = std::fflush(f) == 0 && std::fclose(f) == 0;
  f = nullptr;
  if (!ok) throw std::runtime_error(p.string() + ": write failed on close");
}
}  // namespace

FeatureFileWriter::FeatureFileWriter(const std::filesystem::path& file) : file_(file), f_(openOut(file, kFeatMagic)) {}
FeatureFileWriter::~FeatureFileWriter() {
  if (f_) std::fclose(f_);
}
void FeatureFileWriter::write(const FeatureFrameHeader& h, const std::vector<FeatureRecord>& r) {
  FeatureFrameHeader hh = h;
  hh.count = static_cast<std::uint32_t>(r.size());
  put(f_, &hh, sizeof hh, file_);
  put(f_, r.data(), r.size() * sizeof(FeatureRecord), file_);
}
void FeatureFileWriter::close() { closeOut(f_, file_); }

RailPointsWriter::RailPointsWriter(const std::filesystem::path& file) : file_(file), f_(openOut(file, kRailMagic)) {}
RailPointsWriter::~RailPointsWriter() {
  if (f_) std::fclose(f_);
}
void RailPointsWriter::write(double t, std::uint32_t frame, const std::vector<std::uint32_t>& l,
                             const std::vector<std::uint32_t>& r) {
  const RailFrameHeader h{t, frame, static_cast<std::uint32_t>(l.size()), static_cast<std::uint32_t>(r.size()), 0};
  put(f_, &h, sizeof h, file_);
  put(f_, l.data(), l.size() * 4, file_);
  put(f_, r.data(), r.size() * 4, file_);
}
void RailPointsWriter::close() { closeOut(f_, file_); }

std::vector<FeatureFrame> readFeatureFile(const std::filesystem::path& file) {
  std::FILE* f = std::fopen(file.c_str(), "rb");
  if (!f) throw InputError(file.string() + ": cannot open");
  std::vector<FeatureFrame> out;
  char magic[8];
  const bool got = std::fread(magic, 1, 8, f) == 8;
  if (!got || std::memcmp(magic, kFeatMagic, 8) != 0) {
    std::fclose(f);
    if (got && std::memcmp(magic, kFeatMagicV1, 8) == 0)
      throw InputError(file.string() + ": MLFEAT1, written by an older metroloc-odometry without the de-skew motion "
                       "and point ages (MLFEAT2): rerun the odometry");
    throw InputError(file.string() + ": not a metroloc features file (magic)");
  }
  FeatureFrame fr;
  for (;;) {
    const std::size_t got = std::fread(&fr.header, 1, sizeof fr.header, f);
    if (got == 0) break;
    if (got < sizeof fr.header) {
      std::fclose(f);
      throw InputError(file.string() + ": truncated in frame " + std::to_string(out.size()) + " (header)");
    }
    fr.records.resize(fr.header.count);
    if (fr.header.count &&
        std::fread(fr.records.data(), sizeof(FeatureRecord), fr.header.count, f) != fr.header.count) {
      std::fclose(f);
      throw InputError(file.string() + ": truncated in frame " + std::to_string(out.size()) + " (records)");
    }
    out.push_back(fr);
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw InputError(file.string() + ": read error");
  return out;
}

std::vector<RailPointsFrame> readRailPointsFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open");
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() < 8 || std::memcmp(bytes.data(), kRailMagic, 8) != 0) throw InputError(file.string() + ": magic: not MLRAIL1");
  std::vector<RailPointsFrame> frames;
  std::size_t pos = 8;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 24) throw InputError(file.string() + ": frame " + std::to_string(frames.size()) + ": truncated header");
    RailPointsFrame f;
    std::memcpy(&f.t_start_s, &bytes[pos], 8);
    std::memcpy(&f.frame_index, &bytes[pos + 8], 4);
    std::memcpy(&f.n_left, &bytes[pos + 12], 4);
    std::memcpy(&f.n_right, &bytes[pos + 16], 4);
    pos += 24;
    const std::uint64_t n = std::uint64_t{f.n_left} + f.n_right;
    if ((bytes.size() - pos) / 4 < n)
      throw InputError(file.string() + ": frame " + std::to_string(frames.size()) + ": n_left + n_right " + std::to_string(n) + ": the file ends first");
    f.indices.resize(n);
    std::memcpy(f.indices.data(), &bytes[pos], 4 * n);
    pos += 4 * n;
    if (!std::isfinite(f.t_start_s)) throw InputError(file.string() + ": frame " + std::to_string(frames.size()) + ": t_start_s: not finite");
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace metroloc
