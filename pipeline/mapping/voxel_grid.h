#pragma once
// Streaming voxelization: points go into a cubic grid of edge `leaf_m` as they come; each voxel
// keeps sums, not points (the mean position, mean intensity, count, first and last time, the mean
// chainage, how many of its points were rail points and the mean camera colour of those that have
// one), so memory grows with the voxels, never
// with the points.
//
// Sort-based, in bounded chunks (docs/EXPORT.md): points are buffered as records with their 64-bit
// voxel key (21 bits an axis, +-2^20 voxels from the grid's origin: +-21 km at 2 cm); a full chunk
// is sorted by key with an LSD radix sort (only the key bits that vary in the chunk, 8 bits a
// pass), its equal keys are summed into a run of voxels sorted by key, and runs of similar size
// are merged (equal keys summed again), as in a log-structured merge: every access is sequential,
// where a hash table reads memory at random (on this machine a random access into hundreds of MB
// costs about 0.5 us). The runs a cascade of pairwise merges would join are merged in one k-way
// pass. The points' records, a chunk's sort and sums, the merges (cut into key ranges) and take()
// run in parts, one a thread (TBB; the voxels are the same to the bit whatever the number of
// threads). Buffers come from the PageCache (huge_page_array.h). take() gives the voxels sorted
// by key, that is by (i, j, k).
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

// One voxel of the finished map. No default member values, so that a tile's MapVoxels can be
// sized without a serial pass over hundreds of MB (HugePageAllocator::construct): `MapVoxel v;`
// is uninitialized, `MapVoxel v{};` is all zeros.
struct MapVoxel {
  Eigen::Vector3d p;          // mean position of its points (the grid's world frame): floor(p / leaf) == ijk
  Eigen::Vector3i ijk;        // the voxel: [ijk, ijk + 1) * leaf
  float intensity;            // mean intensity
  float chainage_m;           // mean chainage of its points, relative to the grid's chainage reference
  std::uint32_t count;        // points
  std::uint32_t rail;         // of which rail points
  double t_first_s, t_last_s;
  std::uint8_t rgb[3];        // mean camera colour of its coloured points (0 when not coloured)
  bool coloured;              // some point of it had a camera colour
};

// The voxels of a tile: hundreds of MB, in huge pages.
using MapVoxels = std::vector<MapVoxel, HugePageAllocator<MapVoxel>>;

// A point as it goes into a grid.
struct PointSample {
  Eigen::Vector3d p;
  double t_s;
  float intensity;
  float chainage_m;
  bool rail;
  bool coloured = false;               // rgb holds the point's camera colour
  std::uint8_t rgb[3] = {0, 0, 0};
};

class VoxelGrid {
 public:
  // Points buffered before a chunk is sorted (40 bytes each).
  static constexpr std::size_t kDefaultChunkPoints = std::size_t(1) << 20;
  // Throws std::invalid_argument for a leaf that is not positive or a chunk of no points.
  explicit VoxelGrid(double leaf_m, std::size_t chunk_points = kDefaultChunkPoints);

  double leaf() const { return leaf_; }
  // Distinct voxels so far (sorts and merges what is buffered: not free).
  std::size_t voxels();
  std::uint64_t points() const { return points_; }
  // Points refused because they lie beyond the key range.
  std::uint64_t outOfRange() const { return out_of_range_; }
  // The chunk buffer and the runs (bytes in use, not address space reserved).
  std::size_t memoryBytes() const;

  void add(const Eigen::Vector3d& p, float intensity, double t_s, float chainage_m, bool rail);
  // Points with their colours (PointSample::coloured).
  void add(const PointSample* points, std::size_t n);

  // The voxels, sorted by key ((i, j, k) lexicographically); the grid is left empty (counts reset,
  // memory given back).
  MapVoxels take();

  // A point in the chunk buffer (public for the sort's helpers).
  struct PointRecord {
    std::uint64_t key;
    float ox, oy, oz;  // offset from the voxel's minimum corner, metres
    float intensity;
    float chainage;
    std::uint8_t flags;  // bit 0 rail, bit 1 coloured
    std::uint8_t rgb[3];
    double t;
  };
  // A voxel's sums in a run.
  struct VoxelSum {
    std::uint64_t key;
    float sx, sy, sz;  // sums of the offsets from the voxel's minimum corner, metres
    float s_intensity;
    float s_chainage;
    std::uint32_t count;
    std::uint32_t rail;
    std::uint32_t coloured;      // points with a colour
    std::uint32_t sr, sg, sb;    // sums of their colours
    double t_first, t_last;
  };

 private:
  struct Run {
    HugePageArray<VoxelSum> v;
    std::size_t n = 0;
  };
  static bool keyOf(const Eigen::Vector3d& p, double inv_leaf, std::uint64_t& key, Eigen::Vector3d& frac);
  void flush();
  void compact(bool all);
  Run mergeRuns(std::size_t first);
  HugePageArray<VoxelSum> takeBuffer(std::size_t n);
  double leaf_, inv_leaf_;
  std::size_t chunk_points_;
  HugePageArray<PointRecord> chunk_;
  std::size_t chunk_n_ = 0;
  std::int64_t lo_[3], hi_[3];  // the chunk's key fields' range
  std::vector<Run> runs_;  // oldest (largest) first
  HugePageArray<VoxelSum> spare_;  // a freed run buffer of a chunk's size, for the next chunk
  std::uint64_t points_ = 0, out_of_range_ = 0;
};

// Voxel keys: 21 bits an axis with a bias, never 0 for a valid voxel.
constexpr int kVoxelKeyBits = 21;
constexpr std::int64_t kVoxelKeyBias = std::int64_t(1) << (kVoxelKeyBits - 1);

}  // namespace metroloc::mapping
