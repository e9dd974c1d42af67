// OpenCV: JPEG round trip (the camera topic), corners for KLT and LSD lines (the VIO front end).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <gtest/gtest.h>

TEST(Toolchain, OpenCvJpegCornersKltAndLsd) {
  cv::Mat img(240, 320, CV_8UC1, cv::Scalar(40));
  cv::rectangle(img, cv::Rect(80, 60, 160, 120), cv::Scalar(220), cv::FILLED);
  std::vector<uchar> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", img, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
  const cv::Mat back = cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(back.size(), img.size());
  EXPECT_LT(cv::norm(back, img, cv::NORM_L1) / img.total(), 3.0);

  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(back, corners, 10, 0.1, 10);
  EXPECT_EQ(corners.size(), 4u);

  cv::Mat shifted;
  cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, 2);
  cv::warpAffine(back, shifted, shift, back.size(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  std::vector<cv::Point2f> tracked;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(back, shifted, corners, tracked, status, err);
  for (std::size_t i = 0; i < corners.size(); ++i) {
    ASSERT_TRUE(status[i]);
    EXPECT_NEAR(tracked[i].x - corners[i].x, 3.0, 0.3);
    EXPECT_NEAR(tracked[i].y - corners[i].y, 2.0, 0.3);
  }

  auto lsd = cv::createLineSegmentDetector();
  std::vector<cv::Vec4f> lines;
  lsd->detect(back, lines);
  EXPECT_GE(lines.size(), 4u);
}
