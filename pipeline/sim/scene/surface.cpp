#include "sim/scene/surface.h"

#include <cstring>

namespace metroloc::sim {

const char* labelName(SurfaceLabel label) {
  switch (label) {
    case SurfaceLabel::kOther: return "other";
    case SurfaceLabel::kRail: return "rail";
    case SurfaceLabel::kSleeperOrBed: return "sleeper_or_bed";
    case SurfaceLabel::kWall: return "wall";
    case SurfaceLabel::kCableOrPipe: return "cable_or_pipe";
    case SurfaceLabel::kPlatform: return "platform";
  }
  return "other";
}

namespace {
constexpr const char* kKindNames[kSectionKindCount] = {"outdoor", "shield_tunnel", "box_tunnel", "station",
                                                       "crossover"};
}  // namespace

const char* sectionKindName(SectionKind kind) { return kKindNames[static_cast<int>(kind)]; }

bool parseSectionKind(const char* name, SectionKind& kind) {
  for (int i = 0; i < kSectionKindCount; ++i) {
    if (std::strcmp(name, kKindNames[i]) == 0) {
      kind = static_cast<SectionKind>(i);
      return true;
    }
  }
  return false;
}

const MaterialProperties& materialProperties(Material material) {
  // lidar_reflectivity, albedo, texture_contrast, texture_scale_m, emission_cd_m2
  static const MaterialProperties kTable[static_cast<int>(Material::kCount)] = {
      {0.35f, 0.40f, 0.35f, 0.03f, 0.0f},     // kConcrete
      {0.35f, 0.38f, 0.30f, 0.03f, 0.0f},     // kLiningSegment
      {0.08f, 0.08f, 0.10f, 0.02f, 0.0f},     // kJointSealant
      {0.45f, 0.65f, 0.15f, 0.02f, 0.0f},     // kRailHead
      {0.20f, 0.18f, 0.30f, 0.02f, 0.0f},     // kRailSteel
      {0.40f, 0.45f, 0.30f, 0.02f, 0.0f},     // kSleeperConcrete
      {0.30f, 0.30f, 0.80f, 0.03f, 0.0f},     // kBallast
      {0.35f, 0.35f, 0.35f, 0.03f, 0.0f},     // kSlabConcrete
      {0.80f, 0.85f, 0.02f, 0.05f, 0.0f},     // kPaintWhite
      {0.60f, 0.60f, 0.05f, 0.05f, 0.0f},     // kPaintYellow
      {0.04f, 0.04f, 0.0f, 0.05f, 0.0f},      // kPaintBlack
      {0.05f, 0.06f, 0.10f, 0.02f, 0.0f},     // kCable
      {0.50f, 0.50f, 0.15f, 0.03f, 0.0f},     // kGalvanisedSteel
      {0.30f, 0.25f, 0.10f, 0.05f, 0.0f},     // kPipe
      {0.50f, 0.55f, 0.05f, 0.05f, 0.0f},     // kLampHousing
      {0.50f, 0.90f, 0.0f, 0.05f, 2000.0f},   // kLampLens
      {0.05f, 0.12f, 0.02f, 0.10f, 0.0f},     // kGlass
      {0.40f, 0.55f, 0.20f, 0.05f, 0.0f},     // kTiles
      {0.45f, 0.15f, 0.60f, 0.03f, 0.0f},     // kGrass
      {0.30f, 0.22f, 0.50f, 0.03f, 0.0f},     // kSoil
      {0.45f, 0.50f, 0.05f, 0.05f, 0.0f},     // kDoor
      {1.00f, 0.90f, 0.0f, 0.05f, 0.0f},      // kRetroreflective
  };
  return kTable[static_cast<int>(material)];
}

}  // namespace metroloc::sim
