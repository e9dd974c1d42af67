#pragma once
// SceneWindow: the part of the scene the sensors can see now, ready for ray casting and nearest-
// surface queries. It holds the chunks that reach into a chainage range, builds new ones when the
// range moves on and drops those left behind, so a long line never holds all its geometry at once.
//
// Thread safety: the const queries (castRay, castPacket, nearestSurface, lightsNear) may run
// concurrently from any number of threads; prepare() must not run while any query does.
// Precision: geometry is held in single precision relative to a window origin near the loaded
// chunks, so results keep sub-millimetre accuracy anywhere on a long line.
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene/scene_chunk.h"
#include "sim/scene/scene_spec.h"
#include "sim/track_geometry.h"

namespace metroloc::sim {

struct RayHit {
  float distance_m = std::numeric_limits<float>::infinity();  // along the unit direction
  Eigen::Vector3f normal_world = Eigen::Vector3f::Zero();     // unit, facing the ray origin
  SurfaceTag tag;
  const Decal* decal = nullptr;  // valid until the next prepare()
  bool hit() const { return distance_m < std::numeric_limits<float>::infinity(); }
};

struct SurfacePoint {
  double distance_m = 0.0;
  Eigen::Vector3d closest_world = Eigen::Vector3d::Zero();
  SurfaceTag tag;
};

class SceneWindow {
 public:
  static constexpr int kPacketSize = 16;
  // Objects may reach this far past the end of the chunk that holds them (a lining ring, a lamp),
  // so prepare() also keeps the chunk before s_min_m when it is this close.
  static constexpr double kChunkOverhang_m = 3.0;

  // Keeps a reference to `track`, which must outlive the window. Throws std::invalid_argument
  // when validateSceneSpec(spec) finds an error, std::runtime_error when Embree fails.
  SceneWindow(const SceneSpec& spec, const TrackGeometry& track, std::uint64_t seed);
  ~SceneWindow();
  SceneWindow(const SceneWindow&) = delete;
  SceneWindow& operator=(const SceneWindow&) = delete;

  // Loads every chunk that reaches into [s_min_m, s_max_m] (building the missing ones in
  // parallel) and drops all others.
  void prepare(double s_min_m, double s_max_m);

  // The nearest hit within max_distance_m of the origin, or no hit. direction_world is unit.
  RayHit castRay(const Eigen::Vector3d& origin_world, const Eigen::Vector3f& direction_world,
                 float max_distance_m) const;
  // Up to kPacketSize rays at once (coherent rays, `coherent` = true, are fastest). Gives the same
  // results as castRay ray by ray.
  void castPacket(const Eigen::Vector3d* origins_world, const Eigen::Vector3f* directions_world, int count,
                  float max_distance_m, RayHit* hits, bool coherent) const;

  // The nearest point of any loaded surface within max_radius_m of p, or nothing.
  std::optional<SurfacePoint> nearestSurface(const Eigen::Vector3d& p_world, double max_radius_m) const;
  // Its distance, or +infinity when no surface is within max_radius_m.
  double distanceToSurface(const Eigen::Vector3d& p_world, double max_radius_m) const;

  // Luminaires of the loaded chunks within radius_m of p, nearest first, at most max_count.
  std::vector<PointLight> lightsNear(const Eigen::Vector3d& p_world, double radius_m, std::size_t max_count) const;

  const SceneSpec& spec() const;
  const TrackGeometry& track() const;
  std::vector<int> loadedChunks() const;
  const SceneChunk* chunk(int index) const;  // nullptr unless loaded
  std::size_t triangleCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace metroloc::sim
