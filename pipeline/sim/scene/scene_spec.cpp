#include "sim/scene/scene_spec.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace metroloc::sim {

SectionKind sectionKindAt(const SceneSpec& spec, double s) {
  for (const SceneSection& section : spec.sections) {
    if (s >= section.start_m && s < section.end_m) return section.kind;
  }
  return SectionKind::kOutdoor;
}

std::vector<SceneSection> sectionsCovering(const SceneSpec& spec, double length_m) {
  std::vector<SceneSection> out;
  double at = 0.0;
  for (const SceneSection& section : spec.sections) {
    const double a = std::max(section.start_m, 0.0), b = std::min(section.end_m, length_m);
    if (b <= a) continue;
    if (a > at) out.push_back({SectionKind::kOutdoor, at, a});
    out.push_back({section.kind, a, b});
    at = b;
  }
  if (at < length_m) out.push_back({SectionKind::kOutdoor, at, length_m});
  return out;
}

namespace {

// Collects the first error only.
class Checker {
 public:
  void positive(const char* field, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) fail(field, "must be a positive number", value);
  }
  void nonNegative(const char* field, double value) {
    if (!(value >= 0.0) || !std::isfinite(value)) fail(field, "must be zero or positive", value);
  }
  void range(const char* field, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi)) {
      std::ostringstream what;
      what << "must be in [" << lo << ", " << hi << "]";
      fail(field, what.str().c_str(), value);
    }
  }
  void fail(const std::string& field, const char* what, double value) {
    if (!error.empty()) return;
    std::ostringstream out;
    out << field << ": " << what << " (" << value << ")";
    error = out.str();
  }
  std::string error;
};

}  // namespace

