// PointCloud2 decoding (formats/ros/pointcloud.h) on hand-built clouds: every datatype, unaligned
// fields and padding, organized clouds with NaN pixels and padded rows, each time encoding, and
// the layouts it must refuse.
#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "formats/ros/pointcloud.h"
#include "stagekit/errors.h"

using namespace metroloc;

namespace {

// A cloud under construction: fields at given offsets, values written with their datatype.
struct CloudBuilder {
  CloudView view;
  std::vector<std::uint8_t> data;

  CloudBuilder(std::uint32_t height, std::uint32_t width, std::uint32_t pointStep, std::uint32_t rowStep = 0) {
    view.height = height;
    view.width = width;
    view.point_step = pointStep;
    view.row_step = rowStep ? rowStep : width * pointStep;
    data.assign(std::size_t{view.row_step} * height, 0xAB);  // padding is garbage, never read
  }
  CloudBuilder& field(const std::string& name, std::uint8_t type, std::uint32_t offset) {
    view.fields.push_back(PointFieldInfo{name, offset, type, 1});
    return *this;
  }
  void set(std::uint32_t row, std::uint32_t col, const std::string& name, double v) {
    for (const auto& f : view.fields) {
      if (f.name != name) continue;
      std::uint8_t* p = data.data() + std::size_t{row} * view.row_step + std::size_t{col} * view.point_step + f.offset;
      auto put = [&](auto x) { std::memcpy(p, &x, sizeof x); };
      switch (f.datatype) {
        case kInt8: put(static_cast<std::int8_t>(v)); break;
        case kUint8: put(static_cast<std::uint8_t>(v)); break;
        case kInt16: put(static_cast<std::int16_t>(v)); break;
        case kUint16: put(static_cast<std::uint16_t>(v)); break;
        case kInt32: put(static_cast<std::int32_t>(v)); break;
        case kUint32: put(static_cast<std::uint32_t>(v)); break;
        case kFloat32: put(static_cast<float>(v)); break;
        case kFloat64: put(v); break;
      }
      return;
    }
    ADD_FAILURE() << "no field " << name;
  }
  const CloudView& finish() {
    view.data = data.data();
    view.size = data.size();
    return view;
  }
};

LidarRig rigWith(PointTimeEncoding enc, const std::string& time = "time", const std::string& intensity = "intensity") {
  LidarRig r;
  r.topic = "/points";
  r.time_encoding = enc;
  r.fields.time = time;
  r.fields.intensity = intensity;
  return r;
}

std::string inputError(CloudDecoder& d, const CloudView& v, std::int64_t stamp_ns = 0) {
  std::vector<LidarPoint> pts;
  try {
    d.decode(v, stamp_ns, pts);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// Every PointField datatype, for coordinates, intensity and time, at odd (unaligned) offsets.
TEST(CloudDecoder, DecodesEveryDatatypeAtUnalignedOffsets) {
  const std::uint8_t types[] = {kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64};
  for (std::uint8_t type : types) {
    SCOPED_TRACE(std::string("datatype ") + std::to_string(type));
    const bool isSigned = type == kInt8 || type == kInt16 || type == kInt32 || type >= kFloat32;
    const std::uint32_t size = static_cast<std::uint32_t>(pointFieldBytes(type));
    // Offsets 1, 1+size+1, ...: never aligned, a padding byte between fields, 3 bytes at the end.
    std::uint32_t off = 1;
    std::vector<std::pair<std::string, std::uint32_t>> fields = {{"x", 0}, {"y", 0}, {"z", 0}, {"intensity", 0}, {"time", 0}};
    for (auto& f : fields) f.second = off, off += size + 1;
    CloudBuilder b(1, 5, off + 2);
    for (auto& f : fields) b.field(f.first, type, f.second);
    for (std::uint32_t i = 0; i < 5; ++i) {
      b.set(0, i, "x", (isSigned ? -1.0 : 1.0) * (i + 1));
      b.set(0, i, "y", 2.0 * (i + 1));
      b.set(0, i, "z", 3.0 + i);
      b.set(0, i, "intensity", 10.0 * i);
      b.set(0, i, "time", 20.0 * i);
    }
    LidarRig rig = rigWith(PointTimeEncoding::kRelativeNs);
    rig.intensity_scale = 0.5;
    CloudDecoder d(rig);
    std::vector<LidarPoint> pts;
    const CloudStats s = d.decode(b.finish(), 0, pts);
    ASSERT_EQ(pts.size(), 5u);
    EXPECT_EQ(s.total, 5u);
    EXPECT_EQ(s.kept, 5u);
    for (std::uint32_t i = 0; i < 5; ++i) {
      EXPECT_EQ(pts[i].x_m, (isSigned ? -1.0f : 1.0f) * (i + 1));
      EXPECT_EQ(pts[i].y_m, 2.0f * (i + 1));
      EXPECT_EQ(pts[i].z_m, 3.0f + i);
      EXPECT_EQ(pts[i].intensity, 5.0f * i);
      EXPECT_FLOAT_EQ(pts[i].t_s, 20e-9f * i);
    }
  }
}

// ouster-ros: 128 x 1024 organized, x y z FLOAT32, padding word, UINT32 't' in ns, UINT16
// reflectivity, 48-byte points; NaN where a pixel has no return. Here with padded rows too.
TEST(CloudDecoder, OrganizedCloudWithNanPixelsAndPaddedRows) {
  const std::uint32_t H = 4, W = 6, step = 48, rowStep = W * step + 16;
  CloudBuilder b(H, W, step, rowStep);
  b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("intensity", kFloat32, 16);
  b.field("t", kUint32, 20).field("reflectivity", kUint16, 24).field("ring", kUint16, 26);
  int expectedKept = 0;
  for (std::uint32_t r = 0; r < H; ++r)
    for (std::uint32_t c = 0; c < W; ++c) {
      const bool hole = (r + c) % 3 == 0;
      b.set(r, c, "x", hole ? NAN : 1.0 + r);
      b.set(r, c, "y", hole ? NAN : 1.0 + c);
      b.set(r, c, "z", hole ? NAN : 0.5);
      b.set(r, c, "intensity", 0.0);
      b.set(r, c, "t", 1000.0 * (c * H + r));
      b.set(r, c, "reflectivity", 7.0 * r + c);
      expectedKept += hole ? 0 : 1;
    }
  LidarRig rig = rigWith(PointTimeEncoding::kRelativeNs, "t", "reflectivity");
  CloudDecoder d(rig);
  std::vector<LidarPoint> pts;
  const CloudStats s = d.decode(b.finish(), 0, pts);
  EXPECT_EQ(s.total, H * W);
  EXPECT_EQ(s.nan, H * W - expectedKept);
  ASSERT_EQ(pts.size(), static_cast<std::size_t>(expectedKept));
  std::size_t k = 0;
  for (std::uint32_t r = 0; r < H; ++r)
    for (std::uint32_t c = 0; c < W; ++c) {
      if ((r + c) % 3 == 0) continue;
      EXPECT_EQ(pts[k].x_m, 1.0f + r);
      EXPECT_EQ(pts[k].y_m, 1.0f + c);
      EXPECT_EQ(pts[k].intensity, 7.0f * r + c);
      EXPECT_FLOAT_EQ(pts[k].t_s, 1e-6f * (c * H + r));
      ++k;
    }
  EXPECT_FLOAT_EQ(static_cast<float>(s.t_point_max_s), 1e-6f * ((W - 1) * H + (H - 1)));
}

// Each time encoding, with an epoch-sized stamp where precision matters.
TEST(CloudDecoder, TimeEncodings) {
  const std::int64_t stamp_ns = 1650410295448622123;  // 2022, nanoseconds
  const double stamp_s = 1650410295.448622123;
  struct Case {
    PointTimeEncoding enc;
    std::uint8_t type;
    double value;     // written into the time field
    double expected;  // seconds since the stamp
    double tol;
  };
  const std::vector<Case> cases = {
      {PointTimeEncoding::kRelativeS, kFloat32, 0.0625, 0.0625, 0},
      {PointTimeEncoding::kRelativeS, kFloat64, 0.0999, 0.0999, 0},
      {PointTimeEncoding::kRelativeNs, kUint32, 99979000, 0.099979, 1e-15},
      {PointTimeEncoding::kRelativeNs, kFloat32, 50000000, 0.05, 1e-15},
      {PointTimeEncoding::kAbsoluteS, kFloat64, stamp_s + 0.05, 0.05, 3e-7},  // f64 of 1.65e9 s: 0.24 us steps
      {PointTimeEncoding::kAbsoluteNs, kFloat64, static_cast<double>(stamp_ns + 50000000), 0.05, 3e-7},  // 256 ns steps
      {PointTimeEncoding::kNone, kFloat32, 12345.0, 0.0, 0},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(std::string(toString(c.enc)) + " datatype " + std::to_string(c.type));
    CloudBuilder b(1, 1, 24);
    b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("time", c.type, 12);
    b.set(0, 0, "x", 1), b.set(0, 0, "y", 2), b.set(0, 0, "z", 3), b.set(0, 0, "time", c.value);
    CloudDecoder d(rigWith(c.enc, "time", ""));
    std::vector<LidarPoint> pts;
    d.decode(b.finish(), stamp_ns, pts);
    ASSERT_EQ(pts.size(), 1u);
    // Stored as float32 seconds: 6 ns steps near 0.1 s.
    EXPECT_NEAR(pts[0].t_s, c.expected, std::max(c.tol, 1e-8));
    EXPECT_EQ(pts[0].intensity, 0.0f);  // no intensity field named
  }
  // Livox-style: an absolute ns time that is exact in f64 (sensor clock, ~1e12 ns) loses nothing.
  CloudBuilder b(1, 1, 26);
  b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("timestamp", kFloat64, 18);
  b.set(0, 0, "x", 1), b.set(0, 0, "y", 2), b.set(0, 0, "z", 3), b.set(0, 0, "timestamp", 991587364520.0 + 250.0);
  CloudDecoder d(rigWith(PointTimeEncoding::kAbsoluteNs, "timestamp", ""));
  std::vector<LidarPoint> pts;
  d.decode(b.finish(), 991587364520, pts);
  EXPECT_FLOAT_EQ(pts.at(0).t_s, 250e-9f);
}

TEST(CloudDecoder, DropsZeroCloseAndBadTimePointsAndCountsThem) {
  CloudBuilder b(1, 6, 16);
  b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("time", kFloat32, 12);
  const double xs[6] = {0.0, 0.1, 5.0, NAN, 2.0, 3.0};
  const double ts[6] = {0.0, 0.01, 0.02, 0.03, NAN, 0.05};
  for (int i = 0; i < 6; ++i) b.set(0, i, "x", xs[i]), b.set(0, i, "y", 0), b.set(0, i, "z", 0), b.set(0, i, "time", ts[i]);
  LidarRig rig = rigWith(PointTimeEncoding::kRelativeS, "time", "");
  rig.min_range_m = 0.3;
  CloudDecoder d(rig);
  std::vector<LidarPoint> pts;
  const CloudStats s = d.decode(b.finish(), 0, pts);
  EXPECT_EQ(s.zero, 1u);
  EXPECT_EQ(s.below_min_range, 1u);
  EXPECT_EQ(s.nan, 1u);
  EXPECT_EQ(s.bad_time, 1u);
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[0].x_m, 5.0f);
  EXPECT_EQ(pts[1].x_m, 3.0f);
  EXPECT_FLOAT_EQ(static_cast<float>(s.t_point_min_s), 0.02f);
  EXPECT_FLOAT_EQ(static_cast<float>(s.t_point_max_s), 0.05f);
}

TEST(CloudDecoder, LayoutChangesBetweenMessagesAreFollowed) {
  CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS));
  std::vector<LidarPoint> pts;
  for (int variant = 0; variant < 2; ++variant) {
    CloudBuilder b(1, 1, variant ? 40 : 20);
    const std::uint32_t o = variant ? 8 : 0;
    b.field("x", kFloat32, o).field("y", kFloat32, o + 4).field("z", kFloat32, o + 8);
    b.field("intensity", variant ? kUint16 : kFloat32, o + 12).field("time", variant ? kFloat64 : kFloat32, o + 16);
    b.set(0, 0, "x", 1 + variant), b.set(0, 0, "y", 2), b.set(0, 0, "z", 3), b.set(0, 0, "intensity", 9), b.set(0, 0, "time", 0.5);
    d.decode(b.finish(), 0, pts);
    ASSERT_EQ(pts.size(), 1u);
    EXPECT_EQ(pts[0].x_m, 1.0f + variant);
    EXPECT_EQ(pts[0].intensity, 9.0f);
    EXPECT_EQ(pts[0].t_s, 0.5f);
  }
}

