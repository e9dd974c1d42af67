#include "mapping/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

namespace metroloc::mapping {

namespace {

constexpr std::uint64_t kFieldMask = (std::uint64_t(1) << kVoxelKeyBits) - 1;

int bitWidth(std::uint64_t v) { return v == 0 ? 0 : 64 - __builtin_clzll(v); }

void resetRange(std::int64_t lo[3], std::int64_t hi[3]) {
  for (int a = 0; a < 3; ++a) lo[a] = std::int64_t(1) << 40, hi[a] = -(std::int64_t(1) << 40);
}

// The sort's two word buffers, shared by the grids of a thread (a stage adds from one thread).
std::uint64_t* sortWords(int which, std::size_t n) {
  thread_local HugePageArray<std::uint64_t> s[2];
  if (s[which].size() < n) s[which] = HugePageArray<std::uint64_t>(n);
  return s[which].data();
}

}  // namespace

VoxelGrid::VoxelGrid(double leaf_m, std::size_t chunk_points)
    : leaf_(leaf_m), inv_leaf_(1.0 / leaf_m), chunk_points_(chunk_points) {
  if (!(leaf_m > 0) || !std::isfinite(leaf_m)) throw std::invalid_argument("voxel leaf must be > 0");
  if (chunk_points == 0) throw std::invalid_argument("voxel grid: chunk of 0 points");
  resetRange(lo_, hi_);
}

bool VoxelGrid::keyOf(const Eigen::Vector3d& p, double inv_leaf, std::uint64_t& key, Eigen::Vector3d& frac) {
  const Eigen::Vector3d f = p * inv_leaf;
  const Eigen::Vector3d i(std::floor(f.x()), std::floor(f.y()), std::floor(f.z()));
  constexpr double lim = static_cast<double>(kVoxelKeyBias);
  if (!(std::abs(i.x()) < lim && std::abs(i.y()) < lim && std::abs(i.z()) < lim)) return false;
  key = (std::uint64_t(std::int64_t(i.x()) + kVoxelKeyBias) << (2 * kVoxelKeyBits)) |
        (std::uint64_t(std::int64_t(i.y()) + kVoxelKeyBias) << kVoxelKeyBits) | std::uint64_t(std::int64_t(i.z()) + kVoxelKeyBias);
  frac = f - i;
  return true;
}

void VoxelGrid::add(const Eigen::Vector3d& p, float intensity, double t_s, float chainage_m, bool rail) {
  const PointSample s{p, t_s, intensity, chainage_m, rail};
  add(&s, 1);
}

// The points' records are made in parallel blocks (TBB) straight into the chunk; a point out of
// the key range leaves a record of key 0 (never a voxel's), squeezed out after.
void VoxelGrid::add(const PointSample* points, std::size_t n) {
  if (chunk_.size() == 0) chunk_ = HugePageArray<PointRecord>(chunk_points_);
  struct Range {
    std::int64_t lo[3], hi[3];
    std::size_t refused = 0;
    Range() { resetRange(lo, hi); }
    void join(const Range& o) {
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], o.lo[a]), hi[a] = std::max(hi[a], o.hi[a]);
      refused += o.refused;
    }
  };
  while (n > 0) {
    const std::size_t m = std::min(n, chunk_points_ - chunk_n_);
    PointRecord* out = chunk_.data() + chunk_n_;
    auto fill = [&](std::size_t begin, std::size_t end, Range& rg) {
      for (std::size_t i = begin; i < end; ++i) {
        std::uint64_t key;
        Eigen::Vector3d frac;
        const PointSample& s = points[i];
        PointRecord& r = out[i];
        if (!keyOf(s.p, inv_leaf_, key, frac)) {
          r.key = 0;
          ++rg.refused;
          continue;
        }
        const std::int64_t f[3] = {std::int64_t(key >> (2 * kVoxelKeyBits)), std::int64_t((key >> kVoxelKeyBits) & kFieldMask),
                                   std::int64_t(key & kFieldMask)};
        for (int a = 0; a < 3; ++a) rg.lo[a] = std::min(rg.lo[a], f[a]), rg.hi[a] = std::max(rg.hi[a], f[a]);
        r.key = key;
        r.ox = static_cast<float>(frac.x() * leaf_);
        r.oy = static_cast<float>(frac.y() * leaf_);
        r.oz = static_cast<float>(frac.z() * leaf_);
        r.intensity = s.intensity;
        r.chainage = s.chainage_m;
        r.flags = std::uint8_t((s.rail ? 1u : 0u) | (s.coloured ? 2u : 0u));
        for (int c = 0; c < 3; ++c) r.rgb[c] = s.rgb[c];
        r.t = s.t_s;
      }
    };
    Range rg;
    if (m < (std::size_t(1) << 15)) {
      fill(0, m, rg);
    } else {
      rg = tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, m, std::size_t(1) << 13), Range(),
          [&](const tbb::blocked_range<std::size_t>& r, Range acc) {
            fill(r.begin(), r.end(), acc);
            return acc;
          },
          [](Range a, const Range& b) {
            a.join(b);
            return a;
          });
    }
    std::size_t kept = m;
    if (rg.refused > 0) kept = std::remove_if(out, out + m, [](const PointRecord& r) { return r.key == 0; }) - out;
    for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], rg.lo[a]), hi_[a] = std::max(hi_[a], rg.hi[a]);
    chunk_n_ += kept;
    points_ += kept;
    out_of_range_ += m - kept;
    points += m;
    n -= m;
    if (chunk_n_ == chunk_points_) flush();
  }
}

