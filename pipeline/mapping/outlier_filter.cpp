#include "mapping/outlier_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include "mapping/huge_page_array.h"

namespace metroloc::mapping {

namespace {

std::uint64_t cellKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t b = kVoxelKeyBias;
  constexpr std::uint64_t m = (std::uint64_t(1) << kVoxelKeyBits) - 1;
  return ((std::uint64_t(x + b) & m) << (2 * kVoxelKeyBits)) | ((std::uint64_t(y + b) & m) << kVoxelKeyBits) |
         (std::uint64_t(z + b) & m);
}

struct Keyed {
  std::uint64_t first;   // cell key
  std::uint32_t second;  // voxel index
  bool operator<(const Keyed& o) const { return first < o.first || (first == o.first && second < o.second); }
};

struct Cell {
  std::uint64_t key;
  std::int32_t x, y, z;
  std::uint32_t begin, end;
};

// Voxels sorted by cell (positions as floats relative to the first voxel, in sorted order), the
// cells in that order.
class CellIndex {
 public:
  CellIndex(const MapVoxels& v, double cell) {
    const double inv = 1.0 / cell;
    const std::size_t n = v.size();
    HugePageArray<Keyed> keyed(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
      keyed[i] = Keyed{cellKey(std::int64_t(std::floor(v[i].p.x() * inv)), std::int64_t(std::floor(v[i].p.y() * inv)),
                               std::int64_t(std::floor(v[i].p.z() * inv))),
                       static_cast<std::uint32_t>(i)};
    });
    tbb::parallel_sort(keyed.begin(), keyed.end());
    order.resize(n);
    x.resize(n), y.resize(n), z.resize(n);
    const Eigen::Vector3d ref = v[0].p;  // floats near 0 keep 0.01 mm
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
      order[i] = keyed[i].second;
      const Eigen::Vector3d p = v[keyed[i].second].p - ref;
      x[i] = float(p.x()), y[i] = float(p.y()), z[i] = float(p.z());
    });
    constexpr std::uint64_t m = (std::uint64_t(1) << kVoxelKeyBits) - 1;
    for (std::size_t i = 0; i < n;) {
      std::size_t j = i;
      while (j < n && keyed[j].first == keyed[i].first) ++j;
      const std::uint64_t k = keyed[i].first;
      cells.push_back({k, std::int32_t(std::int64_t((k >> (2 * kVoxelKeyBits)) & m) - kVoxelKeyBias),
                       std::int32_t(std::int64_t((k >> kVoxelKeyBits) & m) - kVoxelKeyBias),
                       std::int32_t(std::int64_t(k & m) - kVoxelKeyBias), std::uint32_t(i), std::uint32_t(j)});
      i = j;
    }
  }

  std::vector<std::uint32_t> order;  // sorted position -> voxel index
  std::vector<float> x, y, z;        // sorted order
  std::vector<Cell> cells;

};

}  // namespace

