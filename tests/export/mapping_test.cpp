// pipeline/mapping: the trajectory sampler, the voxel grid, the outlier filters, the tiles.
#include <cmath>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include "mapping/huge_page_array.h"
#include "mapping/outlier_filter.h"
#include "mapping/tiled_accumulator.h"
#include "mapping/trajectory_sampler.h"
#include "mapping/voxel_grid.h"

using namespace metroloc::mapping;

namespace {

Eigen::Isometry3d pose(double x, double y, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, 0.0);
  return T;
}

}  // namespace

// Freed large arrays are reused (the smallest cached mapping that fits, at most twice the request), the cache stays within
// its limit, and an allocator-sized vector gives its true mapping back.
TEST(PageCache, ReusesFreedMappingsWithinItsLimit) {
  const std::size_t saved = PageCache::limit();
  PageCache::setLimit(0);
  EXPECT_EQ(PageCache::cachedBytes(), 0u);
  PageCache::setLimit(std::size_t(64) << 20);
  const std::size_t mb = std::size_t(1) << 20;
  const void* big_address;
  {
    HugePageArray<std::uint64_t> big(8 * mb / 8), small(3 * mb / 8);
    big_address = big.data();
    big[0] = 7, small[0] = 9;
  }
  EXPECT_EQ(PageCache::cachedBytes(), 11 * mb);
  {
    HugePageArray<std::uint64_t> a(5 * mb / 8);  // the 8 MiB mapping: the smallest that fits
    EXPECT_EQ(static_cast<const void*>(a.data()), big_address);
    EXPECT_EQ(a.bytes(), 8 * mb);
    EXPECT_EQ(a.size(), 5 * mb / 8);
    EXPECT_EQ(PageCache::cachedBytes(), 3 * mb);
    a[a.size() - 1] = 1;
  }
  {
    std::vector<float, HugePageAllocator<float>> v(3 * mb / 4);  // 3 MiB: the 3 MiB mapping
    v.back() = 1.0f;
    EXPECT_EQ(PageCache::cachedBytes(), 8 * mb);
  }
  EXPECT_EQ(PageCache::cachedBytes(), 11 * mb);
  {
    HugePageArray<std::uint8_t> a(3 * mb + 1);  // the 8 MiB one is more than twice too large: a new one
    EXPECT_NE(static_cast<const void*>(a.data()), big_address);
    EXPECT_EQ(a.bytes(), 3 * mb + 1);
    EXPECT_EQ(PageCache::cachedBytes(), 11 * mb);
  }
  EXPECT_EQ(PageCache::cachedBytes(), 14 * mb + 1);  // and kept in turn (the limit is 64 MiB)
  // Over the limit: the oldest evicted; larger than the limit: not cached at all.
  PageCache::setLimit(9 * mb);
  EXPECT_LE(PageCache::cachedBytes(), 9 * mb);
  { HugePageArray<std::uint8_t> huge(10 * mb); huge[0] = 1; }
  EXPECT_LE(PageCache::cachedBytes(), 9 * mb);
  PageCache::setLimit(0);
  EXPECT_EQ(PageCache::cachedBytes(), 0u);
  PageCache::setLimit(saved);
}