namespace {

// How many parts (one a thread, at most 8) n items are cut into: one under 64 Ki.
std::size_t partsFor(std::size_t n) {
  return n < (std::size_t(1) << 16) ? 1 : std::size_t(std::clamp(tbb::this_task_arena::max_concurrency(), 1, 8));
}

// Runs f(t) for the parts t of [0, parts), in parallel (TBB) when there are several.
template <class F>
void forParts(std::size_t parts, F&& f) {
  if (parts == 1) f(std::size_t(0));
  else tbb::parallel_for(std::size_t(0), parts, f);
}

// Sums the points of each voxel, the chunk's records read in sorted order (keyAt(i): the i-th
// packed relative key; recordAt(i): its record), into out; returns the number of voxels. Part t
// starts at its first voxel boundary at or after n t / parts and is written from that slot on (a
// part has no more voxels than points), then moved down.
template <class KeyAt, class RecordAt>
std::size_t sumSorted(std::size_t n, std::size_t parts, KeyAt keyAt, RecordAt recordAt, const std::int64_t lo[3], int by,
                      int bz, VoxelGrid::VoxelSum* out) {
  using VoxelSum = VoxelGrid::VoxelSum;
  const std::uint64_t mz = (std::uint64_t(1) << bz) - 1, my = (std::uint64_t(1) << by) - 1;
  std::vector<std::size_t> from(parts + 1), written(parts);
  for (std::size_t t = 0; t <= parts; ++t) {
    std::size_t i = t == parts ? n : n * t / parts;
    while (i > 0 && i < n && keyAt(i) == keyAt(i - 1)) ++i;
    from[t] = std::max(i, t > 0 ? from[t - 1] : std::size_t(0));
  }
  forParts(parts, [&](std::size_t t) {
    std::size_t m = from[t];
    const std::size_t end = from[t + 1];
    for (std::size_t i = from[t]; i < end;) {
      const std::uint64_t rk = keyAt(i);
      VoxelSum s{};
      s.key = (std::uint64_t((rk >> (by + bz)) + lo[0]) << (2 * kVoxelKeyBits)) |
              (std::uint64_t(((rk >> bz) & my) + lo[1]) << kVoxelKeyBits) | std::uint64_t((rk & mz) + lo[2]);
      s.t_first = recordAt(i, end).t;
      s.t_last = s.t_first;
      for (; i < end && keyAt(i) == rk; ++i) {
        const VoxelGrid::PointRecord& r = recordAt(i, end);
        s.sx += r.ox, s.sy += r.oy, s.sz += r.oz;
        s.s_intensity += r.intensity;
        s.s_chainage += r.chainage;
        s.count += 1;
        s.rail += r.flags & 1u;
        if (r.flags & 2u) s.coloured += 1, s.sr += r.rgb[0], s.sg += r.rgb[1], s.sb += r.rgb[2];
        s.t_first = std::min(s.t_first, r.t);
        s.t_last = std::max(s.t_last, r.t);
      }
      out[m++] = s;
    }
    written[t] = m - from[t];
  });
  std::size_t m = written[0];
  for (std::size_t t = 1; t < parts; ++t) {
    if (m != from[t]) std::memmove(out + m, out + from[t], written[t] * sizeof(VoxelSum));
    m += written[t];
  }
  return m;
}

}  // namespace