std::string validateSceneSpec(const SceneSpec& spec) {
  Checker c;
  for (std::size_t i = 0; i < spec.sections.size(); ++i) {
    const SceneSection& s = spec.sections[i];
    const std::string name = "sections[" + std::to_string(i) + "]";
    if (static_cast<int>(s.kind) >= kSectionKindCount) c.fail(name + ".kind", "unknown section kind", int(s.kind));
    if (!(s.start_m >= 0.0)) c.fail(name + ".start_m", "must be zero or positive", s.start_m);
    if (!(s.end_m > s.start_m)) c.fail(name + ".end_m", "must be greater than start_m", s.end_m);
    if (i > 0 && s.start_m < spec.sections[i - 1].end_m)
      c.fail(name + ".start_m", "overlaps the previous section (sections must be sorted)", s.start_m);
  }
  c.positive("chunk_length_m", spec.chunk_length_m);
  c.positive("sweep_step_m", spec.sweep_step_m);

  const TrackSpec& t = spec.track;
  c.range("track.gauge_m", t.gauge_m, 0.6, 2.0);
  c.positive("track.rail_head_width_m", t.rail_head_width_m);
  c.positive("track.rail_height_m", t.rail_height_m);
  c.positive("track.rail_foot_width_m", t.rail_foot_width_m);
  c.positive("track.rail_web_thickness_m", t.rail_web_thickness_m);
  c.nonNegative("track.rail_seat_height_m", t.rail_seat_height_m);
  c.positive("track.sleeper_spacing_m", t.sleeper_spacing_m);
  c.positive("track.sleeper_length_m", t.sleeper_length_m);
  c.positive("track.sleeper_width_m", t.sleeper_width_m);
  c.nonNegative("track.sleeper_exposed_height_m", t.sleeper_exposed_height_m);
  c.positive("track.ballast_shoulder_half_width_m", t.ballast_shoulder_half_width_m);
  c.positive("track.ballast_slope", t.ballast_slope);
  c.positive("track.ballast_depth_m", t.ballast_depth_m);
  c.positive("track.block_length_m", t.block_length_m);
  c.positive("track.block_width_m", t.block_width_m);
  c.nonNegative("track.block_exposed_height_m", t.block_exposed_height_m);

  const ShieldTunnelSpec& sh = spec.shield;
  c.range("shield.inner_diameter_m", sh.inner_diameter_m, 3.0, 15.0);
  c.range("shield.axis_height_m", sh.axis_height_m, 0.5, sh.inner_diameter_m / 2.0);
  c.range("shield.ring_width_m", sh.ring_width_m, 0.5, 3.0);
  c.range("shield.joint_groove_width_m", sh.joint_groove_width_m, 0.0, sh.ring_width_m / 4.0);
  c.nonNegative("shield.joint_groove_depth_m", sh.joint_groove_depth_m);
  c.range("shield.bolt_pockets_per_ring", sh.bolt_pockets_per_ring, 0, 64);
  c.range("shield.bolt_pocket_length_m", sh.bolt_pocket_length_m, 0.0, sh.ring_width_m / 4.0);
  c.nonNegative("shield.bolt_pocket_depth_m", sh.bolt_pocket_depth_m);
  c.range("shield.cell_arc_m", sh.cell_arc_m, 0.01, 1.0);

  c.range("box.inner_width_m", spec.box.inner_width_m, 3.0, 30.0);
  c.range("box.ceiling_height_m", spec.box.ceiling_height_m, 3.0, 20.0);
  c.nonNegative("box.construction_joint_spacing_m", spec.box.construction_joint_spacing_m);
  c.nonNegative("box.construction_joint_width_m", spec.box.construction_joint_width_m);

  const StationSpec& st = spec.station;
  c.range("station.platform_height_m", st.platform_height_m, 0.0, 2.0);
  c.range("station.platform_edge_offset_m", st.platform_edge_offset_m, 1.0, 3.0);
  c.range("station.platform_width_m", st.platform_width_m, 1.0, 30.0);
  c.range("station.track_wall_offset_m", st.track_wall_offset_m, 1.6, 10.0);
  c.range("station.ceiling_height_m", st.ceiling_height_m, st.platform_height_m + 2.5, 20.0);
  c.nonNegative("station.column_spacing_m", st.column_spacing_m);
  c.range("station.column_size_m", st.column_size_m, 0.1, st.platform_width_m / 2.0);
  c.range("station.screen_door_height_m", st.screen_door_height_m, 0.5,
          st.ceiling_height_m - st.platform_height_m);
  c.range("station.screen_door_setback_m", st.screen_door_setback_m, 0.0, st.platform_width_m / 2.0);
  c.positive("station.screen_door_panel_m", st.screen_door_panel_m);
  c.positive("station.light_spacing_m", st.light_spacing_m);
  c.nonNegative("station.light_intensity_cd", st.light_intensity_cd);
  c.nonNegative("station.ambient_lux", st.ambient_lux);
  c.nonNegative("station.sign_spacing_m", st.sign_spacing_m);

  const CrossoverSpec& x = spec.crossover;
  c.range("crossover.track_count", x.track_count, 1, 8);
  c.range("crossover.track_spacing_m", x.track_spacing_m, 3.0, 10.0);
  if (x.tracks_side == Side::kBoth) c.fail("crossover.tracks_side", "must be left or right", 2);
  c.range("crossover.links", x.links, 0, 2);
  c.positive("crossover.link_length_m", x.link_length_m);
  c.nonNegative("crossover.guard_rail_length_m", x.guard_rail_length_m);
  c.range("crossover.guard_rail_flangeway_m", x.guard_rail_flangeway_m, 0.02, 0.2);
  c.range("crossover.wall_clearance_m", x.wall_clearance_m, 1.6, 10.0);
  c.range("crossover.ceiling_height_m", x.ceiling_height_m, 3.0, 20.0);
  c.nonNegative("crossover.ambient_lux", x.ambient_lux);

  const OutdoorSpec& o = spec.outdoor;
  c.range("outdoor.formation_half_width_m", o.formation_half_width_m, t.ballast_shoulder_half_width_m, 50.0);
  c.nonNegative("outdoor.embankment_height_m", o.embankment_height_m);
  c.positive("outdoor.embankment_slope", o.embankment_slope);
  c.positive("outdoor.ground_half_width_m", o.ground_half_width_m);
  c.nonNegative("outdoor.mast_spacing_m", o.mast_spacing_m);
  c.range("outdoor.mast_offset_m", o.mast_offset_m, 1.8, 50.0);
  c.positive("outdoor.mast_height_m", o.mast_height_m);
  c.positive("outdoor.portal_half_width_m", o.portal_half_width_m);
  c.positive("outdoor.portal_height_m", o.portal_height_m);
  c.nonNegative("outdoor.ambient_lux", o.ambient_lux);
  c.nonNegative("outdoor.sky_luminance_cd_m2", o.sky_luminance_cd_m2);

  const FixtureSpec& f = spec.fixtures;
  c.range("fixtures.walkway_height_m", f.walkway_height_m, 0.0, 2.0);
  c.range("fixtures.walkway_edge_offset_m", f.walkway_edge_offset_m, 1.0, 3.0);
  c.range("fixtures.cable_tray_tiers", f.cable_tray_tiers, 0, 8);
  c.range("fixtures.cable_tray_lowest_m", f.cable_tray_lowest_m, 0.0, 4.0);
  c.nonNegative("fixtures.cable_tray_spacing_m", f.cable_tray_spacing_m);
  c.range("fixtures.cable_tray_depth_m", f.cable_tray_depth_m, 0.05, 1.0);
  c.positive("fixtures.cable_bracket_spacing_m", f.cable_bracket_spacing_m);
  c.range("fixtures.cables_per_tray", f.cables_per_tray, 0, 12);
  c.range("fixtures.cable_diameter_m", f.cable_diameter_m, 0.005, 0.2);
  c.range("fixtures.pipe_diameter_m", f.pipe_diameter_m, 0.0, 0.6);
  c.range("fixtures.pipe_height_m", f.pipe_height_m, 0.0, 5.0);
  c.positive("fixtures.pipe_bracket_spacing_m", f.pipe_bracket_spacing_m);
  c.nonNegative("fixtures.lamp_spacing_m", f.lamp_spacing_m);
  c.range("fixtures.lamp_height_m", f.lamp_height_m, 0.5, 5.0);
  c.nonNegative("fixtures.lamp_intensity_cd", f.lamp_intensity_cd);
  c.nonNegative("fixtures.tunnel_ambient_lux", f.tunnel_ambient_lux);
  c.nonNegative("fixtures.signal_box_spacing_m", f.signal_box_spacing_m);
  c.nonNegative("fixtures.hectometre_spacing_m", f.hectometre_spacing_m);
  c.nonNegative("fixtures.sign_spacing_m", f.sign_spacing_m);
  c.nonNegative("fixtures.cross_passage_spacing_m", f.cross_passage_spacing_m);
  c.range("fixtures.cross_passage_height_m", f.cross_passage_height_m, 1.0, 4.0);
  c.range("fixtures.cross_passage_depth_m", f.cross_passage_depth_m, 0.1, 10.0);
  return c.error;
}

}  // namespace metroloc::sim
