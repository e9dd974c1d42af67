#include "mapping/outlier_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>
#include <stdexcept>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "mapping/huge_page_array.h"

namespace metroloc::mapping {

namespace {

template <class T>
using BigVector = std::vector<T, HugePageAllocator<T>>;

constexpr std::uint64_t kFieldMask = (std::uint64_t(1) << kVoxelKeyBits) - 1;

std::uint64_t cellKey(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t b = kVoxelKeyBias;
  return ((std::uint64_t(x + b) & kFieldMask) << (2 * kVoxelKeyBits)) | ((std::uint64_t(y + b) & kFieldMask) << kVoxelKeyBits) |
         (std::uint64_t(z + b) & kFieldMask);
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
    // Cells and float positions relative to the first voxel (floats near 0 keep 0.01 mm; the
    // 21-bit cell fields span +-2^20 cells from it, +-52 km at a 0.1 m radius).
    const Eigen::Vector3d ref = v[0].p;
    HugePageArray<Keyed> keyed(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) {
        const Eigen::Vector3d p = (v[i].p - ref) * inv;
        keyed[i] = Keyed{cellKey(std::int64_t(std::floor(p.x())), std::int64_t(std::floor(p.y())), std::int64_t(std::floor(p.z()))),
                         static_cast<std::uint32_t>(i)};
      }
    });
    sortByCell(keyed);
    order.resize(n);
    x.resize(n), y.resize(n), z.resize(n);
    max_abs = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n), 0.0f,
        [&](const tbb::blocked_range<std::size_t>& r, float e) {
          for (std::size_t i = r.begin(); i < r.end(); ++i) {
            order[i] = keyed[i].second;
            const Eigen::Vector3d p = v[keyed[i].second].p - ref;
            x[i] = float(p.x()), y[i] = float(p.y()), z[i] = float(p.z());
            e = std::max({e, std::abs(x[i]), std::abs(y[i]), std::abs(z[i])});
          }
          return e;
        },
        [](float a, float b) { return std::max(a, b); });
    cells.reserve(n);  // address space: only the pages written are used
    for (std::size_t i = 0; i < n;) {
      std::size_t j = i;
      while (j < n && keyed[j].first == keyed[i].first) ++j;
      const std::uint64_t k = keyed[i].first;
      cells.push_back({k, std::int32_t(std::int64_t((k >> (2 * kVoxelKeyBits)) & kFieldMask) - kVoxelKeyBias),
                       std::int32_t(std::int64_t((k >> kVoxelKeyBits) & kFieldMask) - kVoxelKeyBias),
                       std::int32_t(std::int64_t(k & kFieldMask) - kVoxelKeyBias), std::uint32_t(i), std::uint32_t(j)});
      i = j;
    }
  }

  BigVector<std::uint32_t> order;  // sorted position -> voxel index
  BigVector<float> x, y, z;        // sorted order
  BigVector<Cell> cells;
  float max_abs = 0.0f;            // largest |coordinate| of x, y, z

 private:
  // By (key, index): a counting sort by the cell's x (a tile is a few thousand cells long; the
  // field has 21 bits), then each slab of one x sorted on its own (a few thousand voxels, in
  // cache, in parallel).
  static void sortByCell(HugePageArray<Keyed>& keyed) {
    const std::size_t n = keyed.size();
    const int shift = 2 * kVoxelKeyBits;
    std::uint64_t lo = ~std::uint64_t(0), hi = 0;
    for (const Keyed& k : keyed) lo = std::min(lo, k.first >> shift), hi = std::max(hi, k.first >> shift);
    std::vector<std::size_t> start(hi - lo + 2, 0);
    for (const Keyed& k : keyed) ++start[(k.first >> shift) - lo + 1];
    for (std::size_t s = 1; s < start.size(); ++s) start[s] += start[s - 1];
    HugePageArray<Keyed> out(n);
    {
      std::vector<std::size_t> at(start.begin(), start.end() - 1);
      for (const Keyed& k : keyed) out[at[(k.first >> shift) - lo]++] = k;
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, start.size() - 1), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t s = r.begin(); s < r.end(); ++s) std::sort(out.begin() + start[s], out.begin() + start[s + 1]);
    });
    keyed = std::move(out);
  }
};

