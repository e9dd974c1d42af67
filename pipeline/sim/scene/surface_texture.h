#pragma once
// Procedural surface appearance for the camera: a solid (3D) value-noise texture per material
// (concrete mottling, ballast grain, grass), and the marks printed by decals (hectometre and sign
// numbers in seven-segment digits, exit arrows, name board glyphs).
#include <cstdint>

#include <Eigen/Core>

#include "sim/scene/scene_chunk.h"
#include "sim/scene/surface.h"

namespace metroloc::sim {

// Multiplier of the material's albedo at a world point: 1 +- texture_contrast, never below 0.
// footprint_m is the size of the surface patch one pixel sees: detail much finer than that is
// faded out (as a lens and pixel average it) instead of aliasing into flicker.
float textureFactor(const MaterialProperties& material, const Eigen::Vector3d& p_world, std::uint32_t seed,
                    float footprint_m);

// The albedo of a decal at a world point on it, given the plate's own albedo.
float decalAlbedo(const Decal& decal, const Eigen::Vector3d& p_world, float plate_albedo);

// Seven-segment coverage: true when (a, b) in [0,1]^2 (b up) lies on a lit segment of `digit`.
bool sevenSegmentLit(int digit, double a, double b);

}  // namespace metroloc::sim
