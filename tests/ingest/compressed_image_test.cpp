// Probing CompressedImage bytes (formats/ros/compressed_image.h) against images OpenCV encodes.
#include <opencv2/imgcodecs.hpp>

#include <gtest/gtest.h>

#include "formats/ros/compressed_image.h"

using namespace metroloc;

TEST(CompressedImage, ReadsTheSizeOfJpegAndPngImages) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{960, 540}, {64, 48}, {1, 1}, {4097, 3}}) {
    for (int type : {CV_8UC1, CV_8UC3}) {
      cv::Mat img(h, w, type, cv::Scalar(90, 120, 200));
      for (const char* ext : {".jpg", ".png"}) {
        SCOPED_TRACE(std::string(ext) + " " + std::to_string(w) + "x" + std::to_string(h));
        std::vector<std::uint8_t> bytes;
        ASSERT_TRUE(cv::imencode(ext, img, bytes));
        const auto info = probeCompressedImage(bytes.data(), bytes.size());
        ASSERT_TRUE(info);
        EXPECT_EQ(info->encoding, std::string(ext) == ".jpg" ? ImageEncoding::kJpeg : ImageEncoding::kPng);
        EXPECT_EQ(info->width, static_cast<std::uint32_t>(w));
        EXPECT_EQ(info->height, static_cast<std::uint32_t>(h));
      }
    }
  }
  // A progressive JPEG has its frame header in SOF2.
  cv::Mat img(30, 40, CV_8UC1, cv::Scalar(7));
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".jpg", img, bytes, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}));
  const auto info = probeCompressedImage(bytes.data(), bytes.size());
  ASSERT_TRUE(info);
  EXPECT_EQ(info->width, 40u);
  EXPECT_EQ(info->height, 30u);
}

TEST(CompressedImage, RefusesWhatIsNeither) {
  const std::vector<std::uint8_t> junk = {0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x09};
  EXPECT_FALSE(probeCompressedImage(junk.data(), junk.size()));
  EXPECT_FALSE(probeCompressedImage(nullptr, 0));
  cv::Mat img(30, 40, CV_8UC1, cv::Scalar(7));
  std::vector<std::uint8_t> bytes;
  ASSERT_TRUE(cv::imencode(".jpg", img, bytes));
  EXPECT_FALSE(probeCompressedImage(bytes.data(), 20));  // cut before the frame header
}
