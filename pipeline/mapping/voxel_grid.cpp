#include "mapping/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

namespace metroloc::mapping {

namespace {

constexpr std::uint64_t kFieldMask = (std::uint64_t(1) << kVoxelKeyBits) - 1;

int bitWidth(std::uint64_t v) { return v == 0 ? 0 : 64 - __builtin_clzll(v); }

void resetRange(std::int64_t lo[3], std::int64_t hi[3]) {
  for (int a = 0; a < 3; ++a) lo[a] = std::int64_t(1) << 40, hi[a] = -(std::int64_t(1) << 40);
}

// The sort's second buffer, shared by the grids of a thread (a stage adds from one thread).
HugePageArray<VoxelGrid::PointRecord>& scratch(std::size_t n) {
  thread_local HugePageArray<VoxelGrid::PointRecord> s;
  if (s.size() < n) s = HugePageArray<VoxelGrid::PointRecord>(n);
  return s;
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

void VoxelGrid::add(const PointSample* points, std::size_t n) {
  if (chunk_.size() == 0) chunk_ = HugePageArray<PointRecord>(chunk_points_);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key;
    Eigen::Vector3d frac;
    const PointSample& s = points[i];
    if (!keyOf(s.p, inv_leaf_, key, frac)) {
      ++out_of_range_;
      continue;
    }
    const std::int64_t f[3] = {std::int64_t(key >> (2 * kVoxelKeyBits)), std::int64_t((key >> kVoxelKeyBits) & kFieldMask),
                               std::int64_t(key & kFieldMask)};
    for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], f[a]), hi_[a] = std::max(hi_[a], f[a]);
    PointRecord& r = chunk_[chunk_n_++];
    r.key = key;
    r.ox = static_cast<float>(frac.x() * leaf_);
    r.oy = static_cast<float>(frac.y() * leaf_);
    r.oz = static_cast<float>(frac.z() * leaf_);
    r.intensity = s.intensity;
    r.chainage = s.chainage_m;
    r.flags = std::uint8_t((s.rail ? 1u : 0u) | (s.coloured ? 2u : 0u));
    for (int c = 0; c < 3; ++c) r.rgb[c] = s.rgb[c];
    r.t = s.t_s;
    ++points_;
    if (chunk_n_ == chunk_points_) flush();
  }
}