// Sorts the chunk by key and sums its equal keys into a new run. The sort moves 8-byte words, not
// the 40-byte records: each point's key relative to the chunk's minimum, packed into the bits that
// vary ((i, j, k) order kept), above its index in the chunk. An LSD radix sort of 11-bit digits
// over the key bits only (stable, so a voxel's points stay in the order they came; digits that
// are the same everywhere skipped), then the sums read the records by index. In parallel (TBB)
// over a few parts of the chunk: each radix pass counts and scatters part by part, and the sums
// are made part by part with the parts cut at voxel boundaries, so the voxels are the same to the
// bit whatever the number of threads.
void VoxelGrid::flush() {
  const std::size_t n = chunk_n_;
  if (n == 0) return;
  const int bz = bitWidth(std::uint64_t(hi_[2] - lo_[2])), by = bitWidth(std::uint64_t(hi_[1] - lo_[1]));
  const int bits = bitWidth(std::uint64_t(hi_[0] - lo_[0])) + by + bz;
  const int ib = std::max(1, bitWidth(std::uint64_t(n - 1)));  // the index's bits
  const std::size_t parts = partsFor(n);
  auto partBegin = [&](std::size_t t) { return n * t / parts; };
  const PointRecord* rec = chunk_.data();
  const std::int64_t lo0 = lo_[0], lo1 = lo_[1], lo2 = lo_[2];
  auto relativeKey = [&](std::uint64_t k) {
    return ((std::uint64_t(std::int64_t(k >> (2 * kVoxelKeyBits)) - lo0)) << (by + bz)) |
           ((std::uint64_t(std::int64_t((k >> kVoxelKeyBits) & kFieldMask) - lo1)) << bz) |
           std::uint64_t(std::int64_t(k & kFieldMask) - lo2);
  };
  Run run;
  run.v = takeBuffer(n);
  if (bits + ib > 64) {
    // Keys and indices do not fit one word (a chunk spread over kilometres): a comparison sort.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = {relativeKey(rec[i].key), std::uint32_t(i)};
    std::sort(order.begin(), order.end());
    run.n = sumSorted(
        n, parts, [&](std::size_t i) { return order[i].first; },
        [&](std::size_t i, std::size_t) -> const PointRecord& { return rec[order[i].second]; }, lo_, by, bz, run.v.data());
  } else {
    constexpr int kDigit = 11, kBuckets = 1 << kDigit;
    const int passes = (bits + kDigit - 1) / kDigit;
    std::uint64_t* a = sortWords(0, chunk_points_);
    std::uint64_t* b = sortWords(1, chunk_points_);
    forParts(parts, [&](std::size_t t) {
      for (std::size_t i = partBegin(t); i < partBegin(t + 1); ++i) a[i] = (relativeKey(rec[i].key) << ib) | i;
    });
    std::vector<std::size_t> hist(parts * kBuckets);
    for (int p = 0; p < passes; ++p) {
      const int shift = ib + p * kDigit;
      forParts(parts, [&](std::size_t t) {
        std::size_t* h = hist.data() + t * kBuckets;
        std::fill(h, h + kBuckets, 0);
        for (std::size_t i = partBegin(t); i < partBegin(t + 1); ++i) ++h[(a[i] >> shift) & (kBuckets - 1)];
      });
      const std::size_t d0 = (a[0] >> shift) & (kBuckets - 1);
      std::size_t same = 0;
      for (std::size_t t = 0; t < parts; ++t) same += hist[t * kBuckets + d0];
      if (same == n) continue;
      // Part t's first slot for digit d: after every smaller digit, and digit d of parts before t.
      std::size_t sum = 0;
      for (int d = 0; d < kBuckets; ++d)
        for (std::size_t t = 0; t < parts; ++t) {
          const std::size_t c = hist[t * kBuckets + d];
          hist[t * kBuckets + d] = sum;
          sum += c;
        }
      forParts(parts, [&](std::size_t t) {
        std::size_t* h = hist.data() + t * kBuckets;
        for (std::size_t i = partBegin(t); i < partBegin(t + 1); ++i) b[h[(a[i] >> shift) & (kBuckets - 1)]++] = a[i];
      });
      std::swap(a, b);
    }
    const std::uint64_t mi = (std::uint64_t(1) << ib) - 1;
    constexpr std::size_t kAhead = 16;  // the records are read out of order: ask for them early
    run.n = sumSorted(
        n, parts, [&](std::size_t i) { return a[i] >> ib; },
        [&](std::size_t i, std::size_t end) -> const PointRecord& {
          if (i + kAhead < end) __builtin_prefetch(rec + (a[i + kAhead] & mi));
          return rec[a[i] & mi];
        },
        lo_, by, bz, run.v.data());
  }
  chunk_n_ = 0;
  resetRange(lo_, hi_);
  runs_.push_back(std::move(run));
  compact(false);
}

