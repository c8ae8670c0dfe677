#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "support/synthetic_frames.hpp"
#include "vision/opencv_components.hpp"
#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/otsu.hpp"

namespace tgboa::vision {
namespace {

// Our labelling of mask against OpenCV's (opencv_components.hpp).
void expect_same_as_opencv(const cv::Mat& mask, const std::string& what) {
  ComponentLabeller labeller(mask.cols, mask.rows);
  testing::expect_set_same_as_opencv(mask, labeller.process(gray_view_of(mask)), what);
}

cv::Mat otsu_mask(const cv::Mat& gray) {
  bench::StockChain chain;
  chain.threshold(gray);
  return chain.mask().clone();
}

TEST(ComponentLabeller, MatchesOpenCvOnSeededObjectFrames) {
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    const cv::Mat f = testing::random_object_frame(640, 480, 1 + static_cast<int>(seed % 12), seed);
    expect_same_as_opencv(otsu_mask(f), "objects seed " + std::to_string(seed));
  }
}

TEST(ComponentLabeller, MatchesOpenCvOnRandomBinaryNoise) {
  // Random masks of several densities: many tiny, diagonal-touching objects,
  // the hardest case for 8-connectivity.
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    std::mt19937 rng(seed);
    const int w = 1 + static_cast<int>(rng() % 130);
    const int h = 1 + static_cast<int>(rng() % 90);
    const unsigned density = 1 + rng() % 9;
    cv::Mat m(h, w, CV_8UC1);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = (rng() % 10) < density ? 255 : 0;
    }
    expect_same_as_opencv(m, "noise seed " + std::to_string(seed));
  }
}

TEST(ComponentLabeller, NumbersObjectsInRasterOrderOfFirstPixel) {
  cv::Mat m = cv::Mat::zeros(20, 20, CV_8UC1);
  m.at<std::uint8_t>(5, 15) = 255;                                  // first in raster order
  cv::rectangle(m, cv::Rect(2, 8, 4, 4), cv::Scalar(255), cv::FILLED);  // second
  m.at<std::uint8_t>(6, 16) = 255;  // diagonal neighbour of the first: same object
  ComponentLabeller labeller(20, 20);
  const auto set = labeller.process(gray_view_of(m));
  ASSERT_EQ(set.objects.size(), 2u);
  EXPECT_EQ(set.objects[0].area_px, 2);
  EXPECT_EQ(set.objects[0].top_px, 5);
  EXPECT_EQ(set.objects[1].area_px, 16);
}

TEST(ComponentLabeller, HandlesEmptyFullAndUShapes) {
  cv::Mat empty = cv::Mat::zeros(48, 64, CV_8UC1);
  ComponentLabeller labeller(64, 48);
  EXPECT_TRUE(labeller.process(gray_view_of(empty)).objects.empty());

  cv::Mat full(48, 64, CV_8UC1, cv::Scalar(255));
  auto set = labeller.process(gray_view_of(full));
  ASSERT_EQ(set.objects.size(), 1u);
  EXPECT_EQ(set.objects[0].area_px, 48 * 64);
  EXPECT_DOUBLE_EQ(set.objects[0].centroid_u_px, 31.5);

  // A U whose arms only meet at the bottom: merged late, must be one object.
  cv::Mat u = cv::Mat::zeros(30, 30, CV_8UC1);
  cv::rectangle(u, cv::Rect(2, 2, 3, 20), cv::Scalar(255), cv::FILLED);
  cv::rectangle(u, cv::Rect(20, 2, 3, 20), cv::Scalar(255), cv::FILLED);
  cv::rectangle(u, cv::Rect(2, 21, 21, 3), cv::Scalar(255), cv::FILLED);
  expect_same_as_opencv(u, "U");
  EXPECT_EQ(labeller.process(gray_view_of(u)).objects.size(), 1u);
  expect_same_as_opencv(cv::Mat(1, 1, CV_8UC1, cv::Scalar(255)), "1x1");
  expect_same_as_opencv(cv::Mat(1, 37, CV_8UC1, cv::Scalar(255)), "1x37");
}

TEST(ComponentLabeller, GrowsPastASmallRunCapacityAndStaysCorrect) {
  ComponentLabeller labeller(640, 480, 64);
  std::mt19937 rng(11);
  cv::Mat noise(120, 160, CV_8UC1);
  for (int y = 0; y < noise.rows; ++y) {
    for (int x = 0; x < noise.cols; ++x) noise.at<std::uint8_t>(y, x) = (rng() % 2) ? 255 : 0;
  }
  const int expected = bench::StockChain().label(noise);
  EXPECT_EQ(static_cast<int>(labeller.process(gray_view_of(noise)).objects.size()), expected);
  EXPECT_GT(labeller.growths(), 0u);
  const auto grown = labeller.growths();
  EXPECT_EQ(static_cast<int>(labeller.process(gray_view_of(noise)).objects.size()), expected);
  EXPECT_EQ(labeller.growths(), grown);  // capacity kept: the second frame does not grow
}

TEST(ComponentLabeller, ReusesBuffersAcrossSizes) {
  ComponentLabeller labeller(64, 48);
  const cv::Mat big = otsu_mask(testing::random_object_frame(1280, 720, 8, 3));
  const cv::Mat small = otsu_mask(testing::random_object_frame(320, 240, 8, 4));
  // Growing past reserve() is allowed (once) and stays correct.
  expect_same_as_opencv(big, "big");
  const auto n_big = labeller.process(gray_view_of(big)).objects.size();
  const auto n_small = labeller.process(gray_view_of(small)).objects.size();
  EXPECT_EQ(labeller.process(gray_view_of(big)).objects.size(), n_big);
  EXPECT_EQ(labeller.process(gray_view_of(small)).objects.size(), n_small);
}

}  // namespace
}  // namespace tgboa::vision
