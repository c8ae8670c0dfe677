// The stock OpenCV chain (tgboa/bench/stock_chain.hpp): the regions it
// reports occupied are those the frame's objects are in; the area filter,
// the tolerance and dark polarity act as documented; run() equals its steps
// taken one by one; and it agrees with our kernels (plan::FrameAnalyzer) on
// the same gray frame, which is what `tgboa bench` checks per frame.

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "support/synthetic_frames.hpp"
#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::bench {
namespace {

TEST(StockChain, FreeRegionsAreThoseWithoutObjects) {
  const vision::RegionGrid grid(640, 480, 4, 4);
  for (int experiment = 1; experiment <= 3; ++experiment) {
    const std::vector<int> blocked = testing::paper_experiment_blocked(experiment);
    const cv::Mat gray = testing::frame_with_objects_in(grid, blocked, static_cast<std::uint32_t>(experiment));
    StockChain chain;
    const int t = chain.run(gray, grid);
    EXPECT_GT(t, 45);
    EXPECT_LT(t, 205);
    EXPECT_EQ(chain.objects(), static_cast<int>(blocked.size())) << "experiment " << experiment;
    ASSERT_EQ(chain.counts().size(), static_cast<std::size_t>(grid.region_count()));
    for (int i = 0; i < grid.region_count(); ++i) {
      const bool is_blocked = std::find(blocked.begin(), blocked.end(), i + 1) != blocked.end();
      EXPECT_EQ(chain.is_free(i), !is_blocked) << "experiment " << experiment << " R" << i + 1;
      EXPECT_EQ(chain.counts()[static_cast<std::size_t>(i)] > 0, is_blocked) << "R" << i + 1;
    }
  }
}

TEST(StockChain, SmallObjectsAreErasedAndToleranceAllowsAFewPixels) {
  const vision::RegionGrid grid(640, 480, 4, 4);
  cv::Mat gray(480, 640, CV_8UC1, cv::Scalar(40));
  cv::rectangle(gray, cv::Rect(300, 200, 5, 5), cv::Scalar(220), cv::FILLED);  // 25 px in R1
  StockChain plain;
  plain.run(gray, grid);
  EXPECT_EQ(plain.counts()[0], 25);
  EXPECT_FALSE(plain.is_free(0));

  vision::VisionParams filtered;
  filtered.min_object_area_px = 26;
  StockChain small_erased(filtered);
  small_erased.run(gray, grid);
  EXPECT_EQ(small_erased.counts()[0], 0);
  EXPECT_TRUE(small_erased.is_free(0));
  EXPECT_EQ(cv::countNonZero(small_erased.mask()), 0);

  vision::VisionParams tolerant;
  tolerant.overlap_tolerance_px = 25;
  StockChain tolerating(tolerant);
  tolerating.run(gray, grid);
  EXPECT_EQ(tolerating.counts()[0], 25);
  EXPECT_TRUE(tolerating.is_free(0));
}

TEST(StockChain, DarkPolarityMarksTheDarkClass) {
  const vision::RegionGrid grid(320, 240, 4, 4);
  cv::Mat gray(240, 320, CV_8UC1, cv::Scalar(200));
  cv::rectangle(gray, cv::Rect(10, 10, 20, 20), cv::Scalar(30), cv::FILLED);  // top-left cell
  vision::VisionParams dark;
  dark.polarity = vision::Polarity::kDark;
  StockChain chain(dark);
  chain.run(gray, grid);
  EXPECT_EQ(chain.objects(), 1);
  EXPECT_EQ(cv::countNonZero(chain.mask()), 400);
}

TEST(StockChain, RunEqualsItsStepsOneByOne) {
  const vision::RegionGrid grid(640, 480, 4, 4);
  vision::VisionParams p;
  p.min_object_area_px = 900;
  const cv::Mat gray = testing::random_object_frame(640, 480, 9, 5);
  StockChain whole(p);
  StockStepTimes times;
  const int t = whole.run(gray, grid, &times);
  EXPECT_GE(times.threshold_ns, 0);
  EXPECT_GT(times.cc_ns, 0);

  StockChain steps(p);
  EXPECT_EQ(steps.threshold(gray), t);
  cv::Mat mask = steps.mask().clone();
  EXPECT_EQ(steps.label(mask), whole.objects());
  steps.erase_small_objects(mask);
  steps.count(mask, grid);
  EXPECT_EQ(steps.counts(), whole.counts());
  EXPECT_EQ(steps.free_bits(), whole.free_bits());
  EXPECT_EQ(cv::countNonZero(mask != whole.mask()), 0);
}

TEST(StockChain, AgreesWithOurKernelsOnSeededFrames) {
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    vision::VisionParams p;
    p.min_object_area_px = static_cast<int>(seed % 3) * 500;
    p.overlap_tolerance_px = static_cast<int>(seed % 2) * 40;
    plan::FrameAnalyzer analyzer(p, plan::CameraParams{}, plan::PlanParams{});
    StockChain chain(p);
    const cv::Mat gray = testing::random_object_frame(640, 480, 2 + static_cast<int>(seed % 8), seed);
    const plan::FrameAnalysis& a = analyzer.analyze(vision::gray_view_of(gray));
    const int t = chain.run(gray, analyzer.grid());
    ASSERT_EQ(a.threshold, t) << "seed " << seed;
    for (int i = 0; i < analyzer.grid().region_count(); ++i) {
      const auto k = static_cast<std::size_t>(i);
      ASSERT_EQ(a.occupancy.overlap_px[k], chain.counts()[k]) << "seed " << seed << " R" << i + 1;
      ASSERT_EQ(a.occupancy.is_free(i), chain.is_free(i)) << "seed " << seed << " R" << i + 1;
    }
  }
}

}  // namespace
}  // namespace tgboa::bench