namespace {

void addSums(VoxelGrid::VoxelSum& s, const VoxelGrid::VoxelSum& t) {
  s.sx += t.sx, s.sy += t.sy, s.sz += t.sz;
  s.s_intensity += t.s_intensity;
  s.s_chainage += t.s_chainage;
  s.count += t.count;
  s.rail += t.rail;
  s.coloured += t.coloured, s.sr += t.sr, s.sg += t.sg, s.sb += t.sb;
  s.t_first = std::min(s.t_first, t.t_first);
  s.t_last = std::max(s.t_last, t.t_last);
}

// Merges k sorted ranges [x[r], e[r]) into o, each voxel written as convert(sums, *o) (equal
// keys summed in range order: oldest run first, so a voxel's sums do not depend on how the key
// range was cut); returns the end of o.
template <class T, class Convert>
T* mergeRanges(const VoxelGrid::VoxelSum** x, const VoxelGrid::VoxelSum** e, std::size_t k, T* o, Convert convert) {
  using VoxelSum = VoxelGrid::VoxelSum;
  if (k == 2) {  // the common case, without the scan over heads
    const VoxelSum *a = x[0], *ae = e[0], *b = x[1], *be = e[1];
    while (a < ae && b < be) {
      if (a->key < b->key) {
        convert(*a++, *o++);
      } else if (b->key < a->key) {
        convert(*b++, *o++);
      } else {
        VoxelSum s = *a++;
        addSums(s, *b++);
        convert(s, *o++);
      }
    }
    for (; a < ae; ++a) convert(*a, *o++);
    for (; b < be; ++b) convert(*b, *o++);
    return o;
  }
  for (;;) {
    std::uint64_t m = ~std::uint64_t(0);
    for (std::size_t r = 0; r < k; ++r)
      if (x[r] < e[r]) m = std::min(m, x[r]->key);
    if (m == ~std::uint64_t(0)) return o;
    std::size_t r = 0;
    while (!(x[r] < e[r] && x[r]->key == m)) ++r;
    VoxelSum s = *x[r]++;
    for (++r; r < k; ++r)
      if (x[r] < e[r] && x[r]->key == m) addSums(s, *x[r]++);
    convert(s, *o++);
  }
}

// The map voxel of a voxel's sums.
void toMapVoxel(const VoxelGrid::VoxelSum& s, double leaf, double inv, MapVoxel& v) {
  const std::int64_t ijk[3] = {std::int64_t((s.key >> (2 * kVoxelKeyBits)) & kFieldMask) - kVoxelKeyBias,
                               std::int64_t((s.key >> kVoxelKeyBits) & kFieldMask) - kVoxelKeyBias,
                               std::int64_t(s.key & kFieldMask) - kVoxelKeyBias};
  const double sums[3] = {s.sx, s.sy, s.sz};
  const double n = s.count;
  for (int a = 0; a < 3; ++a) {
    // The mean offset, kept inside the voxel as floor(p / leaf) sees it (float sums may round
    // up to the leaf itself, and ijk * leaf / leaf may round below ijk).
    double p = double(ijk[a]) * leaf + std::clamp(sums[a] / n, 0.0, leaf * (1.0 - 1e-9));
    while (std::floor(p * inv) < double(ijk[a])) p = std::nextafter(p, INFINITY);
    while (std::floor(p * inv) > double(ijk[a])) p = std::nextafter(p, -INFINITY);
    v.p[a] = p;
    v.ijk[a] = int(ijk[a]);
  }
  v.intensity = static_cast<float>(s.s_intensity / n);
  v.chainage_m = static_cast<float>(s.s_chainage / n);
  v.count = s.count;
  v.rail = s.rail;
  v.t_first_s = s.t_first;
  v.t_last_s = s.t_last;
  v.coloured = s.coloured > 0;
  const std::uint32_t colour_sums[3] = {s.sr, s.sg, s.sb};
  for (int c = 0; c < 3; ++c) v.rgb[c] = v.coloured ? std::uint8_t((colour_sums[c] + s.coloured / 2) / s.coloured) : 0;
}

// One pass over the sorted runs (begin, size) into out (room for the sum of their sizes), each
// voxel written as convert(sums, out[i]): the key range is cut into parts at keys of the largest
// run, one part a thread (TBB), each written from its upper-bound slot and then moved down.
// Returns the number of voxels.
template <class T, class Convert>
std::size_t mergeSortedRuns(const std::vector<std::pair<const VoxelGrid::VoxelSum*, std::size_t>>& runs, T* out, Convert convert) {
  using VoxelSum = VoxelGrid::VoxelSum;
  const std::size_t k = runs.size();
  std::size_t total = 0, big = 0;
  for (std::size_t r = 0; r < k; ++r) {
    total += runs[r].second;
    if (runs[r].second > runs[big].second) big = r;
  }
  const std::size_t parts = partsFor(total);
  // bound[t * k + r]: run r's first voxel of part t.
  std::vector<std::size_t> bound((parts + 1) * k), written(parts);
  for (std::size_t r = 0; r < k; ++r) {
    const VoxelSum* v = runs[r].first;
    const std::size_t n = runs[r].second;
    bound[r] = 0;
    bound[parts * k + r] = n;
    for (std::size_t t = 1; t < parts; ++t) {
      const std::uint64_t key = runs[big].first[runs[big].second * t / parts].key;
      bound[t * k + r] = std::lower_bound(v, v + n, key, [](const VoxelSum& a, std::uint64_t q) { return a.key < q; }) - v;
    }
  }
  auto slot = [&](std::size_t t) {
    std::size_t s = 0;
    for (std::size_t r = 0; r < k; ++r) s += bound[t * k + r];
    return s;
  };
  auto part = [&](std::size_t t) {
    std::vector<const VoxelSum*> x(k), e(k);
    for (std::size_t r = 0; r < k; ++r) {
      x[r] = runs[r].first + bound[t * k + r];
      e[r] = runs[r].first + bound[(t + 1) * k + r];
    }
    T* o = out + slot(t);
    written[t] = mergeRanges(x.data(), e.data(), k, o, convert) - o;
  };
  if (parts == 1) part(0);
  else tbb::parallel_for(std::size_t(0), parts, part);
  std::size_t m = written[0];
  for (std::size_t t = 1; t < parts; ++t) {
    const std::size_t from = slot(t);
    if (m != from) std::memmove(static_cast<void*>(out + m), out + from, written[t] * sizeof(T));
    m += written[t];
  }
  return m;
}

}  // namespace

