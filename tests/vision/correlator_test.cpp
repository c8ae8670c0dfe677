#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "support/synthetic_frames.hpp"
#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::vision {
namespace {

Occupancy correlate(const cv::Mat& mask, const VisionParams& p, const RegionGrid& g) {
  ComponentLabeller labeller(mask.cols, mask.rows);
  RegionCorrelator correlator(p);
  correlator.reserve(mask.cols, mask.rows);
  Occupancy occ;
  correlator.process(labeller.process(gray_view_of(mask)), g, occ);
  return occ;
}

// Reference: per-pixel count of the (filtered, dilated) mask in each region;
// the objects are the stock chain's (connectedComponentsWithStats).
std::vector<long long> reference_overlap(const cv::Mat& mask, const VisionParams& p, const RegionGrid& g) {
  bench::StockChain chain;
  const int n = chain.label(mask) + 1;
  const cv::Mat& labels = chain.labels();
  const cv::Mat& stats = chain.stats();
  cv::Mat kept = cv::Mat::zeros(mask.size(), CV_8UC1);
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l > 0 && l < n && stats.at<int>(l, cv::CC_STAT_AREA) >= p.min_object_area_px) kept.at<std::uint8_t>(y, x) = 255;
    }
  }
  if (p.safety_margin_px > 0) {
    const int k = 2 * p.safety_margin_px + 1;
    cv::dilate(kept, kept, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)), cv::Point(-1, -1), 1,
               cv::BORDER_CONSTANT, cv::Scalar(0));
  }
  std::vector<long long> out(static_cast<std::size_t>(g.region_count()), 0);
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (kept.at<std::uint8_t>(y, x)) ++out[static_cast<std::size_t>(g.cell_region(g.row_of_y(y), g.col_of_x(x)))];
    }
  }
  return out;
}

TEST(RegionCorrelator, EqualsPixelCountsWithAreaFilterAndMargin) {
  const RegionGrid g(640, 480, 4, 4);
  for (std::uint32_t seed = 1; seed <= 12; ++seed) {
    cv::Mat f = testing::random_object_frame(640, 480, 3 + static_cast<int>(seed % 6), seed);
    bench::StockChain chain;
    chain.threshold(f);
    const cv::Mat mask = chain.mask().clone();
    VisionParams p;
    p.min_object_area_px = static_cast<int>(seed % 3) * 900;
    p.safety_margin_px = static_cast<int>(seed % 4) * 5;
    const auto expected = reference_overlap(mask, p, g);
    const Occupancy occ = correlate(mask, p, g);
    for (int i = 0; i < g.region_count(); ++i) {
      ASSERT_EQ(occ.overlap_px[static_cast<std::size_t>(i)], expected[static_cast<std::size_t>(i)])
          << "seed " << seed << " R" << i + 1 << " margin " << p.safety_margin_px;
      EXPECT_EQ(occ.is_free(i), expected[static_cast<std::size_t>(i)] == 0);
    }
  }
}

TEST(RegionCorrelator, OnePixelOverTheBorderBlocksTheNeighbour) {
  const RegionGrid g(640, 480, 4, 4);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  // A bar inside R7 (cells x 0..159, y 120..239) reaching x = 160: one pixel
  // column inside R1.
  cv::rectangle(mask, cv::Rect(20, 150, 141, 40), cv::Scalar(255), cv::FILLED);
  const Occupancy occ = correlate(mask, VisionParams{}, g);
  EXPECT_EQ(occ.overlap_px[6], 140 * 40);
  EXPECT_EQ(occ.overlap_px[0], 40);
  EXPECT_FALSE(occ.is_free(0));
  EXPECT_EQ(occ.free_count, 11);
  // The same bar one pixel shorter leaves R1 free.
  mask.setTo(0);
  cv::rectangle(mask, cv::Rect(20, 150, 140, 40), cv::Scalar(255), cv::FILLED);
  EXPECT_TRUE(correlate(mask, VisionParams{}, g).is_free(0));
}

