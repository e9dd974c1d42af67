// Builds one chunk: each section piece in it with its own builder, the vehicle's track through
// every piece, the line plates, and the headwalls at section boundaries inside the chunk.
#include "sim/scene/scene_chunk.h"

#include <algorithm>
#include <cmath>

#include "sim/scene/scene_builders.h"

namespace metroloc::sim {

int chunkCount(const SceneSpec& spec, const TrackGeometry& track) {
  return std::max(1, static_cast<int>(std::ceil(track.length_m() / spec.chunk_length_m - 1e-9)));
}

int chunkIndexAt(const SceneSpec& spec, const TrackGeometry& track, double s) {
  const int k = static_cast<int>(std::floor(s / spec.chunk_length_m));
  return std::clamp(k, 0, chunkCount(spec, track) - 1);
}

SceneChunk buildSceneChunk(const SceneSpec& spec, const TrackGeometry& track, std::uint64_t seed, int index) {
  SceneChunk chunk;
  chunk.index = index;
  chunk.s_begin_m = index * spec.chunk_length_m;
  chunk.s_end_m = std::min((index + 1) * spec.chunk_length_m, track.length_m());
  chunk.origin_world = track.frameAt(chunk.s_begin_m).p_world_track;
  MeshBuilder mesh(chunk);
  const BuildContext c{spec, track, seed, mesh};

  const std::vector<SceneSection> pieces = sectionsCovering(spec, track.length_m());
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const SceneSection& piece = pieces[i];
    const double s0 = std::max(piece.start_m, chunk.s_begin_m), s1 = std::min(piece.end_m, chunk.s_end_m);
    if (i > 0 && pieces[i - 1].kind != piece.kind && piece.start_m >= chunk.s_begin_m && piece.start_m < chunk.s_end_m)
      buildHeadwall(c, piece.start_m, pieces[i - 1].kind, piece.kind);
    if (!(s1 > s0)) continue;
    switch (piece.kind) {
      case SectionKind::kOutdoor: buildOutdoor(c, piece, s0, s1); break;
      case SectionKind::kShieldTunnel: buildShieldTunnel(c, piece, s0, s1); break;
      case SectionKind::kBoxTunnel: buildBoxTunnel(c, piece, s0, s1); break;
      case SectionKind::kStation: buildStation(c, piece, s0, s1); break;
      case SectionKind::kCrossover: buildCrossover(c, piece, s0, s1); break;
    }
    const bool ballast = piece.kind == SectionKind::kOutdoor;
    buildRails(c, s0, s1, constantOffset(0.0), piece.kind);
    buildSleepers(c, s0, s1, constantOffset(0.0), ballast, piece.kind);
    if (ballast) buildBallastBed(c, s0, s1);
    buildLinePlates(c, piece, s0, s1);
  }
  return chunk;
}

}  // namespace metroloc::sim
