#include "sim/scene/surface_texture.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace metroloc::sim {

namespace {

constexpr float kCoarseScale = 12.0f;  // blotches are this many times the finest detail
constexpr float kFineWeight = 1.2f, kCoarseWeight = 0.8f;
constexpr float kInkAlbedo = 0.04f;        // black print
constexpr float kSignGroundAlbedo = 0.12f; // green ground of exit signs
constexpr float kSignMarkAlbedo = 0.85f;   // white marks on it

inline std::uint32_t hash3(std::int32_t x, std::int32_t y, std::int32_t z, std::uint32_t seed) {
  std::uint32_t h = seed ^ (static_cast<std::uint32_t>(x) * 0x8DA6B343u) ^ (static_cast<std::uint32_t>(y) * 0xD8163841u) ^
                    (static_cast<std::uint32_t>(z) * 0xCB1AB31Fu);
  h ^= h >> 16;
  h *= 0x7FEB352Du;
  h ^= h >> 15;
  h *= 0x846CA68Bu;
  h ^= h >> 16;
  return h;
}

// A cheaper lattice value for the noise (one multiply-xorshift round is enough for a texture).
inline float lattice(std::uint32_t hx, std::uint32_t hy, std::uint32_t hz) {
  std::uint32_t h = hx ^ hy ^ hz;
  h *= 0x27D4EB2Du;
  h ^= h >> 15;
  h *= 0x165667B1u;
  h ^= h >> 13;
  return static_cast<float>(h >> 8) * (1.0f / 16777216.0f);
}

// floor() without a library call (baseline x86-64 has no rounding instruction).
inline std::int64_t floorToInt(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return i - (static_cast<double>(i) > x);
}

// Trilinear value noise in [0, 1) at p (lattice spacing 1), smoothstep-weighted.
float valueNoise(const Eigen::Vector3d& p, std::uint32_t seed) {
  const std::int64_t ix = floorToInt(p.x()), iy = floorToInt(p.y()), iz = floorToInt(p.z());
  const double fx = static_cast<double>(ix), fy = static_cast<double>(iy), fz = static_cast<double>(iz);
  const auto x = static_cast<std::uint32_t>(ix), y = static_cast<std::uint32_t>(iy), z = static_cast<std::uint32_t>(iz);
  auto smooth = [](float t) { return t * t * (3.0f - 2.0f * t); };
  const float u = smooth(static_cast<float>(p.x() - fx)), v = smooth(static_cast<float>(p.y() - fy)),
              w = smooth(static_cast<float>(p.z() - fz));
  // Per-axis hashes of the two lattice planes on each axis.
  const std::uint32_t x0 = (x ^ seed) * 0x8DA6B343u, x1 = ((x + 1) ^ seed) * 0x8DA6B343u;
  const std::uint32_t y0 = y * 0xD8163841u, y1 = (y + 1) * 0xD8163841u;
  const std::uint32_t z0 = z * 0xCB1AB31Fu, z1 = (z + 1) * 0xCB1AB31Fu;
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  const float c00 = lerp(lattice(x0, y0, z0), lattice(x1, y0, z0), u);
  const float c10 = lerp(lattice(x0, y1, z0), lattice(x1, y1, z0), u);
  const float c01 = lerp(lattice(x0, y0, z1), lattice(x1, y0, z1), u);
  const float c11 = lerp(lattice(x0, y1, z1), lattice(x1, y1, z1), u);
  return lerp(lerp(c00, c10, v), lerp(c01, c11, v), w);
}

}  // namespace

// Weight of an octave of lattice size `scale` seen through a pixel footprint: 1 while the
// footprint is below half the lattice size, 0 from twice the lattice size on.
inline float octaveWeight(float footprint, float scale) {
  return std::clamp((2.0f - footprint / scale) / 1.5f, 0.0f, 1.0f);
}