// Sorts the chunk by key and sums its equal keys into a new run. In parallel (TBB) over a few
// parts of the chunk: each radix pass counts and scatters part by part (stable, so the points of
// a voxel are summed in the order they came, whatever the number of threads), and the sums are
// made part by part with the parts cut at voxel boundaries.
void VoxelGrid::flush() {
  const std::size_t n = chunk_n_;
  if (n == 0) return;
  // The key relative to the chunk's minimum, packed into the bits that vary: (i, j, k) order kept.
  const int bz = bitWidth(std::uint64_t(hi_[2] - lo_[2])), by = bitWidth(std::uint64_t(hi_[1] - lo_[1]));
  const int bits = bitWidth(std::uint64_t(hi_[0] - lo_[0])) + by + bz;
  constexpr int kDigit = 8, kBuckets = 1 << kDigit;
  const int passes = (bits + kDigit - 1) / kDigit;
  const std::size_t parts = n < (std::size_t(1) << 16) ? 1 : std::size_t(std::clamp(tbb::this_task_arena::max_concurrency(), 1, 8));
  auto partBegin = [&](std::size_t t) { return n * t / parts; };
  auto forParts = [&](auto&& f) {
    if (parts == 1) f(std::size_t(0));
    else tbb::parallel_for(std::size_t(0), parts, f);
  };
  PointRecord* a = chunk_.data();
  const std::int64_t lo0 = lo_[0], lo1 = lo_[1], lo2 = lo_[2];
  forParts([&](std::size_t t) {
    for (std::size_t i = partBegin(t); i < partBegin(t + 1); ++i) {
      const std::uint64_t k = a[i].key;
      a[i].key = ((std::uint64_t(std::int64_t(k >> (2 * kVoxelKeyBits)) - lo0)) << (by + bz)) |
                 ((std::uint64_t(std::int64_t((k >> kVoxelKeyBits) & kFieldMask) - lo1)) << bz) |
                 std::uint64_t(std::int64_t(k & kFieldMask) - lo2);
    }
  });
  PointRecord* b = scratch(chunk_points_).data();
  std::vector<std::size_t> hist(parts * kBuckets);
  for (int p = 0; p < passes; ++p) {
    const int shift = p * kDigit;
    forParts([&](std::size_t t) {
      std::size_t* h = hist.data() + t * kBuckets;
      std::fill(h, h + kBuckets, 0);
      for (std::size_t i = partBegin(t); i < partBegin(t + 1); ++i) ++h[(a[i].key >> shift) & (kBuckets - 1)];
    });
    const std::size_t d0 = (a[0].key >> shift) & (kBuckets - 1);
    std::size_t same = 0;
    for (std::size_t t = 0; t < parts; ++t) same += hist[t * kBuckets + d0];
    if (same == n) continue;  // the digit is the same everywhere
    // Part t's first slot for digit d: after every smaller digit, and digit d of parts before t.
    std::size_t sum = 0;
    for (int d = 0; d < kBuckets; ++d)
      for (std::size_t t = 0; t < parts; ++t) {
        const std::size_t c = hist[t * kBuckets + d];
        hist[t * kBuckets + d] = sum;
        sum += c;
      }
    forParts([&](std::size_t t) {
      std::size_t* h = hist.data() + t * kBuckets;
      for (std::size_t i = partBegin(t); i < partBegin(t + 1); ++i) b[h[(a[i].key >> shift) & (kBuckets - 1)]++] = a[i];
    });
    std::swap(a, b);
  }
  // Equal keys summed, the full key back: part t from its first voxel boundary at or after its
  // start, written from that slot on (a part has no more voxels than points), then moved down.
  Run run;
  run.v = HugePageArray<VoxelSum>(n);
  const std::uint64_t mz = (std::uint64_t(1) << bz) - 1, my = (std::uint64_t(1) << by) - 1;
  VoxelSum* out = run.v.data();
  std::vector<std::size_t> from(parts + 1), written(parts);
  for (std::size_t t = 0; t <= parts; ++t) {
    std::size_t i = t == parts ? n : partBegin(t);
    while (i > 0 && i < n && a[i].key == a[i - 1].key) ++i;
    from[t] = std::max(i, t > 0 ? from[t - 1] : std::size_t(0));
  }
  forParts([&](std::size_t t) {
    std::size_t m = from[t];
    for (std::size_t i = from[t]; i < from[t + 1];) {
      const std::uint64_t rk = a[i].key;
      VoxelSum s{};
      s.key = (std::uint64_t((rk >> (by + bz)) + lo0) << (2 * kVoxelKeyBits)) |
              (std::uint64_t(((rk >> bz) & my) + lo1) << kVoxelKeyBits) | std::uint64_t((rk & mz) + lo2);
      s.t_first = a[i].t;
      s.t_last = a[i].t;
      for (; i < n && a[i].key == rk; ++i) {
        const PointRecord& r = a[i];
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
  run.n = m;
  chunk_n_ = 0;
  resetRange(lo_, hi_);
  runs_.push_back(std::move(run));
  compact(false);
}

VoxelGrid::Run VoxelGrid::merge(const Run& a, const Run& b) {
  Run r;
  r.v = HugePageArray<VoxelSum>(a.n + b.n);  // address space; only the pages written are used
  const VoxelSum *x = a.v.data(), *xe = x + a.n, *y = b.v.data(), *ye = y + b.n;
  VoxelSum* o = r.v.data();
  while (x < xe && y < ye) {
    if (x->key < y->key) {
      *o++ = *x++;
    } else if (y->key < x->key) {
      *o++ = *y++;
    } else {
      VoxelSum s = *x++;
      const VoxelSum& t = *y++;
      s.sx += t.sx, s.sy += t.sy, s.sz += t.sz;
      s.s_intensity += t.s_intensity;
      s.s_chainage += t.s_chainage;
      s.count += t.count;
      s.rail += t.rail;
      s.coloured += t.coloured, s.sr += t.sr, s.sg += t.sg, s.sb += t.sb;
      s.t_first = std::min(s.t_first, t.t_first);
      s.t_last = std::max(s.t_last, t.t_last);
      *o++ = s;
    }
  }
  if (x < xe) std::memcpy(o, x, (xe - x) * sizeof(VoxelSum)), o += xe - x;
  if (y < ye) std::memcpy(o, y, (ye - y) * sizeof(VoxelSum)), o += ye - y;
  r.n = o - r.v.data();
  return r;
}

// Merges the newest runs while the one before is at most twice as large (all: down to one run).
void VoxelGrid::compact(bool all) {
  while (runs_.size() >= 2 && (all || runs_[runs_.size() - 2].n <= 2 * runs_.back().n)) {
    Run m = merge(runs_[runs_.size() - 2], runs_.back());
    runs_.pop_back();
    runs_.back() = std::move(m);
  }
}

std::size_t VoxelGrid::voxels() {
  flush();
  compact(true);
  return runs_.empty() ? 0 : runs_.front().n;
}

std::size_t VoxelGrid::memoryBytes() const {
  std::size_t b = chunk_.bytes();
  for (const Run& r : runs_) b += r.n * sizeof(VoxelSum);
  return b;
}

MapVoxels VoxelGrid::take() {
  flush();
  compact(true);
  MapVoxels out;
  if (!runs_.empty()) {
    const Run& run = runs_.front();
    out.resize(run.n);
    const double leaf = leaf_, inv = inv_leaf_;
    for (std::size_t i = 0; i < run.n; ++i) {
      const VoxelSum& s = run.v[i];
      const std::int64_t ijk[3] = {std::int64_t((s.key >> (2 * kVoxelKeyBits)) & kFieldMask) - kVoxelKeyBias,
                                   std::int64_t((s.key >> kVoxelKeyBits) & kFieldMask) - kVoxelKeyBias,
                                   std::int64_t(s.key & kFieldMask) - kVoxelKeyBias};
      const double sums[3] = {s.sx, s.sy, s.sz};
      const double n = s.count;
      MapVoxel& v = out[i];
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
      if (v.coloured) {
        const std::uint32_t sums[3] = {s.sr, s.sg, s.sb};
        for (int c = 0; c < 3; ++c) v.rgb[c] = std::uint8_t((sums[c] + s.coloured / 2) / s.coloured);
      }
    }
  }
  runs_.clear();
  chunk_ = HugePageArray<PointRecord>();
  chunk_n_ = 0;
  resetRange(lo_, hi_);
  points_ = 0;
  out_of_range_ = 0;
  return out;
}

}  // namespace metroloc::mapping
