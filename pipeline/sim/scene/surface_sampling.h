#pragma once
// Points spread uniformly over the true surfaces of a chunk (area-weighted), for measuring how
// completely a map covers the scene. Deterministic in (chunk, density, seed).
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sim/scene/scene_chunk.h"

namespace metroloc::sim {

struct SurfaceSample {
  Eigen::Vector3d point_world;
  SurfaceTag tag;
};

// About density_per_m2 points per square metre of every triangle (the fractional part of each
// triangle's expected count drawn at random), uniform within each triangle.
std::vector<SurfaceSample> sampleSurfaces(const SceneChunk& chunk, double density_per_m2, std::uint64_t seed);

// The total area of the chunk's triangles, square metres.
double surfaceArea(const SceneChunk& chunk);

}  // namespace metroloc::sim
