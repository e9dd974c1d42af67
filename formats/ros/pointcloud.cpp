#include "formats/ros/pointcloud.h"

#include <cmath>
#include <cstring>

#include "stagekit/errors.h"

namespace metroloc {

namespace {

const char* typeName(std::uint8_t t) {
  switch (t) {
    case kInt8: return "INT8";
    case kUint8: return "UINT8";
    case kInt16: return "INT16";
    case kUint16: return "UINT16";
    case kInt32: return "INT32";
    case kUint32: return "UINT32";
    case kFloat32: return "FLOAT32";
    case kFloat64: return "FLOAT64";
  }
  return "unknown";
}

template <class T>
double load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);  // fields may be unaligned
  return static_cast<double>(v);
}

double loadAs(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case kInt8: return load<std::int8_t>(p);
    case kUint8: return load<std::uint8_t>(p);
    case kInt16: return load<std::int16_t>(p);
    case kUint16: return load<std::uint16_t>(p);
    case kInt32: return load<std::int32_t>(p);
    case kUint32: return load<std::uint32_t>(p);
    case kFloat32: return load<float>(p);
    case kFloat64: return load<double>(p);
  }
  return std::nan("");
}

std::string describe(const std::vector<PointFieldInfo>& fields) {
  std::string s;
  for (const auto& f : fields)
    s += (s.empty() ? "" : ", ") + f.name + " " + typeName(f.datatype) + "@" + std::to_string(f.offset);
  return s.empty() ? "none" : s;
}

}  // namespace

std::size_t pointFieldBytes(std::uint8_t datatype) {
  switch (datatype) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
  }
  return 0;
}

CloudDecoder::CloudDecoder(const LidarRig& rig) : rig_(rig) {}

void CloudDecoder::resolve(const CloudView& cloud) {
  auto find = [&](const std::string& name, const char* rigKey) {
    for (const auto& f : cloud.fields) {
      if (f.name != name) continue;
      const std::size_t bytes = pointFieldBytes(f.datatype);
      if (bytes == 0)
        throw InputError("PointCloud2 field '" + name + "': unknown datatype " + std::to_string(f.datatype));
      if (f.offset + bytes > cloud.point_step)
        throw InputError("PointCloud2 field '" + name + "' (" + typeName(f.datatype) + " at offset " +
                         std::to_string(f.offset) + ") does not fit in point_step " + std::to_string(cloud.point_step));
      return Field{f.offset, f.datatype};
    }
    throw InputError("PointCloud2 has no field '" + name + "' (rig " + rigKey + "); its fields: " + describe(cloud.fields));
  };
  x_ = find(rig_.fields.x, "lidar.fields.x");
  y_ = find(rig_.fields.y, "lidar.fields.y");
  z_ = find(rig_.fields.z, "lidar.fields.z");
  hasIntensity_ = !rig_.fields.intensity.empty();
  if (hasIntensity_) intensity_ = find(rig_.fields.intensity, "lidar.fields.intensity");
  hasTime_ = rig_.time_encoding != PointTimeEncoding::kNone;
  if (hasTime_) time_ = find(rig_.fields.time, "lidar.fields.time");
  allFloat32Xyz_ = x_.datatype == kFloat32 && y_.datatype == kFloat32 && z_.datatype == kFloat32;
  lastFields_ = cloud.fields;
  lastPointStep_ = cloud.point_step;
}