// Squared distances from (px, py, pz) to n positions into out, and how many are at or below each
// of kLimits limits (one loop the compiler vectorizes: AVX2 where the CPU has it, the same IEEE
// single-precision operations, no FMA, so the same distances as the SSE2 version).
constexpr int kLimits = 9;
__attribute__((target_clones("avx2", "default"))) void squaredDistances(const float* __restrict cx, const float* __restrict cy,
                                                                        const float* __restrict cz, std::size_t n, float px, float py,
                                                                        float pz, const float* __restrict limits, float* __restrict out,
                                                                        std::uint32_t* __restrict count) {
  const float l0 = limits[0], l1 = limits[1], l2 = limits[2], l3 = limits[3], l4 = limits[4], l5 = limits[5], l6 = limits[6],
              l7 = limits[7], l8 = limits[8];
  std::uint32_t c0 = 0, c1 = 0, c2 = 0, c3 = 0, c4 = 0, c5 = 0, c6 = 0, c7 = 0, c8 = 0;
  for (std::size_t j = 0; j < n; ++j) {
    const float ex = cx[j] - px, ey = cy[j] - py, ez = cz[j] - pz;
    const float dd = ex * ex + ey * ey + ez * ez;
    out[j] = dd;
    c0 += dd <= l0, c1 += dd <= l1, c2 += dd <= l2, c3 += dd <= l3, c4 += dd <= l4;
    c5 += dd <= l5, c6 += dd <= l6, c7 += dd <= l7, c8 += dd <= l8;
  }
  count[0] = c0, count[1] = c1, count[2] = c2, count[3] = c3, count[4] = c4;
  count[5] = c5, count[6] = c6, count[7] = c7, count[8] = c8;
}

// The mean distance to k neighbours from the squared distances of n candidates, the voxel's own
// zero among them (it adds nothing), the k + 1 - n missing ones counted as `pad`. Each square
// root is rounded to float (sqrtf is correctly rounded) and the floats are summed exactly in a
// double (a few dozen, between 1e-7 and the radius), so the mean does not depend on their order.
float meanDistance(const float* d2, int n, int k, double pad) {
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += double(std::sqrt(d2[i]));
  return static_cast<float>((sum + (k + 1 - n) * pad) / k);
}

// The values of d[0..m) at or below `limit`, copied to out in order, stopping once `want` are
// copied (the caller knows how many there are); out has room for m + 16. With AVX-512, 16 at a
// time (a compare, a compress into a register, one full-width store: the compress straight to
// memory is microcoded on some CPUs); otherwise one at a time without a branch.
#if defined(__x86_64__)
__attribute__((target("avx512f"))) std::size_t copyAtOrBelowAvx512(const float* d, std::size_t m, float limit, std::size_t want,
                                                                     float* out) {
  const __m512 l = _mm512_set1_ps(limit);
  std::size_t n = 0;
  for (std::size_t j = 0; j < m && n < want; j += 16) {
    const __mmask16 in = j + 16 <= m ? __mmask16(0xffff) : __mmask16((1u << (m - j)) - 1);
    const __m512 v = _mm512_maskz_loadu_ps(in, d + j);
    const __mmask16 keep = _mm512_mask_cmp_ps_mask(in, v, l, _CMP_LE_OQ);
    _mm512_storeu_ps(out + n, _mm512_maskz_compress_ps(keep, v));
    n += std::size_t(__builtin_popcount(keep));
  }
  return n;
}
#endif

std::size_t copyAtOrBelow(const float* d, std::size_t m, float limit, std::size_t want, float* out) {
#if defined(__x86_64__)
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  if (avx512) return copyAtOrBelowAvx512(d, m, limit, want, out);
#endif
  std::size_t n = 0;
  for (std::size_t j = 0; j < m && n < want; ++j) {
    out[n] = d[j];
    n += d[j] <= limit ? 1 : 0;
  }
  return n;
}

