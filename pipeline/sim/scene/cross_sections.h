#pragma once
// Cross-section dimensions shared by the builders: the heights of the track stack, where the walls
// of each section kind are, and the free outline of each kind (for the headwalls between them).
// All in the level frame of the track: y to the left, z up, metres from the rail-head centre.
#include <vector>

#include <Eigen/Core>

#include "sim/scene/scene_spec.h"

namespace metroloc::sim {

double sleeperTopZ(const TrackSpec& track);      // top of sleepers and twin blocks
double slabTopZ(const TrackSpec& track);         // slab track surface: the floor of every structure
double ballastCribZ(const TrackSpec& track);     // ballast surface between sleepers
double railCentreOffset(const TrackSpec& track); // |y| of each rail's centre line

// +1 for the left side (+y), -1 for the right.
inline int sideSign(Side side) { return side == Side::kRight ? -1 : 1; }
inline bool onSide(Side where, int sign) { return where == Side::kBoth || sideSign(where) == sign; }

// Lateral offset (positive) of the wall surface at height z on side `sign` for the enclosed kinds.
// Shield: the lining circle (0 above or below it); station: the back wall of a platform or the
// track-side wall; crossover: its outer walls; outdoor: the portal half width.
double wallOffsetAt(const SceneSpec& spec, SectionKind kind, int sign, double z_m);

// Lateral offset (signed) of track k of a crossover, k = 0 the vehicle's own.
double crossoverTrackOffset(const CrossoverSpec& crossover, int k);

// The free cross-section of a kind as a closed polygon, floor included (outdoor: the portal face).
std::vector<Eigen::Vector2d> crossSectionOutline(const SceneSpec& spec, SectionKind kind);
double polygonArea(const std::vector<Eigen::Vector2d>& polygon);

// The rail's cross-section (CHN60 / 60E1-like polygon of 21 points): centred on y = 0, head top at
// z = 0, foot at z = -rail_height_m; closed, counter-clockwise.
std::vector<Eigen::Vector2d> railProfile(const TrackSpec& track);

}  // namespace metroloc::sim
