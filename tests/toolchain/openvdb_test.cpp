// OpenVDB: a float density grid written to a .vdb file and read back.
#include <openvdb/openvdb.h>

#include <filesystem>

#include <gtest/gtest.h>

TEST(Toolchain, OpenVdbGridFileRoundTrip) {
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName("density");
  grid->setTransform(openvdb::math::Transform::createLinearTransform(0.02));
  auto acc = grid->getAccessor();
  for (int i = 0; i < 100; ++i) acc.setValue(openvdb::Coord(i, 2 * i, -i), float(i));
  const auto path = std::filesystem::temp_directory_path() / ("metroloc-vdb-" + std::to_string(::getpid()) + ".vdb");
  {
    openvdb::io::File file(path.string());
    file.write({grid});
    file.close();
  }
  openvdb::io::File file(path.string());
  file.open();
  auto base = file.readGrid("density");
  file.close();
  std::filesystem::remove(path);
  auto back = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  ASSERT_TRUE(back);
  EXPECT_EQ(back->activeVoxelCount(), 100u);  // setValue activates, even a value equal to the background
  EXPECT_FLOAT_EQ(back->getConstAccessor().getValue(openvdb::Coord(42, 84, -42)), 42.0f);
  EXPECT_DOUBLE_EQ(back->voxelSize()[0], 0.02);
}
