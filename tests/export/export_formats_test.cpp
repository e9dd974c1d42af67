// formats/draco and formats/vdb: what is written reads back (with the libraries' own readers):
// positions within the quantization bound, attributes, metadata; bad paths are clear errors with
// no file left.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <draco/compression/decode.h>
#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>

#include "formats/draco/draco_writer.h"
#include "formats/vdb/vdb_writer.h"

namespace fs = std::filesystem;
using namespace metroloc;

namespace {

fs::path tempDir() {
  const fs::path d = fs::temp_directory_path() / ("metroloc-export-formats-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(DracoWriter, PositionBitsKeepTheErrorBound) {
  // 130 m at 1 mm: 16 bits give a step of 2.0 mm (error 1.0 mm: not enough), 17 bits 1.0 mm.
  EXPECT_EQ(dracoPositionBitsFor(130.0, 150.0, 0.001), 17);
  EXPECT_EQ(dracoPositionBitsFor(1.0, 1.0, 0.001), 9);
  EXPECT_THROW(dracoPositionBitsFor(1e6, 1e6, 1e-9), std::invalid_argument);
}

TEST(DracoWriter, RoundTripWithinBoundAndMetadata) {
  const fs::path dir = tempDir();
  const fs::path file = dir / "tile.drc";
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 120.0);
  DracoPointCloud c;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    // x encodes the index exactly (a 1 cm grid), so the decoded (reordered) points can be matched.
    c.xyz.insert(c.xyz.end(), {float(0.01 * i), float(u(rng) * 0.1), float(u(rng) * 0.05)});
    c.intensity.push_back(static_cast<std::uint16_t>(i % 1000));
    c.classification.push_back(i % 2 ? 10 : 1);
  }
  DracoWriteOptions o;
  o.position_bits = dracoPositionBitsFor(200.0, 200.0, 0.001);
  o.string_metadata = {{"crs_wkt", "PROJCS[\"x\"]"}};
  o.double_metadata = {{"origin_x", 246505.0}, {"origin_y", 3380369.0}};
  writeDracoPointCloud(file, c, o);
  EXPECT_FALSE(fs::exists(file.string() + ".partial"));

  std::ifstream in(file, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  draco::DecoderBuffer buf;
  buf.Init(bytes.data(), bytes.size());
  draco::Decoder dec;
  auto res = dec.DecodePointCloudFromBuffer(&buf);
  ASSERT_TRUE(res.ok());
  const auto& pc = res.value();
  ASSERT_EQ(pc->num_points(), static_cast<std::uint32_t>(n));
  const auto* md = pc->GetMetadata();
  ASSERT_NE(md, nullptr);
  std::string wkt;
  double ox = 0;
  EXPECT_TRUE(md->GetEntryString("crs_wkt", &wkt));
  EXPECT_EQ(wkt, "PROJCS[\"x\"]");
  EXPECT_TRUE(md->GetEntryDouble("origin_x", &ox));
  EXPECT_EQ(ox, 246505.0);
  const auto* pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const int inten_id = pc->GetAttributeIdByMetadataEntry("name", "intensity");
  ASSERT_GE(inten_id, 0);
  const auto* inten = pc->attribute(inten_id);
  double worst = 0;
  for (draco::PointIndex i(0); i < pc->num_points(); ++i) {
    float p[3];
    std::uint16_t v;
    pos->GetMappedValue(i, p);
    inten->GetMappedValue(i, &v);
    const int k = static_cast<int>(std::lround(p[0] / 0.01));
    ASSERT_GE(k, 0);
    ASSERT_LT(k, n);
    EXPECT_EQ(v, k % 1000);
    for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(double(p[a]) - double(c.xyz[3 * k + a])));
  }
  EXPECT_LT(worst, 0.001);
  EXPECT_GT(worst, 0.0);  // it is quantized

