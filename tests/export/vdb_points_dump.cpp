// Prints the world positions of the point data grid "points" of an OpenVDB file, one "x y z" a
// line (millimetre-and-better digits), read with OpenVDB's own reader: for the export test's
// CartConvert check (the ENU points the LAS coordinates must convert back to).
//   vdb_points_dump FILE.vdb
#include <cstdio>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointDataGrid.h>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: vdb_points_dump FILE.vdb\n");
    return 2;
  }
  openvdb::initialize();
  try {
    openvdb::io::File f(argv[1]);
    f.open();
    auto grid = openvdb::gridPtrCast<openvdb::points::PointDataGrid>(f.readGrid("points"));
    f.close();
    if (!grid) throw std::runtime_error("no point data grid 'points'");
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
      openvdb::points::AttributeHandle<openvdb::Vec3f> pos(leaf->constAttributeArray("P"));
      for (auto it = leaf->beginIndexOn(); it; ++it) {
        const openvdb::Vec3d w = grid->transform().indexToWorld(pos.get(*it) + it.getCoord().asVec3d());
        std::printf("%.6f %.6f %.6f\n", w[0], w[1], w[2]);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vdb_points_dump: %s: %s\n", argv[1], e.what());
    return 1;
  }
  return 0;
}
