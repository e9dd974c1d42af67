// Cut-and-cover rectangular tunnel: walls and ceiling cast in bays with dark construction joints
// between them, and the slab floor.
#include <algorithm>
#include <cmath>

#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

void buildBoxTunnel(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const BoxTunnelSpec& box = c.spec.box;
  const SectionKind zone = SectionKind::kBoxTunnel;
  const double zf = slabTopZ(c.spec.track), w = box.inner_width_m / 2, h = box.ceiling_height_m;
  const std::vector<Eigen::Vector2d> shell = {{-w, zf}, {-w, h}, {w, h}, {w, zf}};
  const SurfaceTag concrete = tagOf(Material::kConcrete, SurfaceLabel::kWall, zone);
  const SurfaceTag joint = tagOf(Material::kJointSealant, SurfaceLabel::kWall, zone);

  // Cut [s0, s1) at the joint edges; each piece is bay concrete or joint.
  std::vector<std::pair<double, bool>> cuts = {{s0, false}};  // (start, is joint)
  const double half_joint = box.construction_joint_width_m / 2;
  if (half_joint > 0.0) {
    forEachOnGrid(box.construction_joint_spacing_m, section.start_m, s0 - half_joint, s1 + half_joint,
                  [&](double s, long k) {
                    if (k == 0 || s >= section.end_m) return;
                    const double a = std::max(s0, s - half_joint), b = std::min(s1, s + half_joint);
                    if (b <= a) return;
                    if (a > cuts.back().first) cuts.push_back({a, true});
                    else cuts.back().second = true;
                    if (b < s1) cuts.push_back({b, false});
                  });
  }
  for (std::size_t i = 0; i < cuts.size(); ++i) {
    const double a = cuts[i].first, b = i + 1 < cuts.size() ? cuts[i + 1].first : s1;
    if (b <= a) continue;
    c.mesh.sweep(posesAlong(c.track, chainageSamples(a, b, c.spec.sweep_step_m), true), shell, false,
                 cuts[i].second ? joint : concrete);
  }
  c.mesh.sweep(posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), true), {{-w, zf}, {w, zf}}, false,
               tagOf(Material::kSlabConcrete, SurfaceLabel::kSleeperOrBed, zone));
  buildTunnelFixtures(c, section, s0, s1);
}

}  // namespace metroloc::sim