  // A folder that does not exist: an error naming the file, nothing left.
  EXPECT_THROW(writeDracoPointCloud(dir / "no" / "tile.drc", c, o), std::runtime_error);
  c.intensity.pop_back();
  EXPECT_THROW(writeDracoPointCloud(file, c, o), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(VdbWriter, DensityAndPointGridsWithMetadata) {
  const fs::path dir = tempDir();
  const fs::path file = dir / "tile.vdb";
  VdbMap m;
  m.voxel_size_m = 0.02;
  m.point_voxel_size_m = 0.2;
  for (int i = 0; i < 500; ++i) {
    const std::array<double, 3> p{0.02 * i + 0.011, -3.0 + 0.001 * i, 1.2345};
    m.points.push_back(p);
    m.ijk.push_back({int(std::floor(p[0] / 0.02)), int(std::floor(p[1] / 0.02)), int(std::floor(p[2] / 0.02))});
    m.density.push_back(float(1 + i % 5));
    m.intensity.push_back(float(i));
    m.count.push_back(1 + i % 5);
    m.gps_time.push_back(4.5e8 + i * 0.001);
    m.classification.push_back(1);
    m.colour.push_back({i / 500.0f, 0.5f, 1.0f - i / 500.0f});
    m.coloured.push_back(i % 2);
  }
  m.string_metadata = {{"projected_crs_wkt", "PROJCS[\"x\"]"}};
  m.double_metadata = {{"enu_origin_lat_deg", 30.5}};
  writeVdbMap(file, m);
  EXPECT_FALSE(fs::exists(file.string() + ".partial"));

  openvdb::initialize();
  openvdb::io::File f(file.string());
  f.open();
  auto grids = f.getGrids();
  f.close();
  ASSERT_EQ(grids->size(), 2u);
  auto density = openvdb::gridPtrCast<openvdb::FloatGrid>((*grids)[0]);
  auto points = openvdb::gridPtrCast<openvdb::points::PointDataGrid>((*grids)[1]);
  ASSERT_TRUE(density);
  ASSERT_TRUE(points);
  EXPECT_EQ(density->getName(), "density");
  EXPECT_EQ(density->activeVoxelCount(), 500u);
  EXPECT_DOUBLE_EQ(density->voxelSize()[0], 0.02);
  EXPECT_FLOAT_EQ(density->getConstAccessor().getValue(openvdb::Coord(m.ijk[7][0], m.ijk[7][1], m.ijk[7][2])), 3.0f);
  // The voxel's centre in world space is (ijk + 0.5) * voxel size: the map point lies in it.
  const auto c = density->indexToWorld(openvdb::Coord(m.ijk[7][0], m.ijk[7][1], m.ijk[7][2]));
  for (int a = 0; a < 3; ++a) EXPECT_LE(std::abs(c[a] - m.points[7][a]), 0.01 + 1e-9);
  EXPECT_EQ(density->metaValue<std::string>("projected_crs_wkt"), "PROJCS[\"x\"]");
  EXPECT_DOUBLE_EQ(points->metaValue<double>("enu_origin_lat_deg"), 30.5);
  EXPECT_EQ(openvdb::points::pointCount(points->tree()), 500u);
  // Every point back (positions to the codec's precision) with its attributes.
  std::size_t seen = 0;
  double worst = 0;
  for (auto leaf = points->tree().cbeginLeaf(); leaf; ++leaf) {
    openvdb::points::AttributeHandle<openvdb::Vec3f> pos(leaf->constAttributeArray("P"));
    openvdb::points::AttributeHandle<float> inten(leaf->constAttributeArray("intensity"));
    openvdb::points::AttributeHandle<double> t(leaf->constAttributeArray("gps_time"));
    openvdb::points::AttributeHandle<openvdb::Vec3f> cd(leaf->constAttributeArray("Cd"));
    openvdb::points::AttributeHandle<std::int32_t> coloured(leaf->constAttributeArray("coloured"));
    for (auto it = leaf->beginIndexOn(); it; ++it) {
      const openvdb::Vec3d w = points->transform().indexToWorld(pos.get(*it) + it.getCoord().asVec3d());
      const int i = static_cast<int>(inten.get(*it));
      ASSERT_GE(i, 0);
      ASSERT_LT(i, 500);
      for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(w[a] - m.points[i][a]));
      EXPECT_DOUBLE_EQ(t.get(*it), m.gps_time[i]);
      EXPECT_EQ(cd.get(*it), openvdb::Vec3f(m.colour[i][0], m.colour[i][1], m.colour[i][2]));
      EXPECT_EQ(coloured.get(*it), m.coloured[i]);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 500u);
  EXPECT_LT(worst, 1e-5);
  EXPECT_THROW(writeVdbMap(dir / "no" / "tile.vdb", m), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "no" / "tile.vdb.partial"));
  // Bad maps: one line naming the file and what is wrong, nothing written.
  auto error = [&](VdbMap bad) {
    try {
      writeVdbMap(dir / "bad.vdb", bad);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  VdbMap bad = m;
  bad.point_voxel_size_m = 0.0;
  EXPECT_EQ(error(bad), (dir / "bad.vdb").string() + ": vdb: voxel_size_m 0.020000 and point_voxel_size_m 0.000000: both must be > 0");
  bad = m;
  bad.count.pop_back();
  EXPECT_EQ(error(bad), (dir / "bad.vdb").string() + ": vdb: attribute count: 499 values for 500 points");
  EXPECT_FALSE(fs::exists(dir / "bad.vdb"));
  fs::remove_all(dir);
}
