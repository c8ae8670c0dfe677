#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::vision {
namespace {

TEST(GrayViewOf, ContinuousImageGivesItsPixelsSizeAndRowStep) {
  const cv::Mat m(48, 64, CV_8UC1, cv::Scalar(7));
  const core::GrayView v = gray_view_of(m);
  EXPECT_EQ(v.data, m.data);
  EXPECT_EQ(v.width_px, 64);
  EXPECT_EQ(v.height_px, 48);
  EXPECT_EQ(v.stride_bytes, 64);
}

TEST(GrayViewOf, RoiKeepsTheParentsStride) {
  // GIVEN a 640x480 frame and a 100x50 window into it at (10, 20)
  cv::Mat parent(480, 640, CV_8UC1, cv::Scalar(0));
  parent.at<std::uint8_t>(21, 10) = 200;  // first pixel of the ROI's second row
  const cv::Mat roi = parent(cv::Rect(10, 20, 100, 50));
  ASSERT_FALSE(roi.isContinuous());
  // WHEN it is viewed
  const core::GrayView v = gray_view_of(roi);
  // THEN the view starts at the window and steps by the parent's row
  EXPECT_EQ(v.data, parent.ptr<std::uint8_t>(20) + 10);
  EXPECT_EQ(v.width_px, 100);
  EXPECT_EQ(v.height_px, 50);
  EXPECT_EQ(v.stride_bytes, 640);
  EXPECT_EQ(v.row(1), parent.ptr<std::uint8_t>(21) + 10);
  EXPECT_EQ(v.row(1)[0], 200);
}

TEST(GrayViewOf, PaddedExternalBufferKeepsItsStep) {
  std::array<std::uint8_t, 4 * 8> pixels{};
  const cv::Mat m(4, 5, CV_8UC1, pixels.data(), 8);  // 5 pixels a row, 8 bytes from row to row
  const core::GrayView v = gray_view_of(m);
  EXPECT_EQ(v.data, pixels.data());
  EXPECT_EQ(v.width_px, 5);
  EXPECT_EQ(v.stride_bytes, 8);
  EXPECT_EQ(v.row(3), pixels.data() + 24);
}

TEST(GrayViewOf, EmptyImageGivesAnEmptyView) {
  EXPECT_TRUE(gray_view_of(cv::Mat()).empty());
}

TEST(GrayViewOf, RejectsAnythingButEightBitSingleChannel) {
  EXPECT_THROW((void)gray_view_of(cv::Mat(4, 4, CV_8UC3)), std::invalid_argument);
  EXPECT_THROW((void)gray_view_of(cv::Mat(4, 4, CV_16UC1)), std::invalid_argument);
  EXPECT_THROW((void)gray_view_of(cv::Mat(4, 4, CV_32FC1)), std::invalid_argument);
  EXPECT_THROW((void)gray_view_of(cv::Mat(4, 4, CV_8SC1)), std::invalid_argument);
  const std::array<int, 3> sizes{2, 3, 4};
  EXPECT_THROW((void)gray_view_of(cv::Mat(3, sizes.data(), CV_8UC1)), std::invalid_argument);
}

}  // namespace
}  // namespace tgboa::vision