OutlierFilterResult filterOutliers(MapVoxels& voxels, const OutlierFilterConfig& config) {
  if (!(config.radius_m > 0)) throw std::invalid_argument("outlier filter: radius_m must be > 0");
  if (config.radius_min_neighbors < 0 || config.statistical_k < 0 || config.statistical_k > 64)
    throw std::invalid_argument("outlier filter: radius_min_neighbors must be >= 0 and statistical_k in 0..64");
  if (!(config.statistical_std_ratio > 0)) throw std::invalid_argument("outlier filter: statistical_std_ratio must be > 0");
  OutlierFilterResult r;
  r.input = voxels.size();
  if (voxels.empty() || (config.radius_min_neighbors == 0 && config.statistical_k == 0)) return r;

  const CellIndex index(voxels, config.radius_m);
  const std::size_t n = voxels.size();
  const float r2 = static_cast<float>(config.radius_m * config.radius_m);
  const int k = config.statistical_k;
  std::vector<std::uint8_t> radius_out(n, 0);  // by sorted position
  std::vector<float> mean_knn(n, 0.0f);
  // Cells in key order (x, then y, then z): the three cells (x+dx, y+dy, z-1..z+1) of a column are
  // neighbours in that order, and as the cells advance each column's first key only grows, so nine
  // cursors walk forward through the cells and every column's voxels are one contiguous range.
  const auto& cells = index.cells;
  const std::size_t nc = cells.size();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 256), [&](const tbb::blocked_range<std::size_t>& range) {
    std::size_t cursor[9];
    float best[64];
    std::vector<float> d2;
    for (std::size_t ci = range.begin(); ci < range.end(); ++ci) {
      const Cell& c = cells[ci];
      std::uint32_t from[9], to[9];
      std::size_t m = 0;
      for (int d = 0; d < 9; ++d) {
        const int dx = d / 3 - 1, dy = d % 3 - 1;
        const std::uint64_t lo = cellKey(c.x + dx, c.y + dy, c.z - 1), hi = cellKey(c.x + dx, c.y + dy, c.z + 1);
        if (ci == range.begin()) {
          cursor[d] = std::lower_bound(cells.begin(), cells.end(), lo, [](const Cell& a, std::uint64_t k) { return a.key < k; }) -
                      cells.begin();
        } else {
          while (cursor[d] < nc && cells[cursor[d]].key < lo) ++cursor[d];
        }
        std::size_t e = cursor[d];
        while (e < nc && cells[e].key <= hi) ++e;
        from[d] = e > cursor[d] ? cells[cursor[d]].begin : 0;
        to[d] = e > cursor[d] ? cells[e - 1].end : 0;
        m += to[d] - from[d];
      }
      if (d2.size() < m + 1) d2.resize(m + 1);
      for (std::uint32_t q = c.begin; q < c.end; ++q) {
        const float px = index.x[q], py = index.y[q], pz = index.z[q];
        // Squared distances to every candidate (a loop the compiler vectorizes), and how many are
        // within the radius.
        std::size_t within = 0, o = 0;
        std::size_t off[10];
        for (int d = 0; d < 9; ++d) {
          off[d] = o;
          const float* cx = index.x.data() + from[d];
          const float* cy = index.y.data() + from[d];
          const float* cz = index.z.data() + from[d];
          float* out = d2.data() + o;
          const std::size_t len = to[d] - from[d];
          std::size_t w = 0;
          for (std::size_t j = 0; j < len; ++j) {
            const float ex = cx[j] - px, ey = cy[j] - py, ez = cz[j] - pz;
            const float dd = ex * ex + ey * ey + ez * ez;
            out[j] = dd;
            w += dd <= r2 ? 1 : 0;
          }
          within += w;
          o += len;
        }
        off[9] = o;
        // The voxel itself is among them, at distance 0.
        const int neighbours = static_cast<int>(within) - 1;
        radius_out[q] = config.radius_min_neighbors > 0 && neighbours < config.radius_min_neighbors;
        if (k == 0) continue;
        // The k nearest within the radius, itself (one zero distance) excluded. The candidates come
        // column by column with the voxel's own column (d = 4) first, so the k-th distance shrinks
        // early, and blocks of 16 with none below it are skipped in one vectorized test.
        int found = 0;
        bool self = false;
        float limit = r2;
        auto take = [&](float d) {
          if (d > limit) return;
          if (d == 0.0f && !self) {
            self = true;
            return;
          }
          int i;
          if (found < k) {
            i = found++;
          } else {
            if (d >= best[k - 1]) return;
            i = k - 1;
          }
          while (i > 0 && best[i - 1] > d) best[i] = best[i - 1], --i;
          best[i] = d;
          if (found == k) limit = best[k - 1];
        };
        auto scan = [&](std::size_t a, std::size_t b) {
          std::size_t j = a;
          for (; j + 16 <= b; j += 16) {
            int below = 0;
            for (int t = 0; t < 16; ++t) below += d2[j + t] <= limit ? 1 : 0;
            if (below == 0) continue;
            for (int t = 0; t < 16; ++t) take(d2[j + t]);
          }
          for (; j < b; ++j) take(d2[j]);
        };
        scan(off[4], off[5]);
        scan(0, off[4]);
        scan(off[5], m);
        double sum = 0;
        for (int i = 0; i < k; ++i) sum += i < found ? std::sqrt(best[i]) : config.radius_m;
        mean_knn[q] = static_cast<float>(sum / k);
      }
    }
  });

  std::vector<std::uint8_t> remove(n, 0);  // by voxel index
  for (std::size_t q = 0; q < n; ++q)
    if (radius_out[q]) remove[index.order[q]] = 1, ++r.removed_radius;
  if (k > 0) {
    using Sums = std::pair<double, double>;
    const Sums s = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n), Sums{0.0, 0.0},
        [&](const tbb::blocked_range<std::size_t>& range, Sums acc) {
          for (std::size_t i = range.begin(); i < range.end(); ++i) acc.first += mean_knn[i], acc.second += double(mean_knn[i]) * mean_knn[i];
          return acc;
        },
        [](Sums a, const Sums& b) { return Sums{a.first + b.first, a.second + b.second}; });
    const double mean = s.first / n;
    const double sd = std::sqrt(std::max(0.0, s.second / n - mean * mean));
    const double limit = mean + config.statistical_std_ratio * sd;
    for (std::size_t q = 0; q < n; ++q)
      if (!radius_out[q] && mean_knn[q] > limit) remove[index.order[q]] = 1, ++r.removed_statistical;
  }
  std::size_t w = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (!remove[i]) voxels[w++] = voxels[i];
  voxels.resize(w);
  return r;
}

}  // namespace metroloc::mapping