// The runs [first, end) merged into one.
VoxelGrid::Run VoxelGrid::mergeRuns(std::size_t first) {
  std::vector<std::pair<const VoxelSum*, std::size_t>> in;
  std::size_t total = 0;
  for (std::size_t r = first; r < runs_.size(); ++r) in.emplace_back(runs_[r].v.data(), runs_[r].n), total += runs_[r].n;
  Run out;
  out.v = takeBuffer(total);
  out.n = mergeSortedRuns(in, out.v.data(), [](const VoxelSum& s, VoxelSum& o) { o = s; });
  return out;
}

// A run's buffer: the spare one when it is large enough (fresh pages cost the kernel's zeroing,
// the largest share of the voxelization's time), else new.
HugePageArray<VoxelGrid::VoxelSum> VoxelGrid::takeBuffer(std::size_t n) {
  if (spare_.size() >= n) return std::move(spare_);
  return HugePageArray<VoxelSum>(n);
}

// Merges the newest runs in one pass: as many as a merge of two at a time would, each merged
// run while the one before it is at most twice as large (all: down to one run).
void VoxelGrid::compact(bool all) {
  if (runs_.size() < 2) return;
  std::size_t first = runs_.size() - 1, acc = runs_.back().n;
  while (first > 0 && (all || runs_[first - 1].n <= 2 * acc)) acc += runs_[--first].n;
  if (first + 1 == runs_.size()) return;
  Run m = mergeRuns(first);
  // Keep one freed buffer of a chunk's size for the next chunk's run; the rest go back.
  for (std::size_t r = first; r < runs_.size(); ++r)
    if (runs_[r].v.size() >= chunk_points_ && runs_[r].v.size() <= 2 * chunk_points_ && spare_.size() < chunk_points_)
      spare_ = std::move(runs_[r].v);
  runs_.resize(first);
  runs_.push_back(std::move(m));
}

