#include "formats/vdb/vdb_writer.h"

#include <stdexcept>
#include <system_error>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/tools/PointIndexGrid.h>

namespace fs = std::filesystem;

namespace metroloc {

namespace {

void addMetadata(openvdb::GridBase& grid, const VdbMap& map) {
  for (const auto& [k, v] : map.string_metadata) grid.insertMeta(k, openvdb::StringMetadata(v));
  for (const auto& [k, v] : map.double_metadata) grid.insertMeta(k, openvdb::DoubleMetadata(v));
}

template <class T, class V>
void addAttribute(openvdb::points::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const char* name,
                  const std::vector<V>& values) {
  if (values.empty()) return;
  openvdb::points::appendAttribute<T>(grid.tree(), name);
  std::vector<T> v(values.begin(), values.end());
  openvdb::points::PointAttributeVector<T> wrapper(v);
  openvdb::points::populateAttribute<openvdb::points::PointDataTree, openvdb::tools::PointIndexTree,
                                     openvdb::points::PointAttributeVector<T>>(grid.tree(), index.tree(), name, wrapper);
}

}  // namespace

void writeVdbMap(const fs::path& path, const VdbMap& map) {
  const std::string file = path.string();
  if (map.ijk.size() != map.density.size())
    throw std::invalid_argument(file + ": vdb: ijk (" + std::to_string(map.ijk.size()) + ") and density (" +
                                std::to_string(map.density.size()) + ") differ in size");
  const std::size_t n = map.points.size();
  const std::pair<const char*, std::size_t> attributes[] = {
      {"intensity", map.intensity.size()}, {"count", map.count.size()},       {"gps_time", map.gps_time.size()},
      {"classification", map.classification.size()}, {"Cd", map.colour.size()}, {"coloured", map.coloured.size()}};
  for (const auto& [name, size] : attributes)
    if (size != 0 && size != n)
      throw std::invalid_argument(file + ": vdb: attribute " + name + ": " + std::to_string(size) + " values for " +
                                  std::to_string(n) + " points");
  if (!(map.voxel_size_m > 0) || !(map.point_voxel_size_m > 0))
    throw std::invalid_argument(file + ": vdb: voxel_size_m " + std::to_string(map.voxel_size_m) + " and point_voxel_size_m " +
                                std::to_string(map.point_voxel_size_m) + ": both must be > 0");
  openvdb::initialize();

  auto centred = [](double size) {
    auto t = openvdb::math::Transform::createLinearTransform(size);
    t->postTranslate(openvdb::Vec3d(0.5 * size));
    return t;
  };
  auto density = openvdb::FloatGrid::create(0.0f);
  density->setName("density");
  density->setGridClass(openvdb::GRID_FOG_VOLUME);
  density->setTransform(centred(map.voxel_size_m));
  density->setVectorType(openvdb::VEC_INVARIANT);
  {
    auto acc = density->getAccessor();
    for (std::size_t i = 0; i < map.ijk.size(); ++i)
      acc.setValue(openvdb::Coord(map.ijk[i][0], map.ijk[i][1], map.ijk[i][2]), map.density[i]);
  }
  addMetadata(*density, map);
  density->insertMeta("units", openvdb::StringMetadata("points per voxel"));

  std::vector<openvdb::Vec3d> positions(n);
  for (std::size_t i = 0; i < n; ++i) positions[i] = openvdb::Vec3d(map.points[i][0], map.points[i][1], map.points[i][2]);
  const openvdb::points::PointAttributeVector<openvdb::Vec3d> wrapper(positions);
  auto pt = openvdb::math::Transform::createLinearTransform(map.point_voxel_size_m);
  auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(wrapper, *pt);
  auto points = openvdb::points::createPointDataGrid<openvdb::points::FixedPointCodec<false>, openvdb::points::PointDataGrid>(
      *index, wrapper, *pt);
  points->setName("points");
  addAttribute<float>(*points, *index, "intensity", map.intensity);
  addAttribute<std::int32_t>(*points, *index, "count", map.count);
  addAttribute<double>(*points, *index, "gps_time", map.gps_time);
  addAttribute<std::int32_t>(*points, *index, "classification", map.classification);
  if (!map.colour.empty()) {
    std::vector<openvdb::Vec3f> cd(n);
    for (std::size_t i = 0; i < n; ++i) cd[i] = openvdb::Vec3f(map.colour[i][0], map.colour[i][1], map.colour[i][2]);
    addAttribute<openvdb::Vec3f>(*points, *index, "Cd", cd);
  }
  addAttribute<std::int32_t>(*points, *index, "coloured", map.coloured);
  addMetadata(*points, map);

  const fs::path partial = path.string() + ".partial";
  try {
    openvdb::io::File file(partial.string());
    file.setCompression(openvdb::io::Archive::hasBloscCompression()
                            ? openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK
                            : openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
    file.write({density, points});
    file.close();
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(partial, ec);
    throw std::runtime_error(partial.string() + ": openvdb: " + e.what());
  }
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) {
    fs::remove(partial, ec);
    throw std::runtime_error(path.string() + ": rename failed: " + ec.message());
  }
}

}  // namespace metroloc
