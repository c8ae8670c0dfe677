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

// The regions each obstacle first .. first + count - 1 occupies by the
// reference rule: its truth pixels in components of at least the minimum
// area, dilated by the margin, reach into the region.
std::vector<std::vector<bool>> reference_occupied(const cv::Mat& labels, int first, int count,
                                                  const vision::VisionParams& p) {
  const cv::Mat mask = labels != 0;
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, cc, stats, centroids, 8, CV_32S);
  cv::Mat kept = cv::Mat::zeros(mask.size(), CV_8UC1);
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= p.min_object_area_px) kept.setTo(255, cc == i);
  }
  const vision::RegionGrid grid(kW, kH, p.grid_rows, p.grid_cols);
  std::vector<std::vector<bool>> occupied(static_cast<std::size_t>(count));
  for (int o = 0; o < count; ++o) {
    cv::Mat mine = kept & (labels == first + o + 1);
    if (cv::countNonZero(mine) > 0 && p.safety_margin_px > 0) {
      const int k = 2 * p.safety_margin_px + 1;
      cv::dilate(mine, mine, cv::getStructuringElement(cv::MORPH_RECT, {k, k}), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
    }
    for (const vision::Region& r : grid.regions()) {
      const cv::Rect rect(r.rect.x_px, r.rect.y_px, r.rect.width_px, r.rect.height_px);
      occupied[static_cast<std::size_t>(o)].push_back(cv::countNonZero(mine(rect)) > 0);
    }
  }
  return occupied;
}

std::vector<bool> reference_occupied(const cv::Mat& labels, int obstacle, const vision::VisionParams& p) {
  return reference_occupied(labels, obstacle, 1, p).front();
}

// Obstacles first + 1 .. first + count painted at random, in painter's
// order as the camera draws (a later, nearer one covers an earlier one).
cv::Mat random_labels(std::mt19937& rng, int first, int count) {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_16UC1);
  const int n = static_cast<int>(rng() % 7);
  for (int i = 0; i < n; ++i) {
    const int w = 1 + static_cast<int>(rng() % 160);
    const int h = 1 + static_cast<int>(rng() % 160);
    const cv::Rect r(static_cast<int>(rng() % kW), static_cast<int>(rng() % kH), w, h);
    m(r & cv::Rect(0, 0, kW, kH)).setTo(first + 1 + static_cast<int>(rng() % static_cast<unsigned>(count)));
  }
  return m;
}

cv::Mat mask_of(const cv::Mat& labels) {
  cv::Mat mask;
  cv::compare(labels, 0, mask, cv::CMP_NE);
  return mask;
}

TEST(RegionTruth, AnObstacleIsSeenWhenTheBlockedRegionsItOccupiesIncludeOneThePipelineBlocked) {
  std::mt19937 rng(23);
  // Every frame shows obstacles of its own (frame f: f x 5 .. f x 5 + 4), so
  // what one RegionTruth accumulates is each frame's verdict on its own.
  constexpr int kPerFrame = 5;
  constexpr int kFrames = 20;
  constexpr int kObstacles = kPerFrame * kFrames;
  int seen_some = 0, missed_some = 0;
  for (const auto& [min_area, margin] : {std::pair{0, 0}, std::pair{300, 0}, std::pair{0, 12}, std::pair{200, 25}}) {
    vision::VisionParams p;
    p.min_object_area_px = min_area;
    p.safety_margin_px = margin;
    RegionTruth truth(p, kW, kH, kObstacles + 1);  // one more than is ever drawn: never in view
    std::vector<bool> expect_in_view(kObstacles + 1, false), expect_seen(kObstacles + 1, false);
    for (int frame = 0; frame < kFrames; ++frame) {
      const cv::Mat labels = random_labels(rng, frame * kPerFrame, kPerFrame);
      const cv::Mat mask = mask_of(labels);
      const std::vector<bool> truth_blocked = reference_blocked(mask, p);
      std::vector<bool> guess = truth_blocked;
      for (std::size_t i = 0; i < guess.size(); ++i) {
        if (rng() % 3 == 0) guess[i] = !guess[i];
      }
      const auto pts = static_cast<std::int64_t>(frame) * 11'111'111;
      truth.add_frame(pts, mask, labels);
      truth.on_frame(decided(pts, guess));
      const auto occupied = reference_occupied(labels, frame * kPerFrame, kPerFrame, p);
      for (int k = 0; k < kPerFrame; ++k) {
        const auto i = static_cast<std::size_t>(frame * kPerFrame + k);
        const std::vector<bool>& mine = occupied[static_cast<std::size_t>(k)];
        for (std::size_t r = 0; r < mine.size(); ++r) {
          expect_in_view[i] = expect_in_view[i] || mine[r];
          expect_seen[i] = expect_seen[i] || (mine[r] && guess[r] && truth_blocked[r]);
        }
      }
    }
    EXPECT_EQ(truth.truncated_frames(), 0u);
    for (std::size_t i = 0; i <= kObstacles; ++i) {
      const std::string where =
          "min area " + std::to_string(min_area) + ", margin " + std::to_string(margin) + ", obstacle " + std::to_string(i);
      EXPECT_EQ(truth.in_view(i), expect_in_view[i]) << where;
      EXPECT_EQ(truth.seen(i), expect_seen[i]) << where;
      EXPECT_EQ(truth.sight(i), expect_seen[i]      ? ObstacleSight::kBlocked
                                : expect_in_view[i] ? ObstacleSight::kNotBlocked
                                                    : ObstacleSight::kNeverInView)
          << where;
      seen_some += expect_seen[i] ? 1 : 0;
      missed_some += expect_in_view[i] && !expect_seen[i] ? 1 : 0;
    }
  }
  EXPECT_GT(seen_some, 20);
  EXPECT_GT(missed_some, 20);
}