TEST(CloudDecoder, RefusesLayoutsItCannotDecode) {
  auto base = [] {
    CloudBuilder b(1, 2, 16);
    b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("time", kFloat32, 12);
    return b;
  };
  {
    CloudBuilder b(1, 2, 16);
    b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("t", kFloat32, 12);
    CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS, "time", ""));
    EXPECT_EQ(inputError(d, b.finish()),
              "PointCloud2 has no field 'time' (rig lidar.fields.time); its fields: x FLOAT32@0, y FLOAT32@4, z FLOAT32@8, t FLOAT32@12");
  }
  {
    CloudBuilder b(1, 2, 14);  // point_step too small for 'time' at 12
    b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("time", kFloat32, 12);
    CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS, "time", ""));
    EXPECT_EQ(inputError(d, b.finish()), "PointCloud2 field 'time' (FLOAT32 at offset 12) does not fit in point_step 14");
  }
  {
    CloudBuilder b = base();
    b.finish();
    b.view.size -= 1;  // data shorter than width * point_step
    CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS, "time", ""));
    EXPECT_NE(inputError(d, b.view).find("PointCloud2 data is 31 bytes, its layout (height 1, row_step 32) needs 32"), std::string::npos);
  }
  {
    CloudBuilder b = base();
    b.view.is_bigendian = true;
    CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS, "time", ""));
    EXPECT_NE(inputError(d, b.finish()).find("is_bigendian"), std::string::npos);
  }
  {
    CloudBuilder b = base();
    b.view.fields[3].datatype = 9;
    CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS, "time", ""));
    EXPECT_EQ(inputError(d, b.finish()), "PointCloud2 field 'time': unknown datatype 9");
  }
  {
    CloudBuilder b(2, 2, 16, 16);  // row_step < width * point_step
    b.field("x", kFloat32, 0).field("y", kFloat32, 4).field("z", kFloat32, 8).field("time", kFloat32, 12);
    CloudDecoder d(rigWith(PointTimeEncoding::kRelativeS, "time", ""));
    EXPECT_NE(inputError(d, b.finish()).find("row_step 16 is less than width 2 x point_step 16"), std::string::npos);
  }
}
