#include "formats/draco/draco_writer.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <unistd.h>

#include <draco/compression/encode.h>
#include <draco/metadata/geometry_metadata.h>
#include <draco/point_cloud/point_cloud_builder.h>

namespace fs = std::filesystem;

namespace metroloc {

int dracoPositionBitsFor(double extent_m, double max_abs_m, double max_error_m) {
  const double float_error = std::ldexp(std::max(max_abs_m, 1e-30), -24);  // half a float32 ulp, at most
  for (int bits = 1; bits <= 30; ++bits) {
    const double step = extent_m / (std::ldexp(1.0, bits) - 1.0);
    if (0.5 * step + float_error < max_error_m) return bits;
  }
  throw std::invalid_argument("draco: no quantization of 30 bits or fewer keeps the position error below " +
                              std::to_string(max_error_m) + " m over " + std::to_string(extent_m) + " m");
}

void writeDracoPointCloud(const fs::path& path, const DracoPointCloud& cloud, const DracoWriteOptions& options) {
  const std::size_t n = cloud.size();
  if (cloud.xyz.size() != 3 * n) throw std::invalid_argument("draco: xyz is not 3 floats a point");
  if (!cloud.intensity.empty() && cloud.intensity.size() != n) throw std::invalid_argument("draco: intensity: one per point");
  if (!cloud.rgb.empty() && cloud.rgb.size() != 3 * n) throw std::invalid_argument("draco: rgb: 3 per point");
  if (!cloud.classification.empty() && cloud.classification.size() != n)
    throw std::invalid_argument("draco: classification: one per point");
  if (options.position_bits < 1 || options.position_bits > 30) throw std::invalid_argument("draco: position_bits must be 1..30");

  draco::PointCloudBuilder builder;
  builder.Start(static_cast<draco::PointIndex::ValueType>(n));
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  int inten = -1, rgb = -1, cls = -1;
  if (!cloud.intensity.empty()) inten = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT16);
  if (!cloud.rgb.empty()) rgb = builder.AddAttribute(draco::GeometryAttribute::COLOR, 3, draco::DT_UINT8);
  if (!cloud.classification.empty()) cls = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT8);
  if (n > 0) {
    builder.SetAttributeValuesForAllPoints(pos, cloud.xyz.data(), 3 * sizeof(float));
    if (inten >= 0) builder.SetAttributeValuesForAllPoints(inten, cloud.intensity.data(), sizeof(std::uint16_t));
    if (rgb >= 0) builder.SetAttributeValuesForAllPoints(rgb, cloud.rgb.data(), 3);
    if (cls >= 0) builder.SetAttributeValuesForAllPoints(cls, cloud.classification.data(), 1);
  }
  std::unique_ptr<draco::PointCloud> pc = builder.Finalize(false);
  if (!pc) throw std::runtime_error(path.string() + ": draco: building the point cloud failed");

  auto md = std::make_unique<draco::GeometryMetadata>();
  for (const auto& [k, v] : options.string_metadata) md->AddEntryString(k, v);
  for (const auto& [k, v] : options.double_metadata) md->AddEntryDouble(k, v);
  pc->AddMetadata(std::move(md));
  auto name = [&](int att, const char* text) {
    if (att < 0) return;
    auto am = std::make_unique<draco::AttributeMetadata>();
    am->AddEntryString("name", text);
    pc->AddAttributeMetadata(att, std::move(am));
  };
  name(pos, "position");
  name(inten, "intensity");
  name(rgb, "color");
  name(cls, "classification");

  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, options.position_bits);
  const int speed = std::clamp(10 - options.compression_level, 0, 10);
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buffer;
  const draco::Status st = encoder.EncodePointCloudToBuffer(*pc, &buffer);
  if (!st.ok()) throw std::runtime_error(path.string() + ": draco: encoding failed: " + st.error_msg_string());

  const fs::path partial = path.string() + ".partial";
  std::FILE* f = std::fopen(partial.c_str(), "wb");
  if (!f) throw std::runtime_error(partial.string() + ": cannot create: " + std::strerror(errno));
  const bool ok = std::fwrite(buffer.data(), 1, buffer.size(), f) == buffer.size() && std::fflush(f) == 0 && ::fsync(fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(partial.c_str());
    throw std::runtime_error(partial.string() + ": write failed: " + std::strerror(ok ? errno : err));
  }
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) {
    std::remove(partial.c_str());
    throw std::runtime_error(path.string() + ": rename failed: " + ec.message());
  }
}

}  // namespace metroloc
