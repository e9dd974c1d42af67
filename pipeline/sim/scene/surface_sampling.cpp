#include "sim/scene/surface_sampling.h"

#include <cmath>

#include "sim/scene/counter_rng.h"

namespace metroloc::sim {

namespace {
double area(const SceneChunk& c, const std::array<std::uint32_t, 3>& t) {
  const Eigen::Vector3d a = c.vertices[t[0]].cast<double>();
  return 0.5 * (c.vertices[t[1]].cast<double>() - a).cross(c.vertices[t[2]].cast<double>() - a).norm();
}
}  // namespace

double surfaceArea(const SceneChunk& chunk) {
  double total = 0.0;
  for (const auto& t : chunk.triangles) total += area(chunk, t);
  return total;
}

std::vector<SurfaceSample> sampleSurfaces(const SceneChunk& chunk, double density_per_m2, std::uint64_t seed) {
  std::vector<SurfaceSample> out;
  const std::uint64_t key = counterHash(seed, RngStream::kSurfaceSample, static_cast<std::uint64_t>(chunk.index));
  for (std::size_t i = 0; i < chunk.triangles.size(); ++i) {
    const auto& t = chunk.triangles[i];
    const double expected = area(chunk, t) * density_per_m2;
    const int n = static_cast<int>(expected) + (uniform01(mix64(key ^ (3 * i))) < expected - std::floor(expected));
    const Eigen::Vector3d a = chunk.vertexWorld(t[0]), b = chunk.vertexWorld(t[1]), c = chunk.vertexWorld(t[2]);
    for (int k = 0; k < n; ++k) {
      // Uniform on the triangle: fold the unit square onto it.
      const std::uint64_t h = mix64(key ^ (3 * i + 1) ^ (static_cast<std::uint64_t>(k) << 40));
      double u = uniform01(h), v = uniform01(mix64(h));
      if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
      }
      out.push_back({a + u * (b - a) + v * (c - a), chunk.tags[i]});
    }
  }
  return out;
}

}  // namespace metroloc::sim
