#pragma once
// The map of a long line in tiles by chainage: tile i covers chainage [i L, (i + 1) L) of the
// trajectory (its core; the last tile runs to the line's end, taking a remainder shorter than L/2) and `overlap` more on each side. A point goes into the voxel grid of
// every tile whose extended range holds its chainage, so each tile can be filtered on its own
// with its neighbours' surroundings. A tile is finished (taken out, its memory freed) once the
// caller says no more points will come below some chainage: memory holds the few open tiles,
// never the run.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "mapping/voxel_grid.h"

namespace metroloc::mapping {

struct TileRange {
  int index = 0;
  double begin_m = 0.0, end_m = 0.0;  // core chainage range [begin, end)
  double overlap_m = 0.0;
};

struct FinishedTile {
  TileRange range;
  MapVoxels voxels;  // chainage_m absolute (tile reference added back)
  std::uint64_t points = 0;      // points that went in (overlap points in both tiles)
};

class TiledAccumulator {
 public:
  // Throws std::invalid_argument for a tile length that is not positive, an overlap that is
  // negative or not below half the length, or a length of line that is negative.
  TiledAccumulator(double leaf_m, double tile_length_m, double overlap_m, double line_length_m);

  int tileCount() const { return tiles_; }
  TileRange range(int tile) const;

  // Adds a point at chainage s (clamped to the line: before it into the first tile, beyond it
  // into the last). A point for a tile already finished is counted in latePoints() and dropped.
  void add(const Eigen::Vector3d& p, float intensity, double t_s, double s_m, bool rail);
  // Many points (chainage_m absolute), each tile's share inserted as one prefetched batch.
  void add(const std::vector<PointSample>& points);

  // Takes out every open tile whose extended range ends below `s_m` (no point will come there
  // any more), in tile order. finishAll(): every open tile.
  std::vector<FinishedTile> finishBelow(double s_m);
  std::vector<FinishedTile> finishAll();

  std::uint64_t latePoints() const { return late_; }
  std::size_t openTiles() const { return open_.size(); }
  // The voxel grids of the open tiles (chunk buffers and runs).
  std::size_t openMemoryBytes() const;

 private:
  void addTo(int tile, const Eigen::Vector3d& p, float intensity, double t_s, double s_m, bool rail);
  FinishedTile finish(int tile);
  std::map<int, std::unique_ptr<VoxelGrid>>::iterator gridOf(int tile);
  double leaf_, length_, overlap_, line_;
  int tiles_;
  std::map<int, std::unique_ptr<VoxelGrid>> open_;
  std::vector<bool> finished_;
  std::uint64_t late_ = 0;
  std::map<int, std::vector<PointSample>> batches_;
};

}  // namespace metroloc::mapping