TEST(RegionTruth, SeenAccumulatesOverScoredFramesOnly) {
  vision::VisionParams p;
  p.safety_margin_px = 0;
  cv::Mat labels = cv::Mat::zeros(kH, kW, CV_16UC1);
  labels(cv::Rect(0, 0, 40, 40)).setTo(1);          // obstacle 0: the top-left region only
  labels(cv::Rect(kW - 40, kH - 40, 40, 40)).setTo(3);  // obstacle 2: the bottom-right one
  const cv::Mat mask = mask_of(labels);
  const std::vector<bool> truth_blocked = reference_blocked(mask, p);
  std::vector<bool> only_top_left(truth_blocked.size(), false);
  for (std::size_t r = 0; r < only_top_left.size(); ++r) {
    only_top_left[r] = truth_blocked[r] && reference_occupied(labels, 0, p)[r];
  }
  RegionTruth truth(p, kW, kH, 4);
  truth.add_frame(0, mask, labels);
  truth.on_frame(decided(0, std::vector<bool>(truth_blocked.size(), false)));  // blind: nothing blocked
  EXPECT_TRUE(truth.in_view(0));
  EXPECT_FALSE(truth.seen(0));
  truth.add_frame(10, mask, labels);
  truth.on_frame(decided(10, only_top_left));
  truth.on_frame(decided(20, truth_blocked));  // no truth for it: unscored, sees nothing
  EXPECT_TRUE(truth.seen(0));
  EXPECT_FALSE(truth.seen(2));
  EXPECT_EQ(truth.sight(2), ObstacleSight::kNotBlocked);
  EXPECT_EQ(truth.sight(1), ObstacleSight::kNeverInView);
  EXPECT_EQ(truth.sight(3), ObstacleSight::kNeverInView);
  EXPECT_FALSE(truth.in_view(99));
  EXPECT_EQ(truth.sight(99), ObstacleSight::kUnknown);  // not an obstacle of this world
  EXPECT_EQ(truth.score().frames, 2u);
  EXPECT_EQ(truth.score().unscored_frames, 1u);
}

TEST(RegionTruth, TheMarginExtendsAnObstacleIntoTheNextRegion) {
  vision::VisionParams p;
  p.safety_margin_px = 10;
  const vision::RegionGrid grid(kW, kH, p.grid_rows, p.grid_cols);
  // R6 is cell (0, 0), R5 cell (0, 1) (region_grid.hpp); the obstacle ends
  // 5 px before the cell border, within the margin of R5.
  const int border_x = grid.col_begin_px(1);
  cv::Mat labels = cv::Mat::zeros(kH, kW, CV_16UC1);
  labels(cv::Rect(border_x - 60, 20, 55, 40)).setTo(1);
  const cv::Mat mask = mask_of(labels);
  std::vector<bool> only_r5(static_cast<std::size_t>(grid.region_count()), false);
  only_r5[static_cast<std::size_t>(grid.cell_region(0, 1))] = true;
  RegionTruth truth(p, kW, kH, 1);
  truth.add_frame(0, mask, labels);
  truth.on_frame(decided(0, only_r5));
  EXPECT_TRUE(truth.seen(0));
  EXPECT_TRUE(reference_occupied(labels, 0, p)[static_cast<std::size_t>(grid.cell_region(0, 1))]);

  p.safety_margin_px = 4;  // short of the border: R5 is not its
  RegionTruth narrow(p, kW, kH, 1);
  narrow.add_frame(0, mask, labels);
  narrow.on_frame(decided(0, only_r5));
  EXPECT_TRUE(narrow.in_view(0));
  EXPECT_FALSE(narrow.seen(0));
}

TEST(RegionTruth, MoreObstaclesThanTrackedMakesAnUnseenOneUnknown) {
  const vision::VisionParams p;
  cv::Mat labels = cv::Mat::zeros(kH, kW, CV_16UC1);
  labels(cv::Rect(0, 0, 40, 40)).setTo(1);
  labels(cv::Rect(300, 200, 40, 40)).setTo(5);  // obstacle 4, beyond the two tracked
  RegionTruth truth(p, kW, kH, 2);
  truth.add_frame(0, mask_of(labels), labels);
  truth.on_frame(decided(0, std::vector<bool>(13, false)));
  EXPECT_EQ(truth.truncated_frames(), 1u);
  EXPECT_TRUE(truth.in_view(0));
  // Nothing was blocked, but a truncated frame could have hidden a blocked
  // region of any obstacle: not seen is not known.
  EXPECT_EQ(truth.sight(0), ObstacleSight::kUnknown);
  EXPECT_EQ(truth.sight(1), ObstacleSight::kUnknown);
  // Without labels, a world with obstacles cannot tell them apart either.
  RegionTruth blind(p, kW, kH, 2);
  blind.add_frame(0, mask_of(labels));
  blind.on_frame(decided(0, std::vector<bool>(13, true)));
  EXPECT_EQ(blind.score().frames, 1u);
  EXPECT_EQ(blind.truncated_frames(), 1u);
  EXPECT_FALSE(blind.in_view(0));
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
