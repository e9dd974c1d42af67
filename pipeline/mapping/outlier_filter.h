#pragma once
// Outlier filters on the voxels of a map, the two PCL has (RadiusOutlierRemoval and
// StatisticalOutlierRemoval), computed here over a grid of cells radius_m / 2 wide: a voxel's
// 3 x 3 x 3 block of cells decides it when its k nearest lie within half the radius (nearly
// always on a scanned surface), its 5 x 5 x 5 block (every voxel within the radius) otherwise,
// with the same result as a search of the whole tile (PCL builds a kd-tree of the whole cloud:
// slower and several times the memory at these sizes, docs/EXPORT.md and docs/BENCHMARKS.md):
//
//  - radius: a voxel with fewer than `radius_min_neighbors` other voxels within `radius_m` is an
//    outlier (range noise leaves lone voxels off the surfaces);
//  - statistical: each voxel's mean distance to its `statistical_k` nearest voxels within
//    radius_m (a missing neighbour counts as radius_m: PCL searches without a bound), and a
//    voxel whose mean is above mean + statistical_std_ratio * standard deviation (over all the
//    voxels) is an outlier.
//
// Both are computed on the same input (not one after the other); a voxel the radius filter
// removes is counted there, one only the statistical filter removes is counted there.
#include <cstddef>
#include <vector>

#include "mapping/voxel_grid.h"

namespace metroloc::mapping {

struct OutlierFilterConfig {
  double radius_m = 0.1;
  int radius_min_neighbors = 2;   // 0: radius filter off
  int statistical_k = 8;          // 0: statistical filter off
  double statistical_std_ratio = 3.0;
};

struct OutlierFilterResult {
  std::size_t input = 0;
  std::size_t removed_radius = 0;
  std::size_t removed_statistical = 0;
  std::size_t kept() const { return input - removed_radius - removed_statistical; }
};

// Removes the outliers from `voxels` (order kept). Runs in parallel (TBB). Throws
// std::invalid_argument for a radius that is not positive or negative counts.
OutlierFilterResult filterOutliers(MapVoxels& voxels, const OutlierFilterConfig& config);

}  // namespace metroloc::mapping
