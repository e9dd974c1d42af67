// Circular bored tunnel: segment rings with joint grooves, bolt pockets and cross passage
// openings, and the slab floor. The lining of each ring is a grid of cells (around x along); each
// cell is a flat quad at its own radius (the lining, a groove, a pocket or a passage recess) and
// radial side walls close the steps between neighbouring cells.
#include <algorithm>
#include <cmath>

#include "sim/scene/counter_rng.h"
#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

namespace {

constexpr double kPassageEndMargin_m = 5.0;  // no cross passage this close to the tunnel's ends
constexpr int kRingRotations = 8;            // distinct pocket rotations a ring may be built with

enum class Band { kGroove, kPocket, kPlain };

struct RingLine {
  double s_m;
  Band band_after;  // the band between this line and the next
};

// The lines across a ring from r0 to r1 (r1 < r0 + width when the section ends inside the ring).
std::vector<RingLine> ringLines(const ShieldTunnelSpec& sh, double r0, double r1) {
  const double w = sh.ring_width_m, g = sh.joint_groove_width_m / 2, p = sh.bolt_pocket_length_m;
  const RingLine nominal[] = {{r0, Band::kGroove},        {r0 + g, Band::kPocket},   {r0 + g + p, Band::kPlain},
                              {r0 + w - g - p, Band::kPocket}, {r0 + w - g, Band::kGroove}, {r0 + w, Band::kGroove}};
  constexpr double kMinBand_m = 1e-4;
  std::vector<RingLine> lines;
  for (const RingLine& line : nominal) {
    if (line.s_m >= r1 - kMinBand_m) break;
    if (!lines.empty() && line.s_m - lines.back().s_m < kMinBand_m) {
      lines.back().band_after = line.band_after;  // zero-width band (no groove, no pockets)
      continue;
    }
    lines.push_back(line);
  }
  lines.push_back({r1, Band::kGroove});
  return lines;
}

void buildRing(const BuildContext& c, const SceneSection& section, double r0, double r1) {
  const ShieldTunnelSpec& sh = c.spec.shield;
  const FixtureSpec& f = c.spec.fixtures;
  const double R = sh.inner_diameter_m / 2, zc = sh.axis_height_m, zf = slabTopZ(c.spec.track);
  const std::vector<RingLine> lines = ringLines(sh, r0, r1);
  const int bands = static_cast<int>(lines.size()) - 1;

  // Around: from the left floor corner over the crown to the right one.
  const double phi_a = std::asin(std::clamp((zf - zc) / R, -1.0, 1.0)), phi_b = M_PI - phi_a;
  const int cells = std::max(8, static_cast<int>(std::ceil((phi_b - phi_a) * R / sh.cell_arc_m)));
  const double dphi = (phi_b - phi_a) / cells;
  std::vector<double> cos_phi(cells + 1), sin_phi(cells + 1);
  for (int i = 0; i <= cells; ++i) {
    cos_phi[i] = std::cos(phi_a + i * dphi);
    sin_phi[i] = std::sin(phi_a + i * dphi);
  }

  // Bolt pockets: evenly around, the ring's rotation from the seed and its chainage.
  std::vector<char> pocket(cells, 0);
  if (sh.bolt_pockets_per_ring > 0) {
    const std::uint64_t key = static_cast<std::uint64_t>(std::llround(r0 * 1000.0));
    const double pitch = 2 * M_PI / sh.bolt_pockets_per_ring;
    const double rotation = (counterHash(c.seed, RngStream::kLiningRing, key) % kRingRotations) * pitch / kRingRotations;
    for (int k = 0; k < sh.bolt_pockets_per_ring; ++k) {
      const double phi = std::fmod(M_PI / 2 + rotation + k * pitch - phi_a + 4 * M_PI, 2 * M_PI);
      const int i = static_cast<int>(phi / dphi);
      if (i >= 0 && i < cells) pocket[i] = 1;
    }
  }

  // A cross passage opening on the walkway side if one falls in this ring.
  bool passage = false;
  forEachOnGrid(f.cross_passage_spacing_m, 0.0, r0, r1, [&](double s, long k) {
    if (k > 0 && s >= section.start_m + kPassageEndMargin_m && s <= section.end_m - kPassageEndMargin_m) passage = true;
  });
  const int walkway = sideSign(f.walkway_side);
  auto inPassage = [&](int i) {
    const double mid = phi_a + (i + 0.5) * dphi;
    const double y = R * std::cos(mid), z = zc + R * std::sin(mid);
    return passage && y * walkway > 0 && z >= f.walkway_height_m && z <= f.walkway_height_m + f.cross_passage_height_m;
  };

  const SectionKind zone = SectionKind::kShieldTunnel;
  const SurfaceTag lining = tagOf(Material::kLiningSegment, SurfaceLabel::kWall, zone);
  const SurfaceTag joint = tagOf(Material::kJointSealant, SurfaceLabel::kWall, zone);
  const SurfaceTag door = tagOf(Material::kDoor, SurfaceLabel::kWall, zone);
  const SurfaceTag recess = tagOf(Material::kConcrete, SurfaceLabel::kWall, zone);
  auto radius = [&](int b, int i) {
    switch (lines[b].band_after) {
      case Band::kGroove: return R + sh.joint_groove_depth_m;
      case Band::kPocket:
        if (inPassage(i)) return R + f.cross_passage_depth_m;
        return pocket[i] ? R + sh.bolt_pocket_depth_m : R;
      case Band::kPlain: return inPassage(i) ? R + f.cross_passage_depth_m : R;
    }
    return R;
  };
  auto tag = [&](int b, int i) -> const SurfaceTag& {
    if (lines[b].band_after == Band::kGroove) return joint;
    return inPassage(i) ? door : lining;
  };

  std::vector<Eigen::Isometry3d> frames;
  for (const RingLine& line : lines) frames.push_back(levelPose(c.track, line.s_m));
  auto P = [&](int line, int i, double r) {
    return frames[line] * Eigen::Vector3d(0.0, r * cos_phi[i], zc + r * sin_phi[i]);
  };
  for (int b = 0; b < bands; ++b) {
    for (int i = 0; i < cells; ++i) {
      const double r = radius(b, i);
      c.mesh.quad(P(b, i, r), P(b + 1, i, r), P(b + 1, i + 1, r), P(b, i + 1, r), tag(b, i));
      if (i + 1 < cells && radius(b, i + 1) != r) {  // step around
        const double q = radius(b, i + 1);
        c.mesh.quad(P(b, i + 1, r), P(b + 1, i + 1, r), P(b + 1, i + 1, q), P(b, i + 1, q), recess);
      }
      if (b + 1 < bands && radius(b + 1, i) != r) {  // step along: the flanks of a groove are sealant too
        const double q = radius(b + 1, i);
        const bool groove = lines[b].band_after == Band::kGroove || lines[b + 1].band_after == Band::kGroove;
        c.mesh.quad(P(b + 1, i, r), P(b + 1, i + 1, r), P(b + 1, i + 1, q), P(b + 1, i, q), groove ? joint : recess);
      }
    }
  }

  // Exit sign above the passage opening.
  if (passage) {
    constexpr double kSignHeight_m = 0.2, kSignWidth_m = 0.5, kSignAboveOpening_m = 0.35;
    const double z = f.walkway_height_m + f.cross_passage_height_m + kSignAboveOpening_m;
    const double s = (lines.front().s_m + lines.back().s_m) / 2;
    // Vertical plate under a lining that leans inwards: keep its top edge clear of the wall.
    const double y = wallOffsetAt(c.spec, zone, walkway, z + kSignHeight_m / 2) - 0.03;
    const Eigen::Isometry3d T = wallFacingPose(c.track, s, walkway, y, z);
    c.mesh.plate(T, kSignWidth_m, kSignHeight_m, Material::kPaintWhite, tagOf(Material::kLampHousing, SurfaceLabel::kOther, zone),
                 DecalKind::kExitSign, 0);
  }
}

}  // namespace

void buildShieldTunnel(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const ShieldTunnelSpec& sh = c.spec.shield;
  const double zf = slabTopZ(c.spec.track);
  constexpr double kFloorTuck_m = 0.02;  // the floor runs a little under the lining
  const double half = wallOffsetAt(c.spec, SectionKind::kShieldTunnel, 1, zf) + kFloorTuck_m;
  c.mesh.sweep(posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), true), {{-half, zf}, {half, zf}},
               false, tagOf(Material::kSlabConcrete, SurfaceLabel::kSleeperOrBed, SectionKind::kShieldTunnel));
  // Rings belong to the chunk holding their start.
  forEachOnGrid(sh.ring_width_m, section.start_m, s0, s1, [&](double r0, long) {
    buildRing(c, section, r0, std::min(r0 + sh.ring_width_m, section.end_m));
  });
  buildTunnelFixtures(c, section, s0, s1);
}

}  // namespace metroloc::sim
