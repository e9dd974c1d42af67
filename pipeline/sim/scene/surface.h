#pragma once
// What a surface of the simulated scene is: its truth label, its material, and the kind of
// section (lighting zone) it belongs to. Small value types shared by the scene, the LiDAR model
// and the camera renderer.
#include <cstdint>

namespace metroloc::sim {

// Truth label of a surface, written per LiDAR return. The numeric values are stable: they are
// stored in recordings and truth files. Never renumber; add new labels at the end.
enum class SurfaceLabel : std::uint8_t {
  kOther = 0,         // anything not below (fixtures, masts, signal boxes, walkway, ground, ...)
  kRail = 1,          // running rails, diverging (turnout) rails, guard rails
  kSleeperOrBed = 2,  // sleepers, twin blocks, slab track, ballast
  kWall = 3,          // tunnel lining, box and station walls, ceilings, headwalls, portals
  kCableOrPipe = 4,   // cables, cable trays and brackets, pipes
  kPlatform = 5,      // station platform face and top, screen doors
};
inline constexpr int kSurfaceLabelCount = 6;
const char* labelName(SurfaceLabel label);

// The kinds of line section. Values are stable (scenario files name them, see sectionKindName).
enum class SectionKind : std::uint8_t {
  kOutdoor = 0,       // open air: ballast, embankment, masts, open sky
  kShieldTunnel = 1,  // circular bored tunnel with segment rings
  kBoxTunnel = 2,     // cut-and-cover rectangular tunnel
  kStation = 3,       // underground station box with platform(s)
  kCrossover = 4,     // wide box with several tracks, turnouts and guard rails
};
inline constexpr int kSectionKindCount = 5;
const char* sectionKindName(SectionKind kind);
// Parses "outdoor", "shield_tunnel", "box_tunnel", "station", "crossover"; false if unknown.
bool parseSectionKind(const char* name, SectionKind& kind);

// Surface materials. Their optical properties are in materialProperties().
enum class Material : std::uint8_t {
  kConcrete,         // cast concrete: box walls, headwalls, walkway, platform face
  kLiningSegment,    // precast lining segment concrete
  kJointSealant,     // ring joint grooves (dark)
  kRailHead,         // polished running surface of the rail
  kRailSteel,        // rail web and foot (rusty)
  kSleeperConcrete,  // sleepers and twin blocks
  kBallast,          // crushed stone
  kSlabConcrete,     // slab track and tunnel floor
  kPaintWhite,       // sign plates, markings
  kPaintYellow,      // platform edge line, door frames
  kPaintBlack,       // digits and symbols (only through decals)
  kCable,            // black cable sheath
  kGalvanisedSteel,  // brackets, trays, masts, screen door frames
  kPipe,             // painted water main
  kLampHousing,      // luminaire body
  kLampLens,         // luminaire lens (emits light)
  kGlass,            // screen door panels
  kTiles,            // platform floor
  kGrass,            // outdoor ground
  kSoil,             // embankment
  kDoor,             // cross passage door, signal box cabinet
  kRetroreflective,  // retroreflective sign sheeting (hectometre plates)
  kCount
};

// Optical properties of a material. Sources: see docs/SIMULATOR.md (values are assumed, typical
// of the materials at 905 nm for the LiDAR and in the visible for the camera).
struct MaterialProperties {
  float lidar_reflectivity;  // Lambertian reflectance at the LiDAR wavelength, 0..1
  float albedo;              // mean visible albedo, 0..1
  float texture_contrast;    // relative amplitude of the procedural texture, 0 = uniform
  float texture_scale_m;     // size of the finest texture detail, metres
  float emission_cd_m2;      // self luminance (lamp lenses), cd/m^2
};
const MaterialProperties& materialProperties(Material material);

// Everything the sensors need to know about one triangle.
struct SurfaceTag {
  Material material = Material::kConcrete;
  SurfaceLabel label = SurfaceLabel::kOther;
  SectionKind zone = SectionKind::kOutdoor;  // lighting zone (ambient light of that section kind)
  std::int16_t decal = -1;                   // index of a decal in the chunk, -1 for none
};

}  // namespace metroloc::sim
