#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "support/synthetic_frames.hpp"
#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::vision {
namespace {

// The reference is the stock chain's threshold step (cv::threshold with THRESH_OTSU).
void expect_same_as_opencv(const cv::Mat& gray, Polarity polarity, const std::string& what) {
  VisionParams p;
  p.polarity = polarity;
  bench::StockChain chain(p);
  const int t_cv = chain.threshold(gray);
  const cv::Mat& expected = chain.mask();
  core::ImageBuffer mask(gray.cols, gray.rows);
  Binarizer b(polarity);
  const int t = b.process(gray_view_of(gray), mask);
  ASSERT_EQ(t, t_cv) << what;
  const cv::Mat ours(gray.rows, gray.cols, CV_8UC1, mask.data());
  ASSERT_EQ(cv::countNonZero(ours != expected), 0) << what;
}

TEST(Otsu, MatchesOpenCvOnSeededObjectFrames) {
  for (std::uint32_t seed = 1; seed <= 60; ++seed) {
    const cv::Mat f = testing::random_object_frame(320 + static_cast<int>(seed % 7) * 13, 240 + static_cast<int>(seed % 5) * 7,
                                                   1 + static_cast<int>(seed % 9), seed);
    expect_same_as_opencv(f, seed % 2 ? Polarity::kBright : Polarity::kDark, "seed " + std::to_string(seed));
  }
}

TEST(Otsu, MatchesOpenCvOnArbitraryHistograms) {
  // Random images with random histogram shapes, including narrow and multi-modal ones.
  const std::vector<cv::Mat> frames = testing::random_histogram_frames(200, 1234);
  for (std::size_t n = 0; n < frames.size(); ++n) {
    expect_same_as_opencv(frames[n], Polarity::kBright, "case " + std::to_string(n));
  }
}

TEST(Otsu, HonoursStrideOfARoi) {
  const cv::Mat big = testing::random_object_frame(640, 480, 5, 77);
  const cv::Mat roi = big(cv::Rect(13, 7, 301, 203));  // not continuous
  ASSERT_FALSE(roi.isContinuous());
  expect_same_as_opencv(roi, Polarity::kBright, "roi");
}

TEST(Otsu, FlatImagesGiveZeroAndAnAllOneClassMask) {
  for (const int level : {0, 128, 255}) {
    cv::Mat flat(48, 64, CV_8UC1, cv::Scalar(level));
    expect_same_as_opencv(flat, Polarity::kBright, "flat " + std::to_string(level));
  }
  Histogram empty{};
  EXPECT_EQ(otsu_threshold(empty), 0);
}

TEST(Otsu, DarkPolarityIsTheComplement) {
  const cv::Mat f = testing::random_object_frame(160, 120, 4, 5);
  core::ImageBuffer bright(160, 120);
  core::ImageBuffer dark(160, 120);
  Binarizer(Polarity::kBright).process(gray_view_of(f), bright);
  Binarizer(Polarity::kDark).process(gray_view_of(f), dark);
  for (std::size_t i = 0; i < 160 * 120; ++i) ASSERT_EQ(bright.data()[i] ^ dark.data()[i], 0xFF);
}

TEST(Otsu, ContrastFloorTurnsAUniformSceneIntoNoObjects) {
  const vision::RegionGrid grid(320, 240, 4, 4);
  const cv::Mat empty = testing::frame_with_objects_in(grid, {}, 9);  // background noise only
  const cv::Mat busy = testing::frame_with_objects_in(grid, {1, 5}, 9);
  core::ImageBuffer mask(320, 240);
  Binarizer paper;  // no floor: Otsu splits the noise, about half the pixels become "objects"
  paper.process(gray_view_of(empty), mask);
  EXPECT_GT(cv::countNonZero(cv::Mat(240, 320, CV_8UC1, mask.data())), 320 * 240 / 10);
  Binarizer floor(Polarity::kBright, 40);
  floor.process(gray_view_of(empty), mask);
  EXPECT_TRUE(floor.last_low_contrast());
  EXPECT_EQ(cv::countNonZero(cv::Mat(240, 320, CV_8UC1, mask.data())), 0);
  floor.process(gray_view_of(busy), mask);  // real objects are far above the floor
  EXPECT_FALSE(floor.last_low_contrast());
  EXPECT_GT(cv::countNonZero(cv::Mat(240, 320, CV_8UC1, mask.data())), 1000);
}

TEST(Otsu, AUniformBrightFrameBelowTheContrastFloorIsOneObstacleFillingTheView) {
  const vision::RegionGrid grid(320, 240, 4, 4);
  const cv::Mat dark_empty = testing::frame_with_objects_in(grid, {}, 9);  // background noise only
  cv::Mat bright_full = dark_empty + cv::Scalar(150);                     // the same noise, object-bright
  core::ImageBuffer mask(320, 240);
  Binarizer floor(Polarity::kBright, 40, /*uniform_object_level=*/128);
  floor.process(gray_view_of(bright_full), mask);
  EXPECT_TRUE(floor.last_low_contrast());
  EXPECT_EQ(cv::countNonZero(cv::Mat(240, 320, CV_8UC1, mask.data())), 320 * 240);
  floor.process(gray_view_of(dark_empty), mask);  // a dark uniform frame is still empty
  EXPECT_EQ(cv::countNonZero(cv::Mat(240, 320, CV_8UC1, mask.data())), 0);
  Binarizer dark(Polarity::kDark, 40, 128);  // dark objects: the dark uniform frame is the obstacle
  dark.process(gray_view_of(dark_empty), mask);
  EXPECT_EQ(cv::countNonZero(cv::Mat(240, 320, CV_8UC1, mask.data())), 320 * 240);
}

}  // namespace
}  // namespace tgboa::vision
