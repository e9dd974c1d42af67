#pragma once
// Streaming voxelization: points go into a cubic grid of edge `leaf_m` as they come; each voxel
// keeps sums, not points (the mean position, mean intensity, count, first and last time, the mean
// chainage and how many of its points were rail points), so memory grows with the voxels, never
// with the points. An open-addressing hash table of 64-bit voxel keys (21 bits an axis, +-2^20
// voxels from the grid's origin: +-21 km at 2 cm), linear probing, grown at half load.
//
// Why not pcl::VoxelGrid: it needs the whole cloud in memory first, and refuses (integer index
// overflow) a 2 cm leaf over more than 2^31 voxels of bounding box (a 100 m x 25 m x 15 m tile is
// 4.7e9); docs/EXPORT.md.
#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "mapping/huge_page_array.h"

namespace metroloc::mapping {

// One voxel of the finished map.
struct MapVoxel {
  Eigen::Vector3d p;          // mean position of its points (the grid's world frame), inside the voxel
  Eigen::Vector3i ijk;        // the voxel: [ijk, ijk + 1) * leaf
  float intensity = 0.0f;     // mean intensity
  float chainage_m = 0.0f;    // mean chainage of its points, relative to the grid's chainage reference
  std::uint32_t count = 0;    // points
  std::uint32_t rail = 0;     // of which rail points
  double t_first_s = 0.0, t_last_s = 0.0;
};

// A point as it goes into a grid.
struct PointSample {
  Eigen::Vector3d p;
  double t_s;
  float intensity;
  float chainage_m;
  bool rail;
};

class VoxelGrid {
 public:
  // Throws std::invalid_argument for a leaf that is not positive.
  explicit VoxelGrid(double leaf_m, std::size_t expected_voxels = 1 << 16);

  double leaf() const { return leaf_; }
  std::size_t voxels() const { return size_; }
  std::uint64_t points() const { return points_; }
  // Points refused because they lie beyond the key range.
  std::uint64_t outOfRange() const { return out_of_range_; }
  std::size_t memoryBytes() const { return slots_.bytes(); }

  void add(const Eigen::Vector3d& p, float intensity, double t_s, float chainage_m, bool rail);
  // The same for many points, with the table slots prefetched a few points ahead (the table is
  // far larger than the caches: latency, not work, is the cost).
  void add(const PointSample* points, std::size_t n);

  // The voxels (in no particular order); the grid is left empty (counts reset, table freed).
  std::vector<MapVoxel> take();

 private:
  struct Slot {
    std::uint64_t key;  // 0: empty
    float sx, sy, sz;   // sums of the offsets from the voxel's minimum corner, metres
    float s_intensity;
    float s_chainage;
    std::uint32_t count;
    std::uint32_t rail;
    std::uint32_t pad;
    double t_first, t_last;
  };
  void grow();
  static bool keyOf(const Eigen::Vector3d& p, double inv_leaf, std::uint64_t& key, Eigen::Vector3d& frac);
  void insert(std::uint64_t key, std::uint64_t hash, const Eigen::Vector3d& frac, float intensity, double t_s,
              float chainage_m, bool rail);
  double leaf_, inv_leaf_;
  HugePageArray<Slot> slots_;
  std::size_t mask_ = 0, size_ = 0;
  std::uint64_t points_ = 0, out_of_range_ = 0;
};

// Voxel keys: 21 bits an axis with a bias, never 0 for a valid voxel.
constexpr int kVoxelKeyBits = 21;
constexpr std::int64_t kVoxelKeyBias = std::int64_t(1) << (kVoxelKeyBits - 1);

}  // namespace metroloc::mapping
