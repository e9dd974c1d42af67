#pragma once
// What a sensor_msgs/CompressedImage holds, from the first bytes of its data: JPEG (the SOFn
// segment) or PNG (the IHDR chunk), and the image size. Nothing is decoded.
#include <cstddef>
#include <cstdint>
#include <optional>

#include "formats/ingest/records.h"

namespace metroloc {

struct CompressedImageInfo {
  ImageEncoding encoding = ImageEncoding::kJpeg;
  std::uint32_t width = 0, height = 0;
};

// nullopt if the bytes are neither a JPEG with a frame header nor a PNG with an IHDR chunk.
std::optional<CompressedImageInfo> probeCompressedImage(const std::uint8_t* data, std::size_t size);

}  // namespace metroloc