TEST(RegionCorrelator, EmptyAndFullFrames) {
  const RegionGrid g(320, 240, 4, 4);
  const Occupancy empty = correlate(cv::Mat::zeros(240, 320, CV_8UC1), VisionParams{}, g);
  EXPECT_EQ(empty.free_count, 13);
  EXPECT_EQ(empty.kept_objects, 0);
  const Occupancy full = correlate(cv::Mat(240, 320, CV_8UC1, cv::Scalar(255)), VisionParams{}, g);
  EXPECT_EQ(full.free_count, 0);
  EXPECT_EQ(full.overlap_px[0], 160 * 120);
}

TEST(RegionCorrelator, TinyObjectsBelowTheMinimumAreaAreIgnored) {
  const RegionGrid g(640, 480, 4, 4);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(mask, cv::Rect(300, 200, 3, 3), cv::Scalar(255), cv::FILLED);  // 9 px in R1
  VisionParams p;
  EXPECT_FALSE(correlate(mask, p, g).is_free(0));  // paper default: any pixel blocks
  p.min_object_area_px = 10;
  const Occupancy occ = correlate(mask, p, g);
  EXPECT_TRUE(occ.is_free(0));
  EXPECT_EQ(occ.kept_objects, 0);
}

TEST(RegionCorrelator, ToleranceAllowsAFewPixels) {
  const RegionGrid g(640, 480, 4, 4);
  cv::Mat mask = cv::Mat::zeros(480, 640, CV_8UC1);
  cv::rectangle(mask, cv::Rect(300, 200, 5, 5), cv::Scalar(255), cv::FILLED);  // 25 px in R1
  VisionParams p;
  p.overlap_tolerance_px = 25;
  EXPECT_TRUE(correlate(mask, p, g).is_free(0));
  p.overlap_tolerance_px = 24;
  EXPECT_FALSE(correlate(mask, p, g).is_free(0));
}

// Brute force, independent of the run-based code and of cv::dilate: the kept
// objects' pixels (8-connected components of at least min_object_area_px,
// from OpenCV), dilated by a (2m+1)^2 square clipped to the image with plain
// separable loops (a pixel is covered iff some kept pixel lies within m in
// both x and y), counted per region through the grid's cell map.
struct BruteForce {
  std::vector<std::int64_t> overlap_px;
  int kept_objects = 0;
};

BruteForce brute_force(const cv::Mat& mask, const VisionParams& p, const RegionGrid& g) {
  bench::StockChain chain;
  const int n = chain.label(mask) + 1;
  const cv::Mat& labels = chain.labels();
  const cv::Mat& stats = chain.stats();
  BruteForce out;
  std::vector<bool> keep(static_cast<std::size_t>(n), false);
  for (int l = 1; l < n; ++l) {
    keep[static_cast<std::size_t>(l)] = stats.at<int>(l, cv::CC_STAT_AREA) >= p.min_object_area_px;
    out.kept_objects += keep[static_cast<std::size_t>(l)] ? 1 : 0;
  }
  const int w = mask.cols, h = mask.rows, m = p.safety_margin_px;
  auto at = [w](std::vector<std::uint8_t>& v, int x, int y) -> std::uint8_t& {
    return v[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x)];
  };
  std::vector<std::uint8_t> kept(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) at(kept, x, y) = keep[static_cast<std::size_t>(labels.at<int>(y, x))] ? 1 : 0;
  }
  std::vector<std::uint8_t> wide(kept.size(), 0), covered(kept.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int xx = std::max(0, x - m); xx <= std::min(w - 1, x + m) && at(wide, x, y) == 0; ++xx) {
        at(wide, x, y) = at(kept, xx, y);
      }
    }
  }
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      for (int yy = std::max(0, y - m); yy <= std::min(h - 1, y + m) && at(covered, x, y) == 0; ++yy) {
        at(covered, x, y) = at(wide, x, yy);
      }
    }
  }
  out.overlap_px.assign(static_cast<std::size_t>(g.region_count()), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (at(covered, x, y) != 0) ++out.overlap_px[static_cast<std::size_t>(g.cell_region(g.row_of_y(y), g.col_of_x(x)))];
    }
  }
  return out;
}

