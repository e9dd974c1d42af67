#include "mapping/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "geometry/mix64.h"

namespace metroloc::mapping {

namespace {

std::size_t capacityFor(std::size_t n) {
  std::size_t c = 1024;
  while (c < 2 * n) c <<= 1;
  return c;
}

}  // namespace

VoxelGrid::VoxelGrid(double leaf_m, std::size_t expected_voxels) : leaf_(leaf_m), inv_leaf_(1.0 / leaf_m) {
  if (!(leaf_m > 0) || !std::isfinite(leaf_m)) throw std::invalid_argument("voxel leaf must be > 0");
  slots_ = HugePageArray<Slot>(capacityFor(expected_voxels));
  mask_ = slots_.size() - 1;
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

void VoxelGrid::insert(std::uint64_t key, std::uint64_t hash, const Eigen::Vector3d& frac, float intensity, double t_s,
                       float chainage_m, bool rail) {
  std::size_t i = hash & mask_;
  while (slots_[i].key != 0 && slots_[i].key != key) i = (i + 1) & mask_;
  Slot& s = slots_[i];
  ++points_;
  if (s.key == 0) {
    s.key = key;
    s.t_first = t_s;
    s.t_last = t_s;
    ++size_;
  }
  s.sx += static_cast<float>(frac.x() * leaf_);
  s.sy += static_cast<float>(frac.y() * leaf_);
  s.sz += static_cast<float>(frac.z() * leaf_);
  s.s_intensity += intensity;
  s.s_chainage += chainage_m;
  s.count += 1;
  s.rail += rail ? 1u : 0u;
  if (t_s < s.t_first) s.t_first = t_s;
  if (t_s > s.t_last) s.t_last = t_s;
  if (2 * size_ > slots_.size()) grow();
}

void VoxelGrid::add(const Eigen::Vector3d& p, float intensity, double t_s, float chainage_m, bool rail) {
  std::uint64_t key;
  Eigen::Vector3d frac;
  if (!keyOf(p, inv_leaf_, key, frac)) {
    ++out_of_range_;
    return;
  }
  insert(key, geometry::mix64(key), frac, intensity, t_s, chainage_m, rail);
}

void VoxelGrid::add(const PointSample* points, std::size_t n) {
  constexpr std::size_t kAhead = 16;  // a power of two
  struct Pending {
    std::uint64_t key, hash;
    Eigen::Vector3d frac;
    bool ok;
  } ring[kAhead];
  auto prepare = [&](std::size_t i) {
    Pending& q = ring[i & (kAhead - 1)];
    q.ok = keyOf(points[i].p, inv_leaf_, q.key, q.frac);
    if (!q.ok) return;
    q.hash = geometry::mix64(q.key);
    __builtin_prefetch(&slots_[q.hash & mask_], 1);
  };
  for (std::size_t i = 0; i < std::min(n, kAhead); ++i) prepare(i);
  for (std::size_t i = 0; i < n; ++i) {
    const Pending q = ring[i & (kAhead - 1)];
    if (i + kAhead < n) prepare(i + kAhead);
    if (!q.ok) {
      ++out_of_range_;
      continue;
    }
    const PointSample& s = points[i];
    insert(q.key, q.hash, q.frac, s.intensity, s.t_s, s.chainage_m, s.rail);
  }
}

void VoxelGrid::grow() {
  HugePageArray<Slot> old(slots_.size() * 2);
  std::swap(old, slots_);
  mask_ = slots_.size() - 1;
  for (const Slot& s : old) {
    if (s.key == 0) continue;
    std::size_t i = geometry::mix64(s.key) & mask_;
    while (slots_[i].key != 0) i = (i + 1) & mask_;
    slots_[i] = s;
  }
}

std::vector<MapVoxel> VoxelGrid::take() {
  std::vector<MapVoxel> out;
  out.reserve(size_);
  constexpr std::uint64_t m = (std::uint64_t(1) << kVoxelKeyBits) - 1;
  for (Slot& slot : slots_) {
    if (slot.key == 0) continue;
    const Slot s = slot;
    slot = Slot{};
    const double ix = double(std::int64_t((s.key >> (2 * kVoxelKeyBits)) & m) - kVoxelKeyBias);
    const double iy = double(std::int64_t((s.key >> kVoxelKeyBits) & m) - kVoxelKeyBias);
    const double iz = double(std::int64_t(s.key & m) - kVoxelKeyBias);
    const double n = s.count;
    MapVoxel v;
    // The mean offset, kept inside the voxel (float sums may round up to the leaf itself).
    auto inside = [&](double sum) { return std::clamp(sum / n, 0.0, leaf_ * (1.0 - 1e-9)); };
    v.p = Eigen::Vector3d(ix * leaf_ + inside(s.sx), iy * leaf_ + inside(s.sy), iz * leaf_ + inside(s.sz));
    v.ijk = Eigen::Vector3i(int(ix), int(iy), int(iz));
    v.intensity = static_cast<float>(s.s_intensity / n);
    v.chainage_m = static_cast<float>(s.s_chainage / n);
    v.count = s.count;
    v.rail = s.rail;
    v.t_first_s = s.t_first;
    v.t_last_s = s.t_last;
    out.push_back(v);
  }
  // The table is given back (a grid is not reused: keeping finished tiles' tables for later ones
  // raised the peak by a table, 0.5 GB on demo).
  slots_ = HugePageArray<Slot>(1024);
  mask_ = slots_.size() - 1;
  size_ = 0;
  points_ = 0;
  out_of_range_ = 0;
  return out;
}

}  // namespace metroloc::mapping