TEST(TrajectorySampler, InterpolatesPoseAndChainage) {
  // 10 m east in 1 s, then 10 m north in 1 s, turning by 90 degrees.
  const TrajectorySampler s({0.0, 1.0, 2.0}, {pose(0, 0, 0), pose(10, 0, 0), pose(10, 10, M_PI / 2)});
  EXPECT_DOUBLE_EQ(s.length(), 20.0);
  const auto T = s.at(1.5, 2.0);
  ASSERT_TRUE(T);
  EXPECT_NEAR((T->translation() - Eigen::Vector3d(10, 5, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(T->linear()).angle(), M_PI / 4, 1e-12);
  EXPECT_DOUBLE_EQ(s.chainageAt(0.25), 2.5);
  EXPECT_DOUBLE_EQ(s.chainageAt(1.5), 15.0);
  EXPECT_DOUBLE_EQ(s.chainageAt(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(s.chainageAt(9.0), 20.0);
  EXPECT_NEAR((s.positionAtChainage(12.0) - Eigen::Vector3d(10, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.directionAtChainage(5.0) - Eigen::Vector3d::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((s.directionAtChainage(15.0) - Eigen::Vector3d::UnitY()).norm(), 0.0, 1e-12);
  // Outside the span, and in a hole longer than the allowed gap.
  EXPECT_FALSE(s.at(-0.001, 2.0));
  EXPECT_FALSE(s.at(2.001, 2.0));
  EXPECT_FALSE(s.at(0.5, 0.5));
  EXPECT_THROW(TrajectorySampler({0.0, 0.0}, {pose(0, 0, 0), pose(1, 0, 0)}), std::invalid_argument);
  EXPECT_THROW(TrajectorySampler({0.0}, {pose(0, 0, 0)}), std::invalid_argument);
}

TEST(VoxelGrid, KeepsMeansCountsTimesPerVoxel) {
  VoxelGrid g(0.02);
  // Three points in the voxel [0, 0.02)^3, one in the voxel below zero on x.
  g.add({0.001, 0.002, 0.003}, 10.0f, 5.0, 1.0f, true);
  g.add({0.011, 0.012, 0.013}, 20.0f, 3.0, 2.0f, false);
  g.add({0.019, 0.019, 0.019}, 30.0f, 7.0, 3.0f, true);
  g.add({-0.005, 0.0, 0.0}, 1.0f, 1.0, 0.0f, false);
  EXPECT_EQ(g.points(), 4u);
  EXPECT_EQ(g.voxels(), 2u);
  auto v = g.take();
  ASSERT_EQ(v.size(), 2u);
  std::sort(v.begin(), v.end(), [](const MapVoxel& a, const MapVoxel& b) { return a.count > b.count; });
  EXPECT_EQ(v[0].count, 3u);
  EXPECT_EQ(v[0].rail, 2u);
  EXPECT_NEAR(v[0].p.x(), (0.001 + 0.011 + 0.019) / 3, 1e-7);
  EXPECT_NEAR(v[0].p.y(), (0.002 + 0.012 + 0.019) / 3, 1e-7);
  EXPECT_NEAR(v[0].p.z(), (0.003 + 0.013 + 0.019) / 3, 1e-7);
  EXPECT_FLOAT_EQ(v[0].intensity, 20.0f);
  EXPECT_FLOAT_EQ(v[0].chainage_m, 2.0f);
  EXPECT_DOUBLE_EQ(v[0].t_first_s, 3.0);
  EXPECT_DOUBLE_EQ(v[0].t_last_s, 7.0);
  EXPECT_NEAR(v[1].p.x(), -0.005, 1e-7);
  EXPECT_EQ(g.voxels(), 0u);
  // Beyond +-2^20 voxels: refused and counted.
  g.add({30000.0, 0.0, 0.0}, 0.0f, 0.0, 0.0f, false);
  EXPECT_EQ(g.outOfRange(), 1u);
  EXPECT_EQ(g.voxels(), 0u);
  EXPECT_THROW(VoxelGrid(0.0), std::invalid_argument);
}

TEST(VoxelGrid, BatchEqualsSingleAndGrowsPastManyVoxels) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  std::vector<PointSample> pts;
  for (int i = 0; i < 300000; ++i) pts.push_back({{u(rng), u(rng), 0.01 * u(rng)}, double(i), 1.0f, 0.0f, false});
  pts.push_back(pts.front());  // one voxel twice
  VoxelGrid a(0.05, 16), b(0.05, 16);
  for (const auto& q : pts) a.add(q.p, q.intensity, q.t_s, q.chainage_m, q.rail);
  b.add(pts.data(), pts.size());
  EXPECT_EQ(a.voxels(), b.voxels());
  EXPECT_EQ(b.points(), pts.size());
  auto va = a.take(), vb = b.take();
  auto byPos = [](const MapVoxel& x, const MapVoxel& y) { return std::tie(x.p.x(), x.p.y(), x.p.z()) < std::tie(y.p.x(), y.p.y(), y.p.z()); };
  std::sort(va.begin(), va.end(), byPos);
  std::sort(vb.begin(), vb.end(), byPos);
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i) ASSERT_EQ(va[i].p, vb[i].p);
}

// A chunk is sorted and summed in parts, one a thread: the voxels are the same to the bit with
// one part or four (the points of a voxel summed in the order they came).
TEST(VoxelGrid, PartsPerThreadGiveTheSameVoxels) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<PointSample> pts;
  for (int i = 0; i < 700000; ++i) {
    const double x = 20.0 * u(rng), phi = 6.28 * u(rng), r = 2.75 + 0.02 * u(rng);
    PointSample q{{x, r * std::cos(phi), r * std::sin(phi)}, 0.001 * i, float(100 * u(rng)), float(x), u(rng) < 0.1};
    q.coloured = u(rng) < 0.5;
    q.rgb[0] = 200, q.rgb[1] = std::uint8_t(i), q.rgb[2] = 7;
    pts.push_back(q);
  }
  auto voxelize = [&](int threads) {
    tbb::task_arena arena(threads);
    MapVoxels v;
    arena.execute([&] {
      VoxelGrid g(0.02, std::size_t(1) << 17);  // chunks large enough to be split
      g.add(pts.data(), pts.size());
      v = g.take();
    });
    return v;
  };
  const MapVoxels one = voxelize(1), four = voxelize(4);
  ASSERT_EQ(one.size(), four.size());
  ASSERT_GT(one.size(), 100000u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    const MapVoxel &a = one[i], &b = four[i];
    ASSERT_EQ(a.ijk, b.ijk);
    ASSERT_EQ(a.p, b.p);
    ASSERT_EQ(a.intensity, b.intensity);
    ASSERT_EQ(a.chainage_m, b.chainage_m);
    ASSERT_EQ(a.count, b.count);
    ASSERT_EQ(a.rail, b.rail);
    ASSERT_EQ(a.t_first_s, b.t_first_s);
    ASSERT_EQ(a.t_last_s, b.t_last_s);
    ASSERT_EQ(a.coloured, b.coloured);
    ASSERT_TRUE(std::equal(a.rgb, a.rgb + 3, b.rgb));
  }
}

// The sort-based grid against a plain map of sums, with chunks of 1, 7 and 2^20 points (one
// chunk, or many runs merged): the same voxels, counts, times and rail counts, means to float
// rounding, sorted by key.
// The grid's voxels against a std::map of the same points, for several chunk sizes.
void expectReferenceVoxels(const std::vector<PointSample>& pts) {
  struct Ref {
    double sx = 0, sy = 0, sz = 0, si = 0, sc = 0;
    std::uint32_t n = 0, rail = 0;
    double t0 = INFINITY, t1 = -INFINITY;
  };
  std::map<std::array<int, 3>, Ref> ref;
  for (const auto& q : pts) {
    const std::array<int, 3> k{int(std::floor(q.p.x() / 0.02)), int(std::floor(q.p.y() / 0.02)), int(std::floor(q.p.z() / 0.02))};
    Ref& r = ref[k];
    r.sx += q.p.x(), r.sy += q.p.y(), r.sz += q.p.z(), r.si += q.intensity, r.sc += q.chainage_m;
    r.n += 1, r.rail += q.rail;
    r.t0 = std::min(r.t0, q.t_s), r.t1 = std::max(r.t1, q.t_s);
  }
  for (std::size_t chunk : {std::size_t(1), std::size_t(7), std::size_t(1) << 20}) {
    VoxelGrid g(0.02, chunk);
    g.add(pts.data(), pts.size() / 2);
    for (std::size_t i = pts.size() / 2; i < pts.size(); ++i) g.add(pts[i].p, pts[i].intensity, pts[i].t_s, pts[i].chainage_m, pts[i].rail);
    EXPECT_EQ(g.voxels(), ref.size());
    const auto v = g.take();
    ASSERT_EQ(v.size(), ref.size()) << chunk;
    std::size_t i = 0;
    for (const auto& [k, r] : ref) {  // std::map order is (i, j, k): the grid's
      const MapVoxel& m = v[i++];
      ASSERT_EQ(m.ijk, Eigen::Vector3i(k[0], k[1], k[2])) << chunk;
      ASSERT_EQ(m.count, r.n);
      ASSERT_EQ(m.rail, r.rail);
      ASSERT_EQ(m.t_first_s, r.t0);
      ASSERT_EQ(m.t_last_s, r.t1);
      const double tol = 1e-6 * std::max(1.0, m.p.cwiseAbs().maxCoeff());
      ASSERT_NEAR(m.p.x(), r.sx / r.n, tol);
      ASSERT_NEAR(m.p.y(), r.sy / r.n, tol);
      ASSERT_NEAR(m.p.z(), r.sz / r.n, tol);
      ASSERT_NEAR(m.intensity, r.si / r.n, 1e-3);
      ASSERT_NEAR(m.chainage_m, r.sc / r.n, 1e-4);
      for (int a = 0; a < 3; ++a) ASSERT_EQ(std::floor(m.p[a] / 0.02), m.ijk[a]);  // inside its voxel
    }
  }
}

TEST(VoxelGrid, SortedChunksEqualAReferenceMap) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  std::vector<PointSample> pts;
  for (int i = 0; i < 20000; ++i)  // clustered: many points a voxel, some voxels hit by one
    pts.push_back({{u(rng), u(rng) * 0.5, u(rng) * 0.2 - 5.0}, 100.0 - 0.01 * i, float(i % 97), float(i % 13), i % 3 == 0});
  expectReferenceVoxels(pts);
}

// A chunk whose keys vary in every bit (clusters kilometres apart on every axis: 63 key bits, so
// key and index do not fit one sort word) takes the comparison sort, with the same voxels.
TEST(VoxelGrid, ChunksKilometresAcrossEqualAReferenceMap) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  const double site[4][3] = {{-20000.0, 19000.0, -18000.0}, {20000.0, -20000.0, 20000.0}, {3.0, 4.0, 5.0}, {-20000.0, 19000.0, -17999.9}};
  std::vector<PointSample> pts;
  for (int i = 0; i < 20000; ++i) {
    const double* c = site[i % 4];
    pts.push_back({{c[0] + u(rng), c[1] + u(rng), c[2] + u(rng)}, 50.0 + 0.01 * (i % 777), float(i % 89), float(i % 11), i % 5 == 0});
  }
  expectReferenceVoxels(pts);
}

// The filters against brute force: clusters, a sparse haze and lone points, every pair's
// distance computed; the same points removed by each filter.
TEST(OutlierFilter, EqualsBruteForce) {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> n(0.0, 0.02);
  std::uniform_real_distribution<double> u(0.0, 1.5);
  MapVoxels v;
  auto add = [&](const Eigen::Vector3d& p) {
    MapVoxel m{};
    m.p = p;
    m.count = std::uint32_t(v.size());  // the voxel's identity
    v.push_back(m);
  };
  for (int c = 0; c < 40; ++c) {
    const Eigen::Vector3d centre(u(rng), u(rng), u(rng));
    for (int i = 0; i < 60; ++i) add(centre + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  for (int i = 0; i < 1500; ++i) add(Eigen::Vector3d(u(rng), u(rng), u(rng)));
  std::shuffle(v.begin(), v.end(), rng);
  OutlierFilterConfig c;
  c.radius_m = 0.1;
  c.radius_min_neighbors = 3;
  c.statistical_k = 8;
  c.statistical_std_ratio = 1.0;
  // Brute force (double distances; the filter's floats agree away from ties).
  const std::size_t N = v.size();
  std::vector<float> mean(N);
  std::vector<bool> radius_out(N);
  for (std::size_t i = 0; i < N; ++i) {
    std::vector<double> d;
    for (std::size_t j = 0; j < N; ++j)
      if (j != i && (v[j].p - v[i].p).norm() <= c.radius_m) d.push_back((v[j].p - v[i].p).norm());
    std::sort(d.begin(), d.end());
    radius_out[i] = int(d.size()) < c.radius_min_neighbors;
    double s = 0;
    for (int k = 0; k < c.statistical_k; ++k) s += k < int(d.size()) ? d[k] : c.radius_m;
    mean[i] = float(s / c.statistical_k);
  }
  double m1 = 0, m2 = 0;
  for (float x : mean) m1 += x, m2 += double(x) * x;
  m1 /= N;
  const double limit = m1 + c.statistical_std_ratio * std::sqrt(m2 / N - m1 * m1);
  std::set<std::uint32_t> kept;
  std::size_t by_radius = 0, by_stat = 0;
  for (std::size_t i = 0; i < N; ++i) {
    if (radius_out[i]) ++by_radius;
    else if (mean[i] > limit) ++by_stat;
    else kept.insert(v[i].count);
  }
  ASSERT_GT(by_radius, 50u);
  ASSERT_GT(by_stat, 50u);
  auto w = v;
  const auto r = filterOutliers(w, c);
  EXPECT_EQ(r.removed_radius, by_radius);
  EXPECT_EQ(r.removed_statistical, by_stat);
  std::set<std::uint32_t> got;
  for (const auto& m : w) got.insert(m.count);
  EXPECT_EQ(got, kept);
}

// Brute-force reference of both filters (double distances; the filter's floats agree away from
// ties): every pair's distance, each voxel's sorted distances up to `max_radius`.
std::vector<std::vector<double>> allDistances(const MapVoxels& v, double max_radius) {
  std::vector<std::vector<double>> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = i + 1; j < v.size(); ++j) {
      const double e = (v[j].p - v[i].p).norm();
      if (e <= max_radius) d[i].push_back(e), d[j].push_back(e);
    }
  for (auto& x : d) std::sort(x.begin(), x.end());
  return d;
}

// The voxels' identities (MapVoxel::count) each filter removes, from allDistances().
struct Removed {
  std::set<std::uint32_t> radius, statistical;
};
Removed bruteForce(const MapVoxels& v, const std::vector<std::vector<double>>& dist, const OutlierFilterConfig& c) {
  const std::size_t N = v.size();
  std::vector<double> mean(N);
  std::vector<bool> radius_out(N);
  for (std::size_t i = 0; i < N; ++i) {
    const auto& d = dist[i];
    const int within = int(std::upper_bound(d.begin(), d.end(), c.radius_m) - d.begin());
    radius_out[i] = c.radius_min_neighbors > 0 && within < c.radius_min_neighbors;
    double s = 0;
    for (int k = 0; k < c.statistical_k; ++k) s += k < within ? d[k] : c.radius_m;
    mean[i] = c.statistical_k > 0 ? float(s / c.statistical_k) : 0.0;
  }
  double m1 = 0, m2 = 0;
  for (double x : mean) m1 += x, m2 += x * x;
  m1 /= N;
  const double limit = m1 + c.statistical_std_ratio * std::sqrt(std::max(0.0, m2 / N - m1 * m1));
  Removed r;
  for (std::size_t i = 0; i < N; ++i) {
    if (radius_out[i]) r.radius.insert(v[i].count);
    else if (c.statistical_k > 0 && mean[i] > limit) r.statistical.insert(v[i].count);
  }
  return r;
}

// Tunnel-like voxels as the export makes them (a patch of a 2.75 m lining scanned at about the
// leaf, 2 cm range noise, returns scattered up to 1 m inside it, voxelized at 2 cm), far from the
// origin as a tile is: most voxels are decided by their near block, the sparse and scattered
// ones need the full one; each setting removes exactly the voxels brute force does.
TEST(OutlierFilter, TunnelPatchEqualsBruteForce) {
  std::mt19937_64 rng(29);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VoxelGrid grid(0.02);
  const Eigen::Vector3d far(12345.5, -8765.25, 41.0);  // the grid keeps +-21 km
  for (int i = 0; i < 40000; ++i) {
    const double x = 1.6 * u(rng), phi = 1.1 * u(rng);
    double r = 2.75 + noise(rng);
    if (u(rng) < 0.01) r -= u(rng);
    // Sparser away from the middle of the patch, as far from the sensor.
    if (x > 1.2 && u(rng) < 0.8) continue;
    grid.add(far + Eigen::Vector3d(x, r * std::cos(phi), r * std::sin(phi)), 1.0f, 0.0, 0.0f, false);
  }
  MapVoxels v = grid.take();
  for (std::size_t i = 0; i < v.size(); ++i) v[i].count = std::uint32_t(i);  // identities
  ASSERT_GT(v.size(), 15000u);
  const auto dist = allDistances(v, 0.1);
  struct Setting {
    double radius;
    int min_neighbors, k;
    double ratio;
  };
  for (const Setting& s : {Setting{0.1, 2, 8, 3.0}, Setting{0.1, 2, 8, 1.0}, Setting{0.05, 2, 8, 2.0}, Setting{0.1, 40, 0, 3.0},
                           Setting{0.1, 0, 20, 1.5}, Setting{0.03, 3, 4, 1.0}}) {
    SCOPED_TRACE(testing::Message() << "radius " << s.radius << " min " << s.min_neighbors << " k " << s.k << " ratio " << s.ratio);
    OutlierFilterConfig c;
    c.radius_m = s.radius;
    c.radius_min_neighbors = s.min_neighbors;
    c.statistical_k = s.k;
    c.statistical_std_ratio = s.ratio;
    const Removed want = bruteForce(v, dist, c);
    if (s.min_neighbors > 0) {
      EXPECT_GT(want.radius.size(), 10u);
    }
    if (s.k > 0) {
      EXPECT_GT(want.statistical.size(), 10u);
    }
    MapVoxels w = v;
    const auto r = filterOutliers(w, c);
    EXPECT_EQ(r.removed_radius, want.radius.size());
    EXPECT_EQ(r.removed_statistical, want.statistical.size());
    std::set<std::uint32_t> kept;
    for (const auto& m : w) kept.insert(m.count);
    ASSERT_EQ(kept.size(), w.size());
    for (std::uint32_t id : want.radius) EXPECT_EQ(kept.count(id), 0u);
    for (std::uint32_t id : want.statistical) EXPECT_EQ(kept.count(id), 0u);
    EXPECT_EQ(kept.size() + want.radius.size() + want.statistical.size(), v.size());
    for (std::size_t i = 1; i < w.size(); ++i) ASSERT_LT(w[i - 1].count, w[i].count);  // order kept
  }
}

// A plane of voxels 2 cm apart with noise, and lone voxels off it: the radius filter removes the
// lone ones and nothing of the plane; the statistical filter removes the few far ones.
TEST(OutlierFilter, RemovesLoneVoxelsKeepsTheSurface) {
  MapVoxels v;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 0.003);
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) {
      MapVoxel m{};
      m.p = Eigen::Vector3d(0.02 * i, 0.02 * j, n(rng));
      m.count = 1;
      v.push_back(m);
    }
  const std::size_t surface = v.size();
  std::uniform_real_distribution<double> u(0.2, 3.8);
  for (int k = 0; k < 100; ++k) {
    MapVoxel m{};
    m.p = Eigen::Vector3d(u(rng), u(rng), 0.3 + 0.5 * k / 100.0);  // far above the plane, > 5 cm apart
    m.count = 9;
    v.push_back(m);
  }
  OutlierFilterConfig c;
  c.radius_m = 0.05;
  c.radius_min_neighbors = 2;
  c.statistical_k = 0;
  auto a = v;
  const auto r = filterOutliers(a, c);
  EXPECT_EQ(r.input, surface + 100);
  EXPECT_EQ(r.removed_radius, 100u);
  EXPECT_EQ(r.removed_statistical, 0u);
  ASSERT_EQ(a.size(), surface);
  for (const auto& m : a) EXPECT_EQ(m.count, 1u);  // every lone voxel gone, order kept
  EXPECT_DOUBLE_EQ(a.front().p.x(), 0.0);

  // Statistical alone: the lone voxels have no neighbour within the radius (mean distance = radius),
  // far above the plane's mean.
  c.radius_min_neighbors = 0;
  c.statistical_k = 8;
  c.statistical_std_ratio = 3.0;
  auto b = v;
  const auto s = filterOutliers(b, c);
  EXPECT_EQ(s.removed_radius, 0u);
  EXPECT_GE(s.removed_statistical, 100u);
  for (const auto& m : b) ASSERT_LT(m.p.z(), 0.2);
  // Of the surface only voxels of its outermost row go (they have fewer neighbours within the
  // radius, padded with the radius): every interior voxel stays.
  std::size_t interior = 0;
  for (const auto& m : b) interior += m.p.x() > 0.01 && m.p.x() < 3.97 && m.p.y() > 0.01 && m.p.y() < 3.97;
  EXPECT_EQ(interior, 198u * 198u);
  EXPECT_LE(s.removed_statistical, 100u + 4 * 200);

  // Off: nothing removed.
  c.radius_min_neighbors = 0;
  c.statistical_k = 0;
  auto d = v;
  EXPECT_EQ(filterOutliers(d, c).kept(), v.size());
  c.radius_m = 0;
  EXPECT_THROW(filterOutliers(d, c), std::invalid_argument);
}

TEST(OutlierFilter, RadiusCountIsExactAcrossCells) {
  // Points on a line 1 cm apart: each has exactly 2 * 4 = 8 neighbours within 4.5 cm (the ends fewer).
  MapVoxels v;
  for (int i = 0; i < 1000; ++i) {
    MapVoxel m{};
    m.p = Eigen::Vector3d(-5.0 + 0.01 * i, 0.013, -0.007);
    v.push_back(m);
  }
  OutlierFilterConfig c;
  c.radius_m = 0.045;
  c.radius_min_neighbors = 8;
  c.statistical_k = 0;
  auto a = v;
  const auto r = filterOutliers(a, c);
  EXPECT_EQ(r.removed_radius, 8u);  // 4 at each end have fewer than 8
  c.radius_min_neighbors = 9;
  a = v;
  EXPECT_EQ(filterOutliers(a, c).removed_radius, v.size());
}

TEST(TiledAccumulator, TilesByChainageWithOverlap) {
  TiledAccumulator acc(0.1, 100.0, 2.0, 340.0);  // 3 tiles: the last takes the 40 m remainder
  EXPECT_EQ(acc.tileCount(), 3);
  EXPECT_DOUBLE_EQ(acc.range(2).begin_m, 200.0);
  EXPECT_DOUBLE_EQ(acc.range(2).end_m, 340.0);
  EXPECT_EQ(TiledAccumulator(0.1, 100.0, 2.0, 360.0).tileCount(), 4);
  auto point = [](double s) { return PointSample{{s, 0.0, 0.0}, s, 1.0f, float(s), false}; };
  acc.add({point(50.0), point(99.0), point(101.0), point(150.0), point(250.0), point(-3.0), point(400.0)});
  // 99 and 101 are in the overlap of tiles 0 and 1.
  auto done = acc.finishBelow(101.0);  // tile 0's extended range ends at 102: not yet
  EXPECT_TRUE(done.empty());
  done = acc.finishBelow(102.5);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].range.index, 0);
  EXPECT_EQ(done[0].points, 4u);  // -3 (clamped), 50, 99, 101
  std::vector<double> s;
  for (const auto& m : done[0].voxels) s.push_back(m.chainage_m);
  std::sort(s.begin(), s.end());
  EXPECT_EQ(s, (std::vector<double>{-3.0, 50.0, 99.0, 101.0}));
  // A point for the finished tile: dropped and counted.
  acc.add({point(10.0)});
  EXPECT_EQ(acc.latePoints(), 1u);
  done = acc.finishAll();
  ASSERT_EQ(done.size(), 2u);
  EXPECT_EQ(done[0].points, 3u);  // 99, 101, 150
  EXPECT_EQ(done[1].points, 2u);  // 250, 400 (beyond the end: the last tile)
  EXPECT_THROW(TiledAccumulator(0.1, 100.0, 60.0, 340.0), std::invalid_argument);
}