// Seeded random binary masks of several kinds (integer arithmetic on
// mt19937's output only, so the frames are the same with every library).
cv::Mat random_mask(int w, int h, std::mt19937& rng) {
  cv::Mat mask = cv::Mat::zeros(h, w, CV_8UC1);
  const std::uint32_t kind = rng() % 5;
  if (kind == 0 || kind == 1) {  // sparse or dense salt
    const std::uint32_t per_mille = kind == 0 ? 1 + rng() % 60 : 300 + rng() % 500;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) mask.at<std::uint8_t>(y, x) = rng() % 1000 < per_mille ? 255 : 0;
    }
  } else if (kind == 2) {  // rectangles and ellipses of random size
    const int objects = 1 + static_cast<int>(rng() % 6);
    for (int i = 0; i < objects; ++i) {
      const cv::Point c(static_cast<int>(rng() % static_cast<std::uint32_t>(w)),
                        static_cast<int>(rng() % static_cast<std::uint32_t>(h)));
      const cv::Size axes(1 + static_cast<int>(rng() % static_cast<std::uint32_t>(std::max(1, w / 3))),
                          1 + static_cast<int>(rng() % static_cast<std::uint32_t>(std::max(1, h / 3))));
      if (rng() % 2 == 0) {
        cv::rectangle(mask, cv::Rect(c - cv::Point(axes.width, axes.height), axes), cv::Scalar(255), cv::FILLED);
      } else {
        cv::ellipse(mask, c, axes, static_cast<double>(rng() % 180), 0.0, 360.0, cv::Scalar(255), cv::FILLED);
      }
    }
  } else if (kind == 3) {  // 1-px stripes (vertical, horizontal) or a checkerboard: many runs
    const std::uint32_t pattern = rng() % 3;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const bool on = pattern == 0 ? x % 2 == 0 : pattern == 1 ? y % 2 == 0 : (x + y) % 2 == 0;
        mask.at<std::uint8_t>(y, x) = on ? 255 : 0;
      }
    }
  } else {  // a few isolated pixels and short runs near the borders
    const int count = 1 + static_cast<int>(rng() % 8);
    for (int i = 0; i < count; ++i) {
      const int x = rng() % 2 == 0 ? static_cast<int>(rng() % static_cast<std::uint32_t>(w))
                                   : (rng() % 2 == 0 ? 0 : w - 1);
      const int y = static_cast<int>(rng() % static_cast<std::uint32_t>(h));
      const int len = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < len && x + k < w; ++k) mask.at<std::uint8_t>(y, x + k) = 255;
    }
  }
  return mask;
}

