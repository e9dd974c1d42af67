// Draco: a point cloud with positions and intensity, encoded with quantization and decoded.
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/point_cloud/point_cloud_builder.h>

#include <cmath>

#include <gtest/gtest.h>

TEST(Toolchain, DracoPointCloudRoundTripWithinQuantization) {
  const int n = 1000;
  draco::PointCloudBuilder builder;
  builder.Start(n);
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int inten = builder.AddAttribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT16);
  for (int i = 0; i < n; ++i) {
    const float p[3] = {i * 0.01f, std::sin(i * 0.1f), 2.0f};
    const uint16_t v = static_cast<uint16_t>(i);
    builder.SetAttributeValueForPoint(pos, draco::PointIndex(i), p);
    builder.SetAttributeValueForPoint(inten, draco::PointIndex(i), &v);
  }
  std::unique_ptr<draco::PointCloud> pc = builder.Finalize(false);
  ASSERT_TRUE(pc);

  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 16);
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(encoder.EncodePointCloudToBuffer(*pc, &buffer).ok());

  draco::DecoderBuffer in;
  in.Init(buffer.data(), buffer.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodePointCloudFromBuffer(&in);
  ASSERT_TRUE(decoded.ok());
  const auto& out = decoded.value();
  ASSERT_EQ(out->num_points(), static_cast<draco::PointIndex::ValueType>(n));
  // 16 bits over a 10 m extent: a step of 10/65535 m, so an error below 0.1 mm.
  const auto* attr = out->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  double maxErr = 0;
  for (draco::PointIndex i(0); i < out->num_points(); ++i) {
    float p[3];
    attr->GetMappedValue(i, p);
    // Draco may reorder points: find the original by its x.
    const int k = static_cast<int>(std::lround(p[0] / 0.01f));
    maxErr = std::max({maxErr, std::abs(double(p[0]) - k * 0.01), std::abs(double(p[1]) - std::sin(k * 0.1f)),
                        std::abs(double(p[2]) - 2.0)});
  }
  EXPECT_LT(maxErr, 1e-4);
}