CloudStats CloudDecoder::decode(const CloudView& cloud, std::int64_t stamp_ns, std::vector<LidarPoint>& points) {
  if (cloud.is_bigendian) throw InputError("PointCloud2 is_bigendian: big-endian clouds are not supported");
  if (cloud.point_step == 0) throw InputError("PointCloud2 point_step is 0");
  const bool sameLayout = cloud.point_step == lastPointStep_ && cloud.fields.size() == lastFields_.size() &&
                          std::equal(cloud.fields.begin(), cloud.fields.end(), lastFields_.begin(), [](const auto& a, const auto& b) {
                            return a.name == b.name && a.offset == b.offset && a.datatype == b.datatype;
                          });
  if (!sameLayout) resolve(cloud);

  const std::uint64_t rowBytes = std::uint64_t{cloud.width} * cloud.point_step;
  // A single-row cloud may leave row_step 0; otherwise a row must hold its points.
  const std::uint64_t rowStep = (cloud.height <= 1 && cloud.row_step == 0) ? rowBytes : cloud.row_step;
  if (rowStep < rowBytes)
    throw InputError("PointCloud2 row_step " + std::to_string(cloud.row_step) + " is less than width " +
                     std::to_string(cloud.width) + " x point_step " + std::to_string(cloud.point_step));
  const std::uint64_t needed = (cloud.height == 0 || cloud.width == 0) ? 0 : (cloud.height - 1) * rowStep + rowBytes;
  if (cloud.size < needed)
    throw InputError("PointCloud2 data is " + std::to_string(cloud.size) + " bytes, its layout (height " +
                     std::to_string(cloud.height) + ", row_step " + std::to_string(rowStep) + ") needs " + std::to_string(needed));

  CloudStats stats;
  stats.total = std::uint64_t{cloud.width} * cloud.height;
  points.clear();
  points.reserve(stats.total);
  const double minRange2 = rig_.min_range_m * rig_.min_range_m;
  const long double stamp_s = static_cast<long double>(stamp_ns) * 1e-9L;
  double tMin = INFINITY, tMax = -INFINITY;

  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::uint8_t* p = cloud.data + row * rowStep;
    for (std::uint32_t col = 0; col < cloud.width; ++col, p += cloud.point_step) {
      double x, y, z;
      if (allFloat32Xyz_) {
        float v[1];
        std::memcpy(v, p + x_.offset, 4), x = v[0];
        std::memcpy(v, p + y_.offset, 4), y = v[0];
        std::memcpy(v, p + z_.offset, 4), z = v[0];
      } else {
        x = loadAs(p + x_.offset, x_.datatype);
        y = loadAs(p + y_.offset, y_.datatype);
        z = loadAs(p + z_.offset, z_.datatype);
      }
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
        ++stats.nan;
        continue;
      }
      if (x == 0.0 && y == 0.0 && z == 0.0) {
        ++stats.zero;
        continue;
      }
      if (minRange2 > 0.0 && x * x + y * y + z * z < minRange2) {
        ++stats.below_min_range;
        continue;
      }
      double t = 0.0;
      if (hasTime_) {
        const double v = loadAs(p + time_.offset, time_.datatype);
        switch (rig_.time_encoding) {
          case PointTimeEncoding::kRelativeS: t = v; break;
          case PointTimeEncoding::kRelativeNs: t = v * 1e-9; break;
          // Absolute times are subtracted in extended precision: epoch-sized values lose nothing.
          case PointTimeEncoding::kAbsoluteS: t = static_cast<double>(static_cast<long double>(v) - stamp_s); break;
          case PointTimeEncoding::kAbsoluteNs:
            t = static_cast<double>((static_cast<long double>(v) - static_cast<long double>(stamp_ns)) * 1e-9L);
            break;
          case PointTimeEncoding::kNone: break;
        }
        if (!std::isfinite(t)) {
          ++stats.bad_time;
          continue;
        }
      }
      const double intensity = hasIntensity_ ? loadAs(p + intensity_.offset, intensity_.datatype) * rig_.intensity_scale : 0.0;
      points.push_back(LidarPoint{static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                                  static_cast<float>(intensity), static_cast<float>(t)});
      tMin = std::min(tMin, t);
      tMax = std::max(tMax, t);
    }
  }
  stats.kept = points.size();
  if (stats.kept > 0) {
    stats.t_point_min_s = tMin;
    stats.t_point_max_s = tMax;
  }
  return stats;
}

}  // namespace metroloc
