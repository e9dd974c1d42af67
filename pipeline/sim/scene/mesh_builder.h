#pragma once
// Appends world-frame primitives to a SceneChunk: triangles, quads, boxes, swept profiles, plates.
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/scene/scene_chunk.h"

namespace metroloc::sim {

class MeshBuilder {
 public:
  explicit MeshBuilder(SceneChunk& chunk) : chunk_(chunk) {}

  void triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const SurfaceTag& tag);
  // A planar (or nearly) quad a-b-c-d in order around its edge.
  void quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d,
            const SurfaceTag& tag);
  // The box T_world_box * [-half, half]; the bottom face (-z) is left out unless `with_bottom`.
  void box(const Eigen::Isometry3d& T_world_box, const Eigen::Vector3d& half_m, const SurfaceTag& tag,
           bool with_bottom = false);
  // A profile of (y, z) points, placed in the x = 0 plane of every frame and joined between
  // consecutive frames (a closed profile also joins its last point to its first).
  void sweep(const std::vector<Eigen::Isometry3d>& frames, const std::vector<Eigen::Vector2d>& profile_yz, bool closed,
             const SurfaceTag& tag);
  // A thin sign plate centred at the origin of T_world_plate, facing its +z axis (x right, y up as
  // seen from the front), with a decal on the front face.
  void plate(const Eigen::Isometry3d& T_world_plate, double width_m, double height_m, Material material,
             const SurfaceTag& back_tag, DecalKind kind, int number);
  void light(const Eigen::Vector3d& position_world, double intensity_cd);

  SceneChunk& chunk() { return chunk_; }

 private:
  std::uint32_t vertex(const Eigen::Vector3d& p);
  SceneChunk& chunk_;
};

}  // namespace metroloc::sim