float textureFactor(const MaterialProperties& m, const Eigen::Vector3d& p, std::uint32_t seed, float footprint_m) {
  if (m.texture_contrast <= 0.0f) return 1.0f;
  const double fine = 1.0 / m.texture_scale_m;
  float t = 0.0f;
  const float w_fine = octaveWeight(footprint_m, m.texture_scale_m);
  if (w_fine > 0.0f) t += w_fine * kFineWeight * (valueNoise(p * fine, seed) - 0.5f);
  const float w_coarse = octaveWeight(footprint_m, m.texture_scale_m * kCoarseScale);
  if (w_coarse > 0.0f) t += w_coarse * kCoarseWeight * (valueNoise(p * (fine / kCoarseScale), seed ^ 0x5bd1e995u) - 0.5f);
  return std::max(0.0f, 1.0f + m.texture_contrast * t);
}

bool sevenSegmentLit(int digit, double a, double b) {
  // Segments a..g as bits 0..6: top, upper right, lower right, bottom, lower left, upper left, middle.
  static const unsigned char kSegments[10] = {0x3F, 0x06, 0x5B, 0x4F, 0x66, 0x6D, 0x7D, 0x07, 0x7F, 0x6F};
  constexpr double kPad = 0.15, kVertical = 0.2, kHorizontal = 0.11;
  if (digit < 0 || digit > 9) return false;
  const unsigned s = kSegments[digit];
  const bool across = a >= kPad && a <= 1 - kPad;
  const bool left = a >= kPad && a <= kPad + kVertical, right = a >= 1 - kPad - kVertical && a <= 1 - kPad;
  const bool upper = b >= 0.5 && b <= 1, lower = b >= 0 && b <= 0.5;
  return ((s & 0x01) && across && b >= 1 - kHorizontal) || ((s & 0x02) && right && upper) ||
         ((s & 0x04) && right && lower) || ((s & 0x08) && across && b <= kHorizontal) ||
         ((s & 0x10) && left && lower) || ((s & 0x20) && left && upper) ||
         ((s & 0x40) && across && std::abs(b - 0.5) <= kHorizontal / 2);
}

float decalAlbedo(const Decal& d, const Eigen::Vector3d& p, float plate) {
  const Eigen::Vector3d q = p - d.origin_world;
  const double u = q.dot(d.u_world) / d.width_m, v = q.dot(d.v_world) / d.height_m;
  if (u < 0 || u > 1 || v < 0 || v > 1) return plate;
  constexpr double kMargin = 0.1;
  switch (d.kind) {
    case DecalKind::kNumberPlate: {
      const std::string digits = std::to_string(std::abs(d.number));
      const double cell = (1 - 2 * kMargin) / digits.size();
      const double a = (u - kMargin) / cell, b = (v - kMargin) / (1 - 2 * kMargin);
      if (a < 0 || b < 0 || b > 1 || a >= digits.size()) return plate;
      const int i = static_cast<int>(a);
      return sevenSegmentLit(digits[i] - '0', a - i, b) ? kInkAlbedo : plate;
    }
    case DecalKind::kExitSign: {
      const bool bar = v >= 0.4 && v <= 0.6 && u >= 0.15 && u <= 0.7;
      const bool head = u >= 0.6 && u <= 0.9 && std::abs(v - 0.5) <= (0.9 - u) * 1.2;
      return bar || head ? kSignMarkAlbedo : kSignGroundAlbedo;
    }
    case DecalKind::kNameBoard: {
      constexpr double kGlyph = 0.06, kGap = 0.03;
      const double x = (u - kMargin) / (kGlyph + kGap);
      if (x < 0 || u > 1 - kMargin) return plate;
      const int i = static_cast<int>(x);
      if (x - i > kGlyph / (kGlyph + kGap)) return plate;
      const std::uint32_t h = hash3(i, d.number, 17, 0x9E3779B9u);
      const double top = 0.7 + 0.1 * ((h >> 4) & 1), bottom = 0.3 - 0.1 * ((h >> 5) & 1);
      return ((h & 7) != 0 && v >= bottom && v <= top) ? kInkAlbedo : plate;
    }
  }
  return plate;
}

}  // namespace metroloc::sim
