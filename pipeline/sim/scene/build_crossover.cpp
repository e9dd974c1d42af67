// Crossover: parallel tracks in a wide box, linked by one diagonal (two turnouts) or two crossing
// diagonals (scissors), with guard rails opposite each frog. A diagonal leaves one track tangent
// to it and joins the other tangent to it, y(u) = Y (u - sin(2 pi u) / 2 pi), u in [0, 1]; its
// rails overlap the straight rails at both ends like switch blades against stock rails.
#include <algorithm>
#include <cmath>

#include "sim/scene/cross_sections.h"
#include "sim/scene/scene_builders.h"
#include "sim/scene/track_frames.h"

namespace metroloc::sim {

namespace {

struct Diagonal {
  double sa, sb;  // chainages where it leaves and joins
  double y0, y1;  // lateral offsets of the two tracks it links
  double shape(double u) const { return u - std::sin(2 * M_PI * u) / (2 * M_PI); }
  double y(double s) const { return y0 + (y1 - y0) * shape(std::clamp((s - sa) / (sb - sa), 0.0, 1.0)); }
  double dy(double s) const {
    const double u = std::clamp((s - sa) / (sb - sa), 0.0, 1.0);
    return (y1 - y0) / (sb - sa) * (1 - std::cos(2 * M_PI * u));
  }
  // Chainage where |y - y0| = d (bisection; the shape is monotone).
  double where(double d) const {
    double lo = sa, hi = sb;
    for (int i = 0; i < 60; ++i) {
      const double mid = (lo + hi) / 2;
      (std::abs(y(mid) - y0) < d ? lo : hi) = mid;
    }
    return (lo + hi) / 2;
  }
  LateralPath path() const {
    const Diagonal d = *this;
    return {[d](double s) { return d.y(s); }, [d](double s) { return d.dy(s); }};
  }
};

}  // namespace

void buildCrossover(const BuildContext& c, const SceneSection& section, double s0, double s1) {
  const CrossoverSpec& x = c.spec.crossover;
  const TrackSpec& t = c.spec.track;
  const SectionKind zone = SectionKind::kCrossover;
  const double zf = slabTopZ(t), zc = x.ceiling_height_m;
  const double left = wallOffsetAt(c.spec, zone, 1, 0.0), right = wallOffsetAt(c.spec, zone, -1, 0.0);
  const std::vector<Eigen::Isometry3d> frames = posesAlong(c.track, chainageSamples(s0, s1, c.spec.sweep_step_m), true);
  c.mesh.sweep(frames, {{-right, zf}, {-right, zc}, {left, zc}, {left, zf}}, false,
               tagOf(Material::kConcrete, SurfaceLabel::kWall, zone));
  c.mesh.sweep(frames, {{-right, zf}, {left, zf}}, false, tagOf(Material::kSlabConcrete, SurfaceLabel::kSleeperOrBed, zone));

  // The other parallel tracks (track 0, the vehicle's, is built with every section).
  for (int k = 1; k < x.track_count; ++k) {
    const LateralPath path = constantOffset(crossoverTrackOffset(x, k));
    buildRails(c, s0, s1, path, zone);
    buildSleepers(c, s0, s1, path, false, zone);
  }

  // Diagonals between track 0 and track 1, centred in the section.
  if (x.track_count >= 2) {
    const double len = std::min(x.link_length_m, section.end_m - section.start_m);
    const double sa = (section.start_m + section.end_m - len) / 2, sb = sa + len;
    const double Y = crossoverTrackOffset(x, 1);
    const double rc = railCentreOffset(t), inset = rc - t.rail_head_width_m - x.guard_rail_flangeway_m;
    std::vector<Diagonal> diagonals = {{sa, sb, 0.0, Y}};
    if (x.links >= 2) diagonals.push_back({sa, sb, Y, 0.0});
    for (std::size_t i = 0; i < diagonals.size() && x.links >= 1; ++i) {
      const Diagonal& d = diagonals[i];
      const double a = std::max(s0, d.sa), b = std::min(s1, d.sb);
      if (b > a) {
        buildRails(c, a, b, d.path(), zone);
        buildSleepers(c, a, b, d.path(), false, zone);
      }
      // Frogs: where a diagonal rail crosses a straight rail of the track it leaves (|y - y0| =
      // 2 rc) and of the track it joins (|y - y0| = |Y| - 2 rc). A guard rail lies inside the
      // opposite rail of that track, centred on the frog.
      const double frogs[2] = {d.where(2 * rc), d.where(std::abs(Y) - 2 * rc)};
      const double tracks[2] = {d.y0, d.y1};
      for (int j = 0; j < 2; ++j) {
        const double away = (d.y1 - d.y0) > 0 ? 1.0 : -1.0;  // direction the diagonal heads in
        const double toward_far = j == 0 ? away : -away;      // the crossed rail lies this way
        const double y = tracks[j] - toward_far * inset;
        const double g0 = std::max(s0, frogs[j] - x.guard_rail_length_m / 2);
        const double g1 = std::min(s1, frogs[j] + x.guard_rail_length_m / 2);
        if (g1 > g0) buildRail(c, g0, g1, constantOffset(y), zone);
      }
    }
  }
  buildTunnelFixtures(c, section, s0, s1);
}

}  // namespace metroloc::sim
