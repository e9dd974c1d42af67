#pragma once
// SceneSpec: what is built along the line. A plain struct; every field has its default and unit
// here, and docs/SIMULATOR.md gives the source of each default. Heights are above the rail heads
// (z of the track frame), lateral offsets from the track centre line (y, positive to the left).
#include <cstdint>
#include <string>
#include <vector>

#include "sim/scene/surface.h"

namespace metroloc::sim {

enum class Side : std::uint8_t { kLeft = 0, kRight = 1, kBoth = 2 };

// One section of the line, [start_m, end_m) in chainage.
struct SceneSection {
  SectionKind kind = SectionKind::kOutdoor;
  double start_m = 0.0;
  double end_m = 0.0;
};

// The track: rails, rail seats, sleepers. Vertical stack below the rail head (z = 0): rail
// (rail_height_m), rail seat (pad and base plate), sleeper top; the slab (tunnel floor) is
// block_exposed_height_m below the sleeper top; ballast (outdoors) ballast_below_sleeper_top_m.
struct TrackSpec {
  double gauge_m = 1.435;             // between the inner faces of the rail heads, 14 mm below the top
  double rail_head_width_m = 0.073;   // 60 kg/m rail (CHN60 / 60E1-like profile)
  double rail_height_m = 0.176;
  double rail_foot_width_m = 0.150;
  double rail_web_thickness_m = 0.0165;
  double rail_seat_height_m = 0.015;  // pad and base plate between rail foot and sleeper
  double sleeper_spacing_m = 0.6;
  // Outdoors: monoblock concrete sleepers in ballast.
  double sleeper_length_m = 2.6;
  double sleeper_width_m = 0.26;
  double sleeper_exposed_height_m = 0.04;     // sleeper top above the ballast crib surface
  double ballast_shoulder_half_width_m = 1.7; // flat ballast top, from the centre line
  double ballast_slope = 1.5;                 // horizontal per vertical on the shoulder
  double ballast_depth_m = 0.45;              // from crib surface down to the formation
  // Tunnel kinds (slab track): twin blocks under each rail, set into the concrete slab.
  double block_length_m = 0.7;            // across the track
  double block_width_m = 0.28;            // along the track
  double block_exposed_height_m = 0.06;   // block top above the slab
};

// Circular bored tunnel lined with precast segment rings.
struct ShieldTunnelSpec {
  double inner_diameter_m = 5.4;
  double axis_height_m = 1.6;          // tunnel axis above the rail heads
  double ring_width_m = 1.5;           // 1.2 .. 1.5
  double joint_groove_width_m = 0.04;  // ring joint, centred on the ring boundary
  double joint_groove_depth_m = 0.03;
  int bolt_pockets_per_ring = 16;      // at each end of a ring, evenly around, rotated ring by ring
  double bolt_pocket_length_m = 0.15; // along the tunnel, next to the groove
  double bolt_pocket_depth_m = 0.08;
  double cell_arc_m = 0.12;            // lining mesh resolution around the circumference
};

// Cut-and-cover rectangular tunnel.
struct BoxTunnelSpec {
  double inner_width_m = 4.6;
  double ceiling_height_m = 4.6;         // above the rail heads
  double construction_joint_spacing_m = 20.0;  // dark joints across walls and ceiling
  double construction_joint_width_m = 0.03;
};

// Underground station: platform(s) beside the track inside a box.
struct StationSpec {
  double platform_height_m = 1.05;
  double platform_edge_offset_m = 1.55;  // platform edge from the track centre
  Side platform_side = Side::kLeft;      // left, right or both (side platforms)
  double platform_width_m = 6.0;         // edge to back wall
  double track_wall_offset_m = 2.2;      // wall on a side without platform
  double ceiling_height_m = 4.6;         // above the rail heads
  double column_spacing_m = 9.0;         // one row mid-platform; 0: none
  double column_size_m = 0.6;
  bool screen_doors = true;
  double screen_door_height_m = 2.5;     // above the platform
  double screen_door_setback_m = 0.15;   // behind the platform edge
  double screen_door_panel_m = 1.9;      // frame post spacing
  double light_spacing_m = 4.0;          // ceiling luminaires, one row per platform and one above the track
  double light_intensity_cd = 600.0;
  double ambient_lux = 150.0;            // bright, uniform station lighting
  double sign_spacing_m = 20.0;          // name boards on the back wall
};

// Crossover: several parallel tracks in a wide box, linked by turnouts.
struct CrossoverSpec {
  int track_count = 2;                 // the vehicle's track and track_count-1 more beside it
  double track_spacing_m = 4.2;        // centre to centre
  Side tracks_side = Side::kLeft;      // where the other tracks lie (left or right)
  int links = 1;                       // 1: single crossover (two turnouts), 2: scissors (four)
  double link_length_m = 50.0;         // along the track, per diagonal
  double guard_rail_length_m = 6.0;    // check rails opposite each frog
  double guard_rail_flangeway_m = 0.045;
  double wall_clearance_m = 2.2;       // outer walls from the outermost track centres
  double ceiling_height_m = 5.2;
  double ambient_lux = 2.0;
};

// Open air approach.
struct OutdoorSpec {
  double formation_half_width_m = 3.3;  // embankment top, from the centre line
  double embankment_height_m = 1.5;     // formation above the surrounding ground
  double embankment_slope = 1.5;        // horizontal per vertical
  double ground_half_width_m = 40.0;
  double mast_spacing_m = 50.0;         // overhead line masts; 0: none
  Side mast_side = Side::kRight;
  double mast_offset_m = 3.0;           // from the centre line
  double mast_height_m = 7.0;
  double portal_half_width_m = 40.0;    // headwall around a tunnel mouth (hides the bore from the approach)
  double portal_height_m = 10.0;        // above the rails
  double ambient_lux = 10000.0;         // overcast daylight
  double sky_luminance_cd_m2 = 3000.0;
};

// Fixtures along tunnels (shield and box; stations and crossovers take lamps, cables and posts).
struct FixtureSpec {
  Side walkway_side = Side::kLeft;
  double walkway_height_m = 0.9;
  double walkway_edge_offset_m = 1.55;
  Side cable_side = Side::kRight;
  int cable_tray_tiers = 3;
  double cable_tray_lowest_m = 1.3;
  double cable_tray_spacing_m = 0.4;   // between tiers
  double cable_tray_depth_m = 0.35;    // from the wall inwards
  double cable_bracket_spacing_m = 1.0;
  int cables_per_tray = 4;
  double cable_diameter_m = 0.045;
  double pipe_diameter_m = 0.15;       // on the walkway side
  double pipe_height_m = 2.3;
  double pipe_bracket_spacing_m = 3.0;
  double lamp_spacing_m = 12.0;        // 10 .. 15
  double lamp_height_m = 2.7;
  Side lamp_side = Side::kLeft;
  double lamp_intensity_cd = 150.0;
  double tunnel_ambient_lux = 0.3;     // stray light in tunnels, without lamps or head light
  double signal_box_spacing_m = 200.0; // track-side cabinets, 0: none
  double hectometre_spacing_m = 100.0; // posts (outdoors) or wall plates with the chainage in hm
  double sign_spacing_m = 50.0;        // small numbered wall plates between hectometre plates
  double cross_passage_spacing_m = 240.0;  // shield tunnels only; 0: none
  double cross_passage_height_m = 2.1;
  double cross_passage_depth_m = 1.5;  // recess behind the lining surface to the door
};

struct SceneSpec {
  std::vector<SceneSection> sections;  // sorted, not overlapping; chainage outside any is outdoor
  TrackSpec track;
  ShieldTunnelSpec shield;
  BoxTunnelSpec box;
  StationSpec station;
  CrossoverSpec crossover;
  OutdoorSpec outdoor;
  FixtureSpec fixtures;
  double chunk_length_m = 50.0;  // geometry is built and kept in chunks this long
  double sweep_step_m = 0.75;    // longest straight piece of a swept surface (curve sagitta 0.23 mm at R 300 m)
};

// The kind of section at a chainage (outdoor where no section covers it).
SectionKind sectionKindAt(const SceneSpec& spec, double chainage_m);

// The sections clipped to [0, length_m], with the gaps between them filled by outdoor sections:
// sorted pieces that cover the whole line.
std::vector<SceneSection> sectionsCovering(const SceneSpec& spec, double length_m);

// Checks the spec; returns "" when valid, else one line naming the field, like
// "sections[2].end_m: must be greater than start_m (120 <= 130)".
std::string validateSceneSpec(const SceneSpec& spec);

}  // namespace metroloc::sim
