// demo::RegionTruth: the truth's blocked regions checked one-to-one against an
// independent reference (OpenCV's connected components for the area filter,
// cv::dilate for the margin, a pixel count per region rectangle), the four
// region counts against hand-made decisions, and the PTS matching of truths
// and decided frames.

#include "tgboa/demo/region_truth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace tgboa::demo {
namespace {

constexpr int kW = 640;
constexpr int kH = 480;

// The blocked regions (true = blocked) of a truth mask by the reference rule.
std::vector<bool> reference_blocked(const cv::Mat& mask, const vision::VisionParams& p) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  cv::Mat kept = cv::Mat::zeros(mask.size(), CV_8UC1);
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= p.min_object_area_px) kept.setTo(255, labels == i);
  }
  if (p.safety_margin_px > 0) {
    const int k = 2 * p.safety_margin_px + 1;
    cv::dilate(kept, kept, cv::getStructuringElement(cv::MORPH_RECT, {k, k}), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  }
  const vision::RegionGrid grid(kW, kH, p.grid_rows, p.grid_cols);
  std::vector<bool> blocked;
  for (const vision::Region& r : grid.regions()) {
    const cv::Rect rect(r.rect.x_px, r.rect.y_px, r.rect.width_px, r.rect.height_px);
    blocked.push_back(cv::countNonZero(kept(rect)) > p.overlap_tolerance_px);
  }
  return blocked;
}

pipeline::FrameRecord decided(std::int64_t pts_ns, const std::vector<bool>& blocked) {
  pipeline::FrameRecord r;
  r.pts_ns = pts_ns;
  r.region_count = static_cast<int>(blocked.size());
  for (int i = 0; i < r.region_count; ++i) {
    if (!blocked[static_cast<std::size_t>(i)]) r.free_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
  }
  return r;
}

cv::Mat random_mask(std::mt19937& rng) {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_8UC1);
  const int n = static_cast<int>(rng() % 6);
  for (int i = 0; i < n; ++i) {
    const int w = 1 + static_cast<int>(rng() % 120);
    const int h = 1 + static_cast<int>(rng() % 120);
    const cv::Rect r(static_cast<int>(rng() % kW), static_cast<int>(rng() % kH), w, h);
    m(r & cv::Rect(0, 0, kW, kH)).setTo(255);
  }
  return m;
}

TEST(RegionTruth, TruthBlocksWhatTheReferenceRuleBlocksAndScoresMatch) {
  std::mt19937 rng(17);
  for (const auto& [min_area, margin] : {std::pair{0, 0}, std::pair{400, 0}, std::pair{0, 9}, std::pair{150, 20}}) {
    vision::VisionParams p;
    p.min_object_area_px = min_area;
    p.safety_margin_px = margin;
    RegionTruth truth(p, kW, kH);
    RegionScore expected;
    for (int frame = 0; frame < 40; ++frame) {
      const cv::Mat mask = random_mask(rng);
      const std::vector<bool> ref = reference_blocked(mask, p);
      // A decision that differs from the truth in some regions, at random.
      std::vector<bool> guess = ref;
      for (std::size_t i = 0; i < guess.size(); ++i) {
        if (rng() % 4 == 0) guess[i] = !guess[i];
        expected.true_blocked += guess[i] && ref[i];
        expected.false_blocked += guess[i] && !ref[i];
        expected.missed += !guess[i] && ref[i];
        expected.true_free += !guess[i] && !ref[i];
      }
      const auto pts = static_cast<std::int64_t>(frame) * 11'111'111;
      truth.add_frame(pts, mask);
      truth.on_frame(decided(pts, guess));
    }
    const RegionScore s = truth.score();
    EXPECT_EQ(s.frames, 40u);
    EXPECT_EQ(s.unscored_frames, 0u);
    EXPECT_EQ(s.true_blocked, expected.true_blocked) << "min area " << min_area << ", margin " << margin;
    EXPECT_EQ(s.false_blocked, expected.false_blocked) << "min area " << min_area << ", margin " << margin;
    EXPECT_EQ(s.missed, expected.missed) << "min area " << min_area << ", margin " << margin;
    EXPECT_EQ(s.true_free, expected.true_free) << "min area " << min_area << ", margin " << margin;
    EXPECT_GT(s.true_blocked, 0u);
    EXPECT_NEAR(s.precision(), static_cast<double>(s.true_blocked) / static_cast<double>(s.true_blocked + s.false_blocked), 1e-12);
    EXPECT_NEAR(s.recall(), static_cast<double>(s.true_blocked) / static_cast<double>(s.true_blocked + s.missed), 1e-12);
  }
}

TEST(RegionTruth, FramesAreMatchedByPtsAndTheRestIsUnscored) {
  const vision::VisionParams p;
  RegionTruth truth(p, kW, kH);
  cv::Mat mask = cv::Mat::zeros(kH, kW, CV_8UC1);
  mask(cv::Rect(0, 0, 50, 50)).setTo(255);  // blocks the top-left region only
  const std::vector<bool> ref = reference_blocked(mask, p);
  for (std::int64_t pts : {0, 10, 20}) truth.add_frame(pts, mask);
  truth.on_frame(decided(0, ref));
  truth.on_frame(decided(20, ref));  // frame 10 was never decided: its truth is passed over
  truth.on_frame(decided(30, ref));  // no truth for it
  truth.add_frame(40, cv::Mat::zeros(10, 10, CV_8UC1));  // another size: not scored
  truth.on_frame(decided(40, ref));
  const RegionScore s = truth.score();
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(s.unscored_frames, 2u);
  EXPECT_EQ(s.true_blocked, 2u);
  EXPECT_EQ(s.false_blocked + s.missed, 0u);
  EXPECT_DOUBLE_EQ(s.precision(), 1.0);
  EXPECT_DOUBLE_EQ(s.recall(), 1.0);
}

TEST(RegionTruth, PrecisionAndRecallAreUndefinedWithoutBlockedRegions) {
  RegionScore s;
  s.true_free = 26;
  EXPECT_TRUE(std::isnan(s.precision()));
  EXPECT_TRUE(std::isnan(s.recall()));
  s.missed = 2;
  EXPECT_TRUE(std::isnan(s.precision()));
  EXPECT_DOUBLE_EQ(s.recall(), 0.0);
}

}  // namespace
}  // namespace tgboa::demo
