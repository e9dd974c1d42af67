#pragma once
// One chunk of the scene: the triangle meshes, decals and lights built for a stretch of chainage
// [s_begin_m, s_end_m). Geometry of objects that start in the chunk may reach a little past its
// end (a lining ring, a lamp); bounds_world covers all of it. A chunk depends only on the spec,
// the track, the seed and its index, never on which other chunks exist, so any set of chunks
// assembles into the same scene.
#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene/scene_spec.h"
#include "sim/scene/surface.h"
#include "sim/track_geometry.h"

namespace metroloc::sim {

// A flat marking drawn on a surface by the camera: the rectangle origin + [0,1]*width*u +
// [0,1]*height*v, u to the right and v up as seen from the front.
enum class DecalKind : std::uint8_t {
  kNumberPlate = 0,  // black digits of `number` on the plate's own colour
  kExitSign = 1,     // a white arrow and bar on a dark (green) ground
  kNameBoard = 2,    // a station name board: a row of dark glyph blocks
};
struct Decal {
  Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d u_world = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v_world = Eigen::Vector3d::UnitZ();
  double width_m = 0.0;
  double height_m = 0.0;
  DecalKind kind = DecalKind::kNumberPlate;
  int number = 0;
};

// An isotropic point light (luminaire), luminous intensity in candela.
struct PointLight {
  Eigen::Vector3d position_world = Eigen::Vector3d::Zero();
  double intensity_cd = 0.0;
};

struct SceneChunk {
  int index = 0;
  double s_begin_m = 0.0;
  double s_end_m = 0.0;
  Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();  // vertices are stored relative to this
  std::vector<Eigen::Vector3f> vertices;                   // metres, relative to origin_world
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<SurfaceTag> tags;  // one per triangle
  std::vector<Decal> decals;
  std::vector<PointLight> lights;
  Eigen::AlignedBox3d bounds_world;

  Eigen::Vector3d vertexWorld(std::uint32_t i) const { return origin_world + vertices[i].cast<double>(); }
};

// Number of chunks that cover the line.
int chunkCount(const SceneSpec& spec, const TrackGeometry& track);
// The chunk holding chainage s (clamped to the line).
int chunkIndexAt(const SceneSpec& spec, const TrackGeometry& track, double chainage_m);

// Builds chunk `index` (0 .. chunkCount-1). Deterministic in (spec, track, seed, index).
SceneChunk buildSceneChunk(const SceneSpec& spec, const TrackGeometry& track, std::uint64_t seed, int index);

}  // namespace metroloc::sim
