#include "formats/ros/compressed_image.h"

#include <algorithm>

namespace metroloc {

namespace {

std::uint32_t be16(const std::uint8_t* p) { return (std::uint32_t{p[0]} << 8) | p[1]; }
std::uint32_t be32(const std::uint8_t* p) { return (be16(p) << 16) | be16(p + 2); }

std::optional<CompressedImageInfo> probeJpeg(const std::uint8_t* d, std::size_t n) {
  std::size_t pos = 2;  // after SOI (FF D8)
  while (pos + 4 <= n) {
    if (d[pos] != 0xFF) return std::nullopt;
    const std::uint8_t marker = d[pos + 1];
    if (marker == 0xFF) {  // fill byte
      ++pos;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      pos += 2;
      continue;
    }
    const std::uint32_t len = be16(d + pos + 2);
    if (len < 2) return std::nullopt;
    // Start of frame: SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (pos + 9 > n || len < 7) return std::nullopt;
      CompressedImageInfo info;
      info.encoding = ImageEncoding::kJpeg;
      info.height = be16(d + pos + 5);
      info.width = be16(d + pos + 7);
      return info;
    }
    if (marker == 0xDA || marker == 0xD9) return std::nullopt;  // scan data or end before a frame header
    pos += 2 + len;
  }
  return std::nullopt;
}

}  // namespace

std::optional<CompressedImageInfo> probeCompressedImage(const std::uint8_t* d, std::size_t n) {
  if (n >= 4 && d[0] == 0xFF && d[1] == 0xD8 && d[2] == 0xFF) return probeJpeg(d, n);
  static const std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (n >= 24 && std::equal(kPngSignature, kPngSignature + 8, d) && d[12] == 'I' && d[13] == 'H' && d[14] == 'D' &&
      d[15] == 'R') {
    CompressedImageInfo info;
    info.encoding = ImageEncoding::kPng;
    info.width = be32(d + 16);
    info.height = be32(d + 20);
    return info;
  }
  return std::nullopt;
}

}  // namespace metroloc
