#include "mapping/tiled_accumulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace metroloc::mapping {

TiledAccumulator::TiledAccumulator(double leaf_m, double tile_length_m, double overlap_m, double line_length_m)
    : leaf_(leaf_m), length_(tile_length_m), overlap_(overlap_m), line_(line_length_m) {
  if (!(tile_length_m > 0)) throw std::invalid_argument("tile length must be > 0");
  if (!(overlap_m >= 0) || !(overlap_m < 0.5 * tile_length_m)) throw std::invalid_argument("tile overlap must be >= 0 and below half the tile length");
  if (!(line_length_m >= 0)) throw std::invalid_argument("line length must be >= 0");
  tiles_ = std::max(1, static_cast<int>(std::ceil(line_length_m / tile_length_m - 1e-9)));
  // A remainder shorter than half a tile goes into the last whole tile.
  if (tiles_ > 1 && line_length_m - (tiles_ - 1) * tile_length_m < 0.5 * tile_length_m) --tiles_;
  finished_.assign(tiles_, false);
  VoxelGrid check(leaf_m);  // the leaf's own check
}

TileRange TiledAccumulator::range(int tile) const {
  TileRange r;
  r.index = tile;
  r.begin_m = tile * length_;
  r.end_m = tile + 1 == tiles_ ? std::max(line_, r.begin_m) : (tile + 1) * length_;
  r.overlap_m = overlap_;
  return r;
}

std::map<int, std::unique_ptr<VoxelGrid>>::iterator TiledAccumulator::gridOf(int tile) {
  auto it = open_.find(tile);
  if (it != open_.end()) return it;
  return open_.emplace(tile, std::make_unique<VoxelGrid>(leaf_)).first;
}

void TiledAccumulator::addTo(int tile, const Eigen::Vector3d& p, float intensity, double t_s, double s_m, bool rail) {
  if (finished_[tile]) {
    ++late_;
    return;
  }
  auto it = gridOf(tile);
  it->second->add(p, intensity, t_s, static_cast<float>(s_m - tile * length_), rail);
}

void TiledAccumulator::add(const Eigen::Vector3d& p, float intensity, double t_s, double s_m, bool rail) {
  const int k = std::clamp(static_cast<int>(std::floor(s_m / length_)), 0, tiles_ - 1);
  addTo(k, p, intensity, t_s, s_m, rail);
  if (k > 0 && s_m < k * length_ + overlap_) addTo(k - 1, p, intensity, t_s, s_m, rail);
  if (k + 1 < tiles_ && s_m >= (k + 1) * length_ - overlap_) addTo(k + 1, p, intensity, t_s, s_m, rail);
}

void TiledAccumulator::add(const std::vector<PointSample>& points) {
  for (auto& [t, b] : batches_) b.clear();
  auto put = [&](int tile, PointSample q) {
    q.chainage_m = static_cast<float>(q.chainage_m - tile * length_);
    batches_[tile].push_back(q);
  };
  for (const PointSample& q : points) {
    const double s_m = q.chainage_m;
    const int k = std::clamp(static_cast<int>(std::floor(s_m / length_)), 0, tiles_ - 1);
    put(k, q);
    if (k > 0 && s_m < k * length_ + overlap_) put(k - 1, q);
    if (k + 1 < tiles_ && s_m >= (k + 1) * length_ - overlap_) put(k + 1, q);
  }
  for (auto& [tile, b] : batches_) {
    if (b.empty()) continue;
    if (finished_[tile]) {
      late_ += b.size();
      continue;
    }
    gridOf(tile)->second->add(b.data(), b.size());
  }
}

FinishedTile TiledAccumulator::finish(int tile) {
  FinishedTile f;
  f.range = range(tile);
  auto it = open_.find(tile);
  if (it != open_.end()) {
    f.points = it->second->points();
    f.voxels = it->second->take();
    for (auto& v : f.voxels) v.chainage_m += static_cast<float>(f.range.begin_m);
    open_.erase(it);
  }
  finished_[tile] = true;
  return f;
}

std::vector<FinishedTile> TiledAccumulator::finishBelow(double s_m) {
  std::vector<FinishedTile> out;
  for (int t = 0; t < tiles_; ++t) {
    if (finished_[t]) continue;
    const TileRange r = range(t);
    const double extended_end = t + 1 == tiles_ ? INFINITY : r.end_m + overlap_;
    if (extended_end < s_m) out.push_back(finish(t));
  }
  return out;
}

std::vector<FinishedTile> TiledAccumulator::finishAll() {
  std::vector<FinishedTile> out;
  for (int t = 0; t < tiles_; ++t)
    if (!finished_[t]) out.push_back(finish(t));
  return out;
}

std::size_t TiledAccumulator::openMemoryBytes() const {
  std::size_t b = 0;
  for (const auto& [k, g] : open_) b += g->memoryBytes();
  return b;
}

}  // namespace metroloc::mapping