// GIVEN one correlator per parameter set, reused over many seeded frames of
// different sizes (down to 1-px cells) and kinds, with margins from 0 to
// larger than the frame and area filters that drop some objects,
// WHEN it correlates each frame,
// THEN every region's overlap, the free flags, free_count and kept_objects
// equal the brute-force dilation's.
TEST(RegionCorrelator, EqualsBruteForceDilationOnRandomFrames) {
  std::mt19937 rng(20261214u);
  constexpr int kMaxSide = 70;
  int compared = 0;
  for (int params_set = 0; params_set < 60; ++params_set) {
    VisionParams p;
    p.grid_rows = 3 + static_cast<int>(rng() % 4);
    p.grid_cols = 3 + static_cast<int>(rng() % 4);
    static constexpr int kMargins[] = {0, 1, 2, 3, 5, 8, 13, 34, 69, 70, 71, 140, 256};
    p.safety_margin_px = kMargins[params_set % static_cast<int>(std::size(kMargins))];
    static constexpr int kAreas[] = {0, 1, 2, 3, 7, 40};
    p.min_object_area_px = kAreas[rng() % std::size(kAreas)];
    p.overlap_tolerance_px = rng() % 3 == 0 ? static_cast<int>(rng() % 50) : 0;
    RegionCorrelator correlator(p);
    correlator.reserve(kMaxSide, kMaxSide);
    ComponentLabeller labeller(kMaxSide, kMaxSide);
    for (int frame = 0; frame < 12; ++frame) {
      const auto side = [&](int cells) {
        switch (rng() % 4) {
          case 0: return cells;  // 1-px cells
          case 1: return cells + static_cast<int>(rng() % 3);
          default: return cells + static_cast<int>(rng() % static_cast<std::uint32_t>(kMaxSide - cells + 1));
        }
      };
      const int w = side(p.grid_cols);
      const int h = side(p.grid_rows);
      const RegionGrid g(w, h, p.grid_rows, p.grid_cols);
      const cv::Mat mask = random_mask(w, h, rng);
      const BruteForce expected = brute_force(mask, p, g);
      Occupancy occ;
      correlator.process(labeller.process(gray_view_of(mask)), g, occ);
      const std::string where = "params set " + std::to_string(params_set) + " frame " + std::to_string(frame) + ": " +
                                std::to_string(w) + "x" + std::to_string(h) + ", margin " +
                                std::to_string(p.safety_margin_px) + ", min area " +
                                std::to_string(p.min_object_area_px);
      ASSERT_EQ(occ.region_count, g.region_count()) << where;
      ASSERT_EQ(occ.kept_objects, expected.kept_objects) << where;
      int free_count = 0;
      for (int i = 0; i < g.region_count(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        ASSERT_EQ(occ.overlap_px[k], expected.overlap_px[k]) << where << ", R" << i + 1;
        const bool free = expected.overlap_px[k] <= p.overlap_tolerance_px;
        ASSERT_EQ(occ.is_free(i), free) << where << ", R" << i + 1;
        free_count += free ? 1 : 0;
      }
      ASSERT_EQ(occ.free_count, free_count) << where;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 60 * 12);
}

// The fuzz input that stalled the margin dilation (2031x113 alternating
// pixels, margin 256), and full-size noise with a large margin, are exact.
TEST(RegionCorrelator, LargeMarginOnNoisyFramesEqualsBruteForce) {
  struct Case {
    int w, h, margin, min_area;
  };
  for (const Case c : {Case{2031, 113, 256, 0}, Case{640, 480, 64, 0}, Case{640, 480, 7, 3}, Case{640, 480, 256, 2}}) {
    cv::Mat mask = cv::Mat::zeros(c.h, c.w, CV_8UC1);
    std::mt19937 rng(static_cast<std::uint32_t>(c.w * 7 + c.margin));
    for (int y = 0; y < c.h; ++y) {
      for (int x = 0; x < c.w; ++x) {
        const bool on = c.min_area == 0 ? x % 2 == 0 : rng() % 1000 < 40;
        mask.at<std::uint8_t>(y, x) = on ? 255 : 0;
      }
    }
    VisionParams p;
    p.safety_margin_px = c.margin;
    p.min_object_area_px = c.min_area;
    const RegionGrid g(c.w, c.h, p.grid_rows, p.grid_cols);
    const BruteForce expected = brute_force(mask, p, g);
    const Occupancy occ = correlate(mask, p, g);
    EXPECT_EQ(occ.kept_objects, expected.kept_objects);
    for (int i = 0; i < g.region_count(); ++i) {
      ASSERT_EQ(occ.overlap_px[static_cast<std::size_t>(i)], expected.overlap_px[static_cast<std::size_t>(i)])
          << c.w << "x" << c.h << " margin " << c.margin << " R" << i + 1;
    }
  }
}

}  // namespace
}  // namespace tgboa::vision