std::size_t VoxelGrid::voxels() {
  flush();
  compact(true);
  return runs_.empty() ? 0 : runs_.front().n;
}

std::size_t VoxelGrid::memoryBytes() const {
  std::size_t b = chunk_.bytes() + spare_.bytes();
  for (const Run& r : runs_) b += r.n * sizeof(VoxelSum);
  return b;
}

// The last runs are merged straight into the map voxels (no merged run first: one pass and one
// tile-sized buffer of fresh pages fewer).
MapVoxels VoxelGrid::take() {
  flush();
  MapVoxels out;
  const double leaf = leaf_, inv = inv_leaf_;
  auto convert = [leaf, inv](const VoxelSum& s, MapVoxel& v) { toMapVoxel(s, leaf, inv, v); };
  if (runs_.size() == 1) {
    const Run& run = runs_.front();
    out.resize(run.n);
    // In parallel blocks: the voxels' pages are first touched here, by both threads.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, run.n, 1 << 16), [&](const tbb::blocked_range<std::size_t>& range) {
      for (std::size_t i = range.begin(); i < range.end(); ++i) convert(run.v[i], out[i]);
    });
  } else if (runs_.size() > 1) {
    std::vector<std::pair<const VoxelSum*, std::size_t>> in;
    std::size_t total = 0;
    for (const Run& r : runs_) in.emplace_back(r.v.data(), r.n), total += r.n;
    out.resize(total);  // MapVoxel has no default values: the pages past the voxels are never touched
    out.resize(mergeSortedRuns(in, out.data(), convert));
  }
  runs_.clear();
  spare_ = HugePageArray<VoxelSum>();
  chunk_ = HugePageArray<PointRecord>();
  chunk_n_ = 0;
  resetRange(lo_, hi_);
  points_ = 0;
  out_of_range_ = 0;
  return out;
}

}  // namespace metroloc::mapping
