#include "sim/scene/mesh_builder.h"

namespace metroloc::sim {

std::uint32_t MeshBuilder::vertex(const Eigen::Vector3d& p) {
  chunk_.vertices.push_back((p - chunk_.origin_world).cast<float>());
  chunk_.bounds_world.extend(p);
  return static_cast<std::uint32_t>(chunk_.vertices.size() - 1);
}

void MeshBuilder::triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                           const SurfaceTag& tag) {
  constexpr double kMinArea2_m2 = 1e-12;  // drop degenerate triangles (twice the area, squared)
  if ((b - a).cross(c - a).squaredNorm() < kMinArea2_m2) return;
  chunk_.triangles.push_back({vertex(a), vertex(b), vertex(c)});
  chunk_.tags.push_back(tag);
}

void MeshBuilder::quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                       const Eigen::Vector3d& d, const SurfaceTag& tag) {
  triangle(a, b, c, tag);
  triangle(a, c, d, tag);
}

void MeshBuilder::box(const Eigen::Isometry3d& T, const Eigen::Vector3d& h, const SurfaceTag& tag, bool with_bottom) {
  auto p = [&](double sx, double sy, double sz) { return T * Eigen::Vector3d(sx * h.x(), sy * h.y(), sz * h.z()); };
  quad(p(-1, -1, 1), p(1, -1, 1), p(1, 1, 1), p(-1, 1, 1), tag);      // top
  quad(p(-1, -1, -1), p(1, -1, -1), p(1, -1, 1), p(-1, -1, 1), tag);  // -y
  quad(p(-1, 1, -1), p(-1, 1, 1), p(1, 1, 1), p(1, 1, -1), tag);      // +y
  quad(p(-1, -1, -1), p(-1, -1, 1), p(-1, 1, 1), p(-1, 1, -1), tag);  // -x
  quad(p(1, -1, -1), p(1, 1, -1), p(1, 1, 1), p(1, -1, 1), tag);      // +x
  if (with_bottom) quad(p(-1, -1, -1), p(-1, 1, -1), p(1, 1, -1), p(1, -1, -1), tag);
}

void MeshBuilder::sweep(const std::vector<Eigen::Isometry3d>& frames, const std::vector<Eigen::Vector2d>& profile,
                        bool closed, const SurfaceTag& tag) {
  if (frames.size() < 2 || profile.size() < 2) return;
  const std::size_t n = profile.size();
  const std::size_t segments = closed ? n : n - 1;
  std::vector<Eigen::Vector3d> prev(n), next(n);
  for (std::size_t j = 0; j < n; ++j) prev[j] = frames[0] * Eigen::Vector3d(0.0, profile[j].x(), profile[j].y());
  for (std::size_t i = 1; i < frames.size(); ++i) {
    for (std::size_t j = 0; j < n; ++j) next[j] = frames[i] * Eigen::Vector3d(0.0, profile[j].x(), profile[j].y());
    for (std::size_t j = 0; j < segments; ++j) {
      const std::size_t k = (j + 1) % n;
      quad(prev[j], next[j], next[k], prev[k], tag);
    }
    std::swap(prev, next);
  }
}

void MeshBuilder::plate(const Eigen::Isometry3d& T, double width_m, double height_m, Material material,
                        const SurfaceTag& back_tag, DecalKind kind, int number) {
  constexpr double kPlateThickness_m = 0.02;
  constexpr double kDecalLift_m = 0.002;  // the printed face sits just in front of the plate body
  box(T, Eigen::Vector3d(width_m / 2, height_m / 2, kPlateThickness_m / 2), back_tag, true);
  Decal decal;
  decal.u_world = T.linear().col(0);
  decal.v_world = T.linear().col(1);
  decal.width_m = width_m;
  decal.height_m = height_m;
  decal.kind = kind;
  decal.number = number;
  const double z = kPlateThickness_m / 2 + kDecalLift_m;
  decal.origin_world = T * Eigen::Vector3d(-width_m / 2, -height_m / 2, z);
  SurfaceTag front = back_tag;
  front.material = material;
  front.decal = static_cast<std::int16_t>(chunk_.decals.size());
  chunk_.decals.push_back(decal);
  auto p = [&](double x, double y) { return T * Eigen::Vector3d(x, y, z); };
  quad(p(-width_m / 2, -height_m / 2), p(width_m / 2, -height_m / 2), p(width_m / 2, height_m / 2),
       p(-width_m / 2, height_m / 2), front);
}

void MeshBuilder::light(const Eigen::Vector3d& position_world, double intensity_cd) {
  chunk_.lights.push_back({position_world, intensity_cd});
}

}  // namespace metroloc::sim