// Candidate positions gathered into one contiguous block (one vectorized loop a voxel).
struct Block {
  std::vector<float> x, y, z;
  std::size_t n = 0;
  void clear() { n = 0; }
  void append(const CellIndex& index, std::uint32_t from, std::uint32_t to) {
    const std::size_t len = to - from;
    if (x.size() < n + len) x.resize(2 * (n + len)), y.resize(2 * (n + len)), z.resize(2 * (n + len));
    std::copy(index.x.begin() + from, index.x.begin() + to, x.begin() + n);
    std::copy(index.y.begin() + from, index.y.begin() + to, y.begin() + n);
    std::copy(index.z.begin() + from, index.z.begin() + to, z.begin() + n);
    n += len;
  }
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

  // Cells of half the radius. A voxel's 3 x 3 x 3 block of cells holds every voxel within h of
  // it (the near block), its 5 x 5 x 5 block every voxel within the radius (the full block, as
  // exact as a search of the whole tile). The near pass decides a voxel when its k nearest are
  // all within h (they are then its k nearest in the tile) and it has radius_min_neighbors
  // within the radius among the near candidates (a lower bound of its count): on a surface
  // scanned at about the leaf, nearly every voxel, with a tenth of the full block's candidates.
  const double h = 0.5 * config.radius_m;
  const CellIndex index(voxels, h);
  const std::size_t n = voxels.size();
  const float r2 = static_cast<float>(config.radius_m * config.radius_m);
  // The float positions are rounded (at most 2^-24 of max_abs an axis) and so are their squared
  // distances: a voxel outside the near block is more than h away exactly and more than h_safe
  // in floats.
  const double h_safe = h - 1e-6 * (double(index.max_abs) + h);
  const float near2 = h_safe > 0 ? static_cast<float>(h_safe * h_safe) : 0.0f;
  const int k = config.statistical_k;
  const int min_nb = config.radius_min_neighbors;
  BigVector<std::uint8_t> radius_out(n, 0);  // by sorted position
  BigVector<float> mean_knn(n, 0.0f);
  // Cells in key order (x, then y, then z): the cells (x+dx, y+dy, z-a..z+a) of a column are
  // neighbours in that order, and as the cells advance each column's first key only grows, so
  // one cursor a column walks forward through the cells and every column's voxels are one
  // contiguous range: 9 columns of 3 cells for the near block, 25 columns of 5 cells for the full
  // block (walked only when a voxel of the cell needs it).
  const auto& cells = index.cells;
  const std::size_t nc = cells.size();
  // Gathers the block of cell c (columns (x+dx, y+dy), |dx|, |dy| <= a, cells z-a..z+a, the
  // voxel's own column first) into b, moving cursor[d] to column d's first cell at or above z-a.
  auto gather = [&](const Cell& c, int a, bool first, std::size_t* cursor, Block& b) {
    b.clear();
    const int w = 2 * a + 1;
    for (int i = 0; i < w * w; ++i) {
      const int d = (i + (w * w) / 2) % (w * w);  // the centre column first
      const int dx = d / w - a, dy = d % w - a;
      const std::uint64_t lo = cellKey(c.x + dx, c.y + dy, c.z - a), hi = cellKey(c.x + dx, c.y + dy, c.z + a);
      if (first) {
        cursor[d] = std::size_t(std::lower_bound(cells.begin(), cells.end(), lo, [](const Cell& e, std::uint64_t key) { return e.key < key; }) -
                                cells.begin());
      } else {
        while (cursor[d] < nc && cells[cursor[d]].key < lo) ++cursor[d];
      }
      std::size_t e = cursor[d];
      while (e < nc && cells[e].key <= hi) ++e;
      if (e > cursor[d]) b.append(index, cells[cursor[d]].begin, cells[e - 1].end);
    }
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nc, 128), [&](const tbb::blocked_range<std::size_t>& range) {
    std::size_t near_cursor[9], full_cursor[25];
    bool full_started = false;
    Block near_block, full_block;
    std::vector<float> d2, sel;
    // limits[0]: the radius; [1]: the near limit; [2..8]: a ladder around the (k+1)-th squared
    // distance of the voxel before (a neighbour, so about the same).
    float limits[kLimits] = {r2, near2};
    float guess = near2;
    std::uint32_t count[kLimits];
    // The ladder: seven limits from half the guess up by factors of 1.3, none above `cap`.
    auto setLadder = [&](float g, float cap) {
      float ladder = 0.5f * g;
      for (int i = 2; i < kLimits; ++i, ladder *= 1.3f) limits[i] = std::min(ladder, cap);
    };
    // The mean distance to the k nearest among the m candidates in d2 (the voxel's own zero
    // among them) at or below limits[cap] (the radius, 0, or the near limit, 1), a missing one counted
    // as `pad`; the guess updated. The candidates at or below the lowest limit that has k + 1 of
    // them are copied out without a branch, then the largest dropped one at a time down to k + 1
    // (a branchless scan of about 11, two or three to drop) or, if many, selected: an insertion
    // per candidate would mispredict.
    auto nearest = [&](std::size_t m, int cap, double pad) {
      const std::uint32_t need = std::uint32_t(k) + 1;
      int li = cap;
      for (int i = kLimits - 1; i >= 2; --i)
        if (count[i] >= need) li = i;
      const float limit = limits[li];
      const std::size_t want = count[li];
      std::size_t n_sel = copyAtOrBelow(d2.data(), m, limit, want, sel.data());
      if (n_sel > 2 * std::size_t(need)) {
        std::nth_element(sel.begin(), sel.begin() + k, sel.begin() + n_sel);
        n_sel = need;
      }
      while (n_sel > need) {
        // The largest kept in a register (no load through `top`), so the selects are cmovs.
        std::size_t top = 0;
        float largest = sel[0];
        for (std::size_t j = 1; j < n_sel; ++j) {
          const bool above = sel[j] > largest;
          largest = above ? sel[j] : largest;
          top = above ? j : top;
        }
        sel[top] = sel[--n_sel];
      }
      if (n_sel == need) {
        float kth = 0.0f;
        for (std::size_t j = 0; j < n_sel; ++j) kth = std::max(kth, sel[j]);
        guess = kth;
      }
      return meanDistance(sel.data(), int(n_sel), k, pad);
    };
    for (std::size_t ci = range.begin(); ci < range.end(); ++ci) {
      const Cell& c = cells[ci];
      gather(c, 1, ci == range.begin(), near_cursor, near_block);
      const std::size_t mn = near_block.n;
      if (d2.size() < mn) d2.resize(2 * mn), sel.resize(2 * mn + 16);
      bool full_ready = false;
      for (std::uint32_t q = c.begin; q < c.end; ++q) {
        const float px = index.x[q], py = index.y[q], pz = index.z[q];
        // Near pass. The voxel itself is among the candidates, at distance 0.
        setLadder(guess, near2);
        squaredDistances(near_block.x.data(), near_block.y.data(), near_block.z.data(), mn, px, py, pz, limits, d2.data(), count);
        const bool radius_done = min_nb == 0 || static_cast<int>(count[0]) - 1 >= min_nb;
        bool stat_done = k == 0;
        if (k > 0 && radius_done && count[1] >= std::uint32_t(k) + 1) {
          mean_knn[q] = nearest(mn, 1, 0.0);
          stat_done = true;
        }
        if (radius_done && stat_done) continue;
        // Full pass over the 25 columns, every voxel within the radius.
        if (!full_ready) {
          gather(c, 2, !full_started, full_cursor, full_block);
          full_started = full_ready = true;
          if (d2.size() < full_block.n) d2.resize(2 * full_block.n), sel.resize(2 * full_block.n + 16);
        }
        const std::size_t m = full_block.n;
        setLadder(guess, r2);
        squaredDistances(full_block.x.data(), full_block.y.data(), full_block.z.data(), m, px, py, pz, limits, d2.data(), count);
        radius_out[q] = min_nb > 0 && static_cast<int>(count[0]) - 1 < min_nb;
        if (k > 0) mean_knn[q] = nearest(m, 0, config.radius_m);
      }
    }
  });

  BigVector<std::uint8_t> remove(n, 0);  // by voxel index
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
