// The horizon split (VisionParams::horizon = level, and = attitude for a
// tilted camera, whose sky is found here from the rotation itself) and
// per-frame polarity (kMinority) against OpenCV: each band of the frame thresholded on its own
// by cv::threshold(THRESH_OTSU), the polarity and the contrast floor decided
// from OpenCV's own class statistics, the labelling checked against
// connectedComponentsWithStats of that mask. The fused path (decide, then
// label the gray frame) must equal it pixel for pixel and object for object.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <vector>
#include <opencv2/imgproc.hpp>
#include <string>

#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/simd_targets.hpp"
#include "vision/opencv_components.hpp"

namespace tgboa::vision {
namespace {

// A level camera's view, drawn with OpenCV: a sky gradient with bright
// clouds above `horizon`, a blurred noise texture below, and obstacles of
// both polarities, one straddling the horizon.
cv::Mat natural_like(int width, int height, int horizon, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat g(height, width, CV_8UC1);
  for (int y = 0; y < horizon; ++y) {
    const double f = horizon > 1 ? static_cast<double>(y) / (horizon - 1) : 1.0;
    g.row(y).setTo(cv::Scalar(150 + 65 * f));
  }
  for (int c = 0; c < 4; ++c) {
    cv::ellipse(g, cv::Point(rng.uniform(0, width), rng.uniform(0, std::max(horizon, 1))),
                cv::Size(rng.uniform(20, 90), rng.uniform(5, 15)), 0, 0, 360, cv::Scalar(235), cv::FILLED);
  }
  if (horizon < height) {
    cv::Mat ground(height - horizon, width, CV_8UC1);
    rng.fill(ground, cv::RNG::UNIFORM, 70, 170);
    cv::GaussianBlur(ground, ground, cv::Size(0, 0), 3.0);
    ground.copyTo(g.rowRange(horizon, height));
  }
  const auto box = [&](int level) {
    const int w = rng.uniform(width / 20, width / 5);
    const int h = rng.uniform(height / 10, height / 2);
    cv::rectangle(g, cv::Rect(rng.uniform(0, width - w), rng.uniform(0, height - h), w, h), cv::Scalar(level),
                  cv::FILLED);
  };
  box(rng.uniform(30, 80));    // darker than everything
  box(rng.uniform(200, 250));  // brighter than the ground
  const int x = rng.uniform(0, width - 12);
  cv::rectangle(g, cv::Rect(x, std::max(horizon - height / 4, 0), 12, height / 2), cv::Scalar(60), cv::FILLED);
  cv::Mat noise(g.size(), CV_16SC1);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat g16;
  g.convertTo(g16, CV_16SC1);
  cv::add(g16, noise, g16);
  g16.convertTo(g, CV_8UC1);  // saturating
  return g;
}

// One band as OpenCV decides it: Otsu's split, the object class by the
// polarity (minority: the class with fewer pixels, bright on a tie), the
// contrast floor (class means closer than min_contrast: no object, or all
// object when the band's mean is on the object side of uniform_level).
cv::Mat opencv_band(const cv::Mat& band, Polarity polarity, int min_contrast, int uniform_level) {
  cv::Mat bright;
  const double t = cv::threshold(band, bright, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
  (void)t;
  const int above = cv::countNonZero(bright);
  const bool dark = polarity == Polarity::kDark ||
                    (polarity == Polarity::kMinority && 2 * static_cast<std::int64_t>(above) >
                                                            static_cast<std::int64_t>(band.total()));
  cv::Mat out = dark ? 255 - bright : bright;
  if (min_contrast > 0) {
    const cv::Mat below_mask = bright == 0;
    const double mean_below = cv::countNonZero(below_mask) > 0 ? cv::mean(band, below_mask)[0] : -1.0;
    const double mean_above = above > 0 ? cv::mean(band, bright)[0] : -1.0;
    const double lo = mean_below < 0 ? mean_above : mean_below;
    const double hi = mean_above < 0 ? lo : mean_above;
    if (hi - lo < min_contrast) {
      const double mean = cv::mean(band)[0];
      const bool filled = uniform_level <= 255 && polarity != Polarity::kMinority &&
                          (polarity == Polarity::kBright ? mean >= uniform_level : mean <= 255.0 - uniform_level);
      out.setTo(filled ? 255 : 0);
    }
  }
  return out;
}

int split_of(double cy, int height) {
  if (std::isnan(cy)) cy = height / 2.0;
  return std::clamp(static_cast<int>(std::ceil(cy - 0.5)), 0, height);
}

// The ground band row by row, with OpenCV's sort and inRange: the row's
// median (the lower one of an even row: element ceil(W/2) - 1 in order), its
// median absolute deviation likewise, and everything outside median +- d an
// object, d = max(floor, round(k 1.4826 MAD)); bright polarity counts only
// brighter pixels, dark only darker ones.
cv::Mat opencv_rows(const cv::Mat& band, const VisionParams& p) {
  cv::Mat out(band.size(), CV_8UC1);
  const int at = (band.cols + 1) / 2 - 1;
  for (int y = 0; y < band.rows; ++y) {
    cv::Mat sorted;
    cv::sort(band.row(y), sorted, cv::SORT_EVERY_ROW | cv::SORT_ASCENDING);
    const int median = sorted.at<std::uint8_t>(0, at);
    cv::Mat deviation;
    cv::absdiff(band.row(y), cv::Scalar(median), deviation);
    cv::sort(deviation, deviation, cv::SORT_EVERY_ROW | cv::SORT_ASCENDING);
    const int mad = deviation.at<std::uint8_t>(0, at);
    const int d = std::max(p.row_median_floor_levels, static_cast<int>(std::lround(p.row_median_k * 1.4826 * mad)));
    const int lo = p.ground_polarity == Polarity::kBright ? 0 : std::max(median - d, 0);
    const int hi = p.ground_polarity == Polarity::kDark ? 255 : std::min(median + d, 255);
    cv::Mat inside;
    cv::inRange(band.row(y), cv::Scalar(lo), cv::Scalar(hi), inside);
    cv::Mat object = 255 - inside;
    object.copyTo(out.row(y));
  }
  return out;
}

// A band's pixel `at` places from the darkest (0: the darkest itself), in
// the order std::sort gives.
int band_element(const cv::Mat& band, std::size_t at) {
  std::vector<std::uint8_t> v;
  for (int y = 0; y < band.rows; ++y) v.insert(v.end(), band.ptr(y), band.ptr(y) + band.cols);
  std::sort(v.begin(), v.end());
  return v[at];
}

// The lower median of a band's pixels (element ceil(n/2) - 1 in order).
int band_median(const cv::Mat& band) { return band_element(band, (band.total() + 1) / 2 - 1); }

// The level at a band's bright end as vision.sky_bright_share reads: at most
// floor(share n) of its n pixels above it, the lowest such (element
// n - floor(share n) - 1 in order).
int band_bright_level(const cv::Mat& band, double share) {
  const std::size_t n = band.total();
  return band_element(band, n - static_cast<std::size_t>(share * static_cast<double>(n)) - 1);
}

// One frame's sky test contrast: the medians' difference, and with a bright
// share the larger of that and the sky's bright end (the share) minus the
// ground's (a third of it).
int sky_test_contrast(const cv::Mat& sky, const cv::Mat& ground, const VisionParams& p) {
  const int medians = band_median(sky) - band_median(ground);
  if (p.sky_bright_share <= 0.0) return medians;
  return std::max(medians,
                  band_bright_level(sky, p.sky_bright_share) - band_bright_level(ground, p.sky_bright_share / 3.0));
}

// Whether the frame is split: a horizon, and with a sky contrast, a sky band
// that much above the ground band (sky_test_contrast).
bool opencv_splits(const cv::Mat& gray, const VisionParams& p, double cy) {
  if (p.horizon == Horizon::kNone) return false;
  if (p.sky_contrast_levels == 0) return true;
  const int split = std::clamp(static_cast<int>(std::ceil((std::isnan(cy) ? gray.rows / 2.0 : cy) - 0.5)), 0, gray.rows);
  if (split == 0 || split == gray.rows) return false;
  return sky_test_contrast(gray.rowRange(0, split), gray.rowRange(split, gray.rows), p) >= p.sky_contrast_levels;
}

cv::Mat opencv_mask(const cv::Mat& gray, const VisionParams& p, double cy) {
  if (!opencv_splits(gray, p, cy)) {
    return opencv_band(gray, p.polarity, p.min_contrast_levels, p.uniform_object_level);
  }
  const int split = split_of(cy, gray.rows);
  cv::Mat mask(gray.size(), CV_8UC1, cv::Scalar(0));
  if (split > 0) {
    const int sky_floor = p.sky_min_contrast_levels < 0 ? p.min_contrast_levels : p.sky_min_contrast_levels;
    opencv_band(gray.rowRange(0, split), p.sky_polarity, sky_floor, p.uniform_object_level)
        .copyTo(mask.rowRange(0, split));
  }
  if (split < gray.rows) {
    const cv::Mat band = gray.rowRange(split, gray.rows);
    (p.ground_threshold == GroundThreshold::kRowMedian
         ? opencv_rows(band, p)
         : opencv_band(band, p.ground_polarity, p.min_contrast_levels, p.uniform_object_level))
        .copyTo(mask.rowRange(split, gray.rows));
  }
  return mask;
}

cv::Mat our_mask(const cv::Mat& gray, const VisionParams& p, double cy) {
  Binarizer b(p, cy);
  core::ImageBuffer mask(gray.cols, gray.rows);
  b.process(gray_view_of(gray), mask);
  return cv::Mat(gray.rows, gray.cols, CV_8UC1, mask.data()).clone();
}

void expect_same(const cv::Mat& gray, const VisionParams& p, double cy, const std::string& what) {
  const cv::Mat expected = opencv_mask(gray, p, cy);
  const cv::Mat got = our_mask(gray, p, cy);
  ASSERT_EQ(cv::countNonZero(expected != got), 0) << what;
  // The fused path labels the gray frame against the decision.
  Binarizer b(p, cy);
  const BinarizeDecision d = b.decide(gray_view_of(gray));
  ComponentLabeller labeller(gray.cols, gray.rows);
  const ComponentSet fused = labeller.process(gray_view_of(gray), d);
  testing::expect_set_same_as_opencv(expected, fused, what);
}

VisionParams level_params() {
  VisionParams p;
  p.horizon = Horizon::kLevel;
  p.sky_polarity = Polarity::kDark;
  p.ground_polarity = Polarity::kMinority;
  return p;
}

TEST(Horizon, EachBandSplitsAsOpenCvSplitsItAlone) {
  // The sky's own floor: the same as the others (-1), none, and above and
  // below the ground's, so a frame's sky can be under its floor while the
  // ground is split.
  const std::vector<std::pair<int, int>> floors = {{0, -1}, {30, -1}, {30, 0}, {30, 60}, {0, 45}, {60, 20}};
  int sky_emptied = 0;
  for (std::uint64_t seed = 1; seed <= 24; ++seed) {
    const cv::Mat frame = natural_like(640, 480, 240, seed);
    for (const auto& [floor, sky_floor] : floors) {
      VisionParams p = level_params();
      p.min_contrast_levels = floor;
      p.sky_min_contrast_levels = sky_floor;
      expect_same(frame, p, std::nan(""),
                  "seed " + std::to_string(seed) + " floor " + std::to_string(floor) + " sky " + std::to_string(sky_floor));
      Binarizer b(p);
      const BinarizeDecision d = b.decide(gray_view_of(frame));
      if (sky_floor == 60 && d.fill == BinarizeDecision::Fill::kEmpty) ++sky_emptied;
    }
  }
  // The sky's floor took effect on some frames, not on none or all of them.
  EXPECT_GT(sky_emptied, 0);
  EXPECT_LT(sky_emptied, 24);
}

TEST(Horizon, EveryPolarityPairOnEitherBand) {
  const cv::Mat g = natural_like(320, 240, 120, 7);
  for (const Polarity sky : {Polarity::kBright, Polarity::kDark, Polarity::kMinority}) {
    for (const Polarity ground : {Polarity::kBright, Polarity::kDark, Polarity::kMinority}) {
      VisionParams p = level_params();
      p.sky_polarity = sky;
      p.ground_polarity = ground;
      expect_same(g, p, std::nan(""), "polarities " + std::to_string(static_cast<int>(sky)) + "/" +
                                          std::to_string(static_cast<int>(ground)));
    }
  }
}

TEST(Horizon, TheSplitRowFollowsTheCameraCentreRowAndIsClamped) {
  VisionParams p = level_params();
  const Binarizer centre(p);
  EXPECT_EQ(centre.split_row_px(480), 240);
  EXPECT_EQ(centre.split_row_px(481), 240);  // cy 240.5 is the centre of row 240: not above the horizon
  EXPECT_EQ(Binarizer(p, 100.2).split_row_px(480), 100);
  EXPECT_EQ(Binarizer(p, 100.6).split_row_px(480), 101);
  EXPECT_EQ(Binarizer(p, -50.0).split_row_px(480), 0);
  EXPECT_EQ(Binarizer(p, 900.0).split_row_px(480), 480);
  p.horizon = Horizon::kNone;
  EXPECT_EQ(Binarizer(p, 100.0).split_row_px(480), BinarizeDecision::kNoSplit);
  // A horizon off the top or the bottom leaves one band: the whole frame.
  const cv::Mat g = natural_like(160, 120, 60, 3);
  for (const double cy : {-10.0, 0.0, 0.4, 119.6, 120.0, 500.0, 37.0}) {
    expect_same(g, level_params(), cy, "cy " + std::to_string(cy));
  }
}

TEST(Horizon, AnObstacleAcrossTheHorizonIsOneObject) {
  cv::Mat g(200, 300, CV_8UC1, cv::Scalar(210));
  g.rowRange(100, 200).setTo(cv::Scalar(120));
  cv::rectangle(g, cv::Rect(140, 50, 20, 100), cv::Scalar(40), cv::FILLED);  // darker than both bands
  VisionParams p = level_params();
  p.ground_polarity = Polarity::kDark;
  Binarizer b(p);
  ComponentLabeller labeller(g.cols, g.rows);
  const ComponentSet s = labeller.process(gray_view_of(g), b.decide(gray_view_of(g)));
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_EQ(s.objects[0].area_px, 20 * 100);
  EXPECT_EQ(s.objects[0].top_px, 50);
  EXPECT_EQ(s.objects[0].height_px, 100);
}

TEST(Horizon, TheGroundRowByRowAgainstItsMedianAsOpenCvSortsIt) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    for (const Polarity ground : {Polarity::kBright, Polarity::kDark, Polarity::kMinority}) {
      for (const double k : {1.0, 2.0, 3.5}) {
        VisionParams p = level_params();
        p.ground_threshold = GroundThreshold::kRowMedian;
        p.ground_polarity = ground;
        p.row_median_k = k;
        p.row_median_floor_levels = seed % 2 == 0 ? 20 : 0;
        // Odd widths too: the median of an odd row is its middle element.
        const int width = seed % 3 == 0 ? 333 : 640;
        expect_same(natural_like(width, 480, 240, seed), p, std::nan(""),
                    "seed " + std::to_string(seed) + " k " + std::to_string(k) + " polarity " +
                        std::to_string(static_cast<int>(ground)));
      }
    }
  }
  // A row that is all one level has MAD 0: only the floor keeps it free.
  cv::Mat flat(40, 64, CV_8UC1, cv::Scalar(100));
  flat.at<std::uint8_t>(30, 10) = 125;
  flat.at<std::uint8_t>(31, 11) = 110;
  VisionParams p = level_params();
  p.ground_threshold = GroundThreshold::kRowMedian;
  p.row_median_floor_levels = 20;
  expect_same(flat, p, std::nan(""), "flat");
  EXPECT_EQ(cv::countNonZero(our_mask(flat, p, std::nan(""))), 1);  // 125 is out, 110 within the floor
}

// The row medians and the ground's median for the sky test are counted bit
// by bit in vectors, not read from a histogram: on every SIMD target, at
// widths around every vector length and past 255 vectors a row (where a
// lane's byte count is summed and restarted), rows searched four together
// and alone, each row's bounds must be
// those of its median and MAD found by sorting it (std::nth_element), and
// the sky test must split exactly at the band medians' difference.
TEST(Horizon, RowMediansAndTheGroundsMedianOnEverySimdTargetAreTheSortedOnes) {
  const std::vector<SimdTarget> targets = supported_simd_targets();
  ASSERT_FALSE(targets.empty());
  const std::vector<int> widths = {1, 2, 3, 7, 15, 16, 17, 31, 32, 33, 63, 64, 65, 127, 129, 640, 1001, 16320, 20000};
  // Ground rows: uniform, two levels, all 0, all 255, narrow, and skewed
  // towards 255 with a few 0s (a median at the top, a MAD of 0 or 255).
  const auto ground_row = [](cv::Mat row, int kind, cv::RNG& rng) {
    switch (kind) {
      case 0: rng.fill(row, cv::RNG::UNIFORM, 0, 256); break;
      case 1: for (int x = 0; x < row.cols; ++x) row.at<std::uint8_t>(0, x) = rng.uniform(0, 2) != 0 ? 255 : 0; break;
      case 2: row.setTo(cv::Scalar(0)); break;
      case 3: row.setTo(cv::Scalar(255)); break;
      case 4: rng.fill(row, cv::RNG::UNIFORM, 97, 104); break;
      default:
        for (int x = 0; x < row.cols; ++x) {
          row.at<std::uint8_t>(0, x) = static_cast<std::uint8_t>(rng.uniform(0, 8) == 0 ? 0 : 250 + rng.uniform(0, 6));
        }
    }
  };
  const auto lower_median = [](std::vector<std::uint8_t> v) {
    const std::size_t at = (v.size() + 1) / 2 - 1;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(at), v.end());
    return static_cast<int>(v[at]);
  };
  VisionParams p = level_params();
  p.ground_threshold = GroundThreshold::kRowMedian;
  p.row_median_k = 1.0;  // d = round(1.4826 MAD): each MAD its own bounds
  p.row_median_floor_levels = 0;
  std::size_t sky_tests = 0;
  for (const SimdTarget& t : targets) {
    pin_simd_target(t.bit);
    ASSERT_EQ(active_simd_target().bit, t.bit) << t.name;
    // Six ground rows are searched four together and two alone, three all
    // alone; the offset gives each kind of row to both.
    for (const auto& [band_rows, offset] : std::vector<std::pair<int, int>>{{6, 0}, {6, 3}, {3, 0}, {3, 3}}) {
      for (const int width : widths) {
        cv::RNG rng(static_cast<std::uint64_t>(width) * 31 + static_cast<std::uint64_t>(band_rows + offset));
        cv::Mat g(2 * band_rows, width, CV_8UC1);
        rng.fill(g.rowRange(0, band_rows), cv::RNG::UNIFORM, 150, 201);
        for (int y = band_rows; y < 2 * band_rows; ++y) ground_row(g.row(y), (y - band_rows + offset) % 6, rng);
        const std::string what = std::string(t.name) + " width " + std::to_string(width) + " ground rows " +
                                 std::to_string(band_rows) + " offset " + std::to_string(offset);
        p.sky_contrast_levels = 0;
        Binarizer b(p);
        RowBounds rows;
        const BinarizeDecision d = b.decide(gray_view_of(g), rows);
        ASSERT_EQ(d.split_row_px, band_rows) << what;
        ASSERT_EQ(d.ground.fill, BinarizeDecision::Fill::kRows) << what;
        for (int y = band_rows; y < 2 * band_rows; ++y) {
          std::vector<std::uint8_t> v(g.ptr(y), g.ptr(y) + width);
          const int median = lower_median(v);
          for (auto& e : v) e = static_cast<std::uint8_t>(std::abs(e - median));
          const int mad = lower_median(v);
          const int dist = static_cast<int>(std::lround(1.4826 * mad));
          EXPECT_EQ(rows.lo[static_cast<std::size_t>(y)], std::max(median - dist, 0)) << what << " row " << y;
          EXPECT_EQ(rows.hi[static_cast<std::size_t>(y)], std::min(median + dist, 255)) << what << " row " << y;
        }
        // The sky test at the medians' difference splits, one level more
        // does not; the first frame of a Binarizer makes the rows (and the
        // ground's median) before the test.
        const int contrast =
            band_median(g.rowRange(0, band_rows)) - band_median(g.rowRange(band_rows, 2 * band_rows));
        if (contrast <= 0) continue;  // a few pixels wide, the ground can be the brighter band
        ++sky_tests;
        for (const int levels : {contrast, contrast + 1}) {
          p.sky_contrast_levels = levels;
          Binarizer test(p);
          EXPECT_EQ(test.decide(gray_view_of(g), rows).split_row_px == band_rows, levels == contrast) << what;
        }
        // The same at the bands' bright ends, whose ground level is ranked
        // by the same search.
        VisionParams bright = p;
        bright.sky_bright_share = 0.15;
        const int bright_contrast =
            sky_test_contrast(g.rowRange(0, band_rows), g.rowRange(band_rows, 2 * band_rows), bright);
        for (const int levels : {bright_contrast, bright_contrast + 1}) {
          bright.sky_contrast_levels = levels;
          Binarizer test(bright);
          EXPECT_EQ(test.decide(gray_view_of(g), rows).split_row_px == band_rows, levels == bright_contrast)
              << what << " bright share";
        }
      }
    }
  }
  pin_simd_target(0);
  EXPECT_GE(sky_tests, targets.size() * 4 * (widths.size() - 6));  // the narrowest can miss it
}

// Objects continued across the horizon (vision.horizon_continuation_levels),
// written here from the description alone. A column is a seed downwards
// when OpenCV's mask has an object in each of its min(4, split) sky rows
// next to the horizon, upwards likewise with the ground rows; seeds in runs
// narrower than min_width are dropped; a seed goes on away from the horizon
// while |p - m| <= levels, m the mean (cv::mean) of those rows of the
// column. Seeds come from the mask before any continuation.
cv::Mat opencv_continued(const cv::Mat& gray, const cv::Mat& mask, int split, int levels, int min_width) {
  cv::Mat out = mask.clone();
  if (split <= 0 || split >= gray.rows) return out;
  const int sky_rows = std::min(4, split);
  const int ground_rows = std::min(4, gray.rows - split);
  const auto seeds = [&](cv::Range rows) {
    cv::Mat all;  // 255 where every row of the range is an object
    cv::reduce(mask.rowRange(rows), all, 0, cv::REDUCE_MIN);
    std::vector<bool> seed(static_cast<std::size_t>(gray.cols));
    for (int x = 0; x < gray.cols;) {
      int end = x;
      while (end < gray.cols && all.at<std::uint8_t>(0, end) != 0) ++end;
      for (int i = x; i < end; ++i) seed[static_cast<std::size_t>(i)] = end - x >= min_width;
      x = std::max(end, x + 1);
    }
    return seed;
  };
  const std::vector<bool> down = seeds(cv::Range(split - sky_rows, split));
  const std::vector<bool> up = seeds(cv::Range(split, split + ground_rows));
  for (int x = 0; x < gray.cols; ++x) {
    const cv::Mat column = gray.col(x);
    if (down[static_cast<std::size_t>(x)]) {
      const double m = cv::mean(column.rowRange(split - sky_rows, split))[0];
      for (int y = split; y < gray.rows && std::abs(gray.at<std::uint8_t>(y, x) - m) <= levels; ++y) {
        out.at<std::uint8_t>(y, x) = 255;
      }
    }
    if (up[static_cast<std::size_t>(x)]) {
      const double m = cv::mean(column.rowRange(split, split + ground_rows))[0];
      for (int y = split - 1; y >= 0 && std::abs(gray.at<std::uint8_t>(y, x) - m) <= levels; --y) {
        out.at<std::uint8_t>(y, x) = 255;
      }
    }
  }
  return out;
}

// Bars across the horizon at row 240 in every few columns, up to the
// frame's last (where the vector kernels end in a scalar tail): dark ones
// hanging into the ground from the sky, bright ones rising into the sky from
// the ground, each ending at its own row.
cv::Mat bars_across(int width, std::uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat g(480, width, CV_8UC1, cv::Scalar(220));
  cv::Mat ground(240, width, CV_8UC1);
  rng.fill(ground, cv::RNG::UNIFORM, 100, 141);
  ground.copyTo(g.rowRange(240, 480));
  for (int x = 0; x < width; x += 5) {
    const bool dark = (x / 5) % 2 == 0;
    const int top = rng.uniform(120, 236);
    const int bottom = rng.uniform(244, 420);
    const int bar = std::min(1 + (x / 5) % 4, width - x);  // 1 to 4 px: either side of a minimum width of 3
    cv::rectangle(g, cv::Rect(x, top, bar, bottom - top), cv::Scalar(dark ? 60 : 250), cv::FILLED);
  }
  return g;
}

TEST(Horizon, ObjectsContinueAcrossTheHorizonAsTheColumnsSayWithBothPaths) {
  int continued_px = 0;
  // Every SIMD target compiled in (333 px rows end in a scalar tail on each);
  // the best one on every frame, the others on three.
  const std::vector<SimdTarget> targets = supported_simd_targets();
  ASSERT_FALSE(targets.empty());
  for (const SimdTarget& target : targets) {
    pin_simd_target(target.bit);
    const std::uint64_t seeds = target.bit == targets.front().bit ? 8 : 3;
    for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
      for (const GroundThreshold ground : {GroundThreshold::kOtsu, GroundThreshold::kRowMedian}) {
        for (const auto& [levels, min_width] : std::vector<std::pair<int, int>>{{5, 1}, {12, 3}, {40, 16}}) {
          VisionParams p = level_params();
          p.ground_threshold = ground;
          p.horizon_continuation_levels = levels;
          p.horizon_continuation_min_width_px = min_width;
          // A horizon of 2 rows too: fewer reference rows than four.
          const int horizon = seed == 8 ? 2 : 240;
          const int width = seed % 3 == 0 ? 333 : (seed == 1 ? 45 : 640);
          const cv::Mat g = seed % 2 == 0 ? natural_like(width, 480, horizon, seed) : bars_across(width, seed);
          const double cy = horizon;  // split at row cy
          const std::string what = std::string(target.name) + " seed " + std::to_string(seed) + " levels " +
                                   std::to_string(levels) + " min width " + std::to_string(min_width) +
                                   (ground == GroundThreshold::kOtsu ? " otsu" : " rows");
          const cv::Mat before = opencv_mask(g, p, cy);
          const cv::Mat expected = opencv_continued(g, before, split_of(cy, g.rows), levels, min_width);
          continued_px += cv::countNonZero(expected != before);
          const cv::Mat got = our_mask(g, p, cy);
          ASSERT_EQ(cv::countNonZero(expected != got), 0) << what;
          Binarizer b(p, cy);
          const BinarizeDecision d = b.decide(gray_view_of(g));
          EXPECT_EQ(d.continuation_levels, levels) << what;
          ComponentLabeller labeller(g.cols, g.rows);
          testing::expect_set_same_as_opencv(expected, labeller.process(gray_view_of(g), d), what);
        }
      }
    }
  }
  pin_simd_target(0);
  EXPECT_GT(continued_px, 1000);  // the frames do continue objects across
  // One image (no daylight sky): nothing to continue across.
  VisionParams p = level_params();
  p.horizon_continuation_levels = 12;
  p.sky_contrast_levels = 255;
  const cv::Mat g = natural_like(640, 480, 240, 3);
  Binarizer b(p);
  const BinarizeDecision d = b.decide(gray_view_of(g));
  ASSERT_EQ(d.split_row_px, BinarizeDecision::kNoSplit);
  EXPECT_EQ(d.continuation_levels, 0);
}

// What the continuation is for: a grey pole against the sky whose foot
// matches the ground's grey to within the row rule's floor, and a bright box
// on the ground whose top matches the sky's grey to within its Otsu split.
// Each band's rule sees half of each; continued, each is one object from its
// top to its foot, and it stops where the background differs.
TEST(Horizon, APoleAndABoxAcrossTheHorizonAreSeenWholeWhenContinued) {
  cv::Mat g(480, 640, CV_8UC1, cv::Scalar(230));
  g.rowRange(240, 480).setTo(cv::Scalar(120));
  cv::rectangle(g, cv::Rect(100, 100, 20, 300), cv::Scalar(100), cv::FILLED);  // rows 100-399
  cv::rectangle(g, cv::Rect(400, 150, 60, 200), cv::Scalar(215), cv::FILLED);  // rows 150-349
  cv::Mat noise(g.size(), CV_16SC1);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, -2, 3);
  cv::Mat g16;
  g.convertTo(g16, CV_16SC1);
  cv::add(g16, noise, g16);
  g16.convertTo(g, CV_8UC1);
  VisionParams p = level_params();
  p.ground_threshold = GroundThreshold::kRowMedian;
  p.row_median_floor_levels = 25;
  p.min_object_area_px = 64;
  const auto objects = [&](int levels) {
    p.horizon_continuation_levels = levels;
    Binarizer b(p);
    ComponentLabeller labeller(640, 480);
    const ComponentSet set = labeller.process(gray_view_of(g), b.decide(gray_view_of(g)));
    std::vector<ObjectStats> big;
    for (const ObjectStats& o : set.objects) {
      if (o.area_px >= p.min_object_area_px) big.push_back(o);
    }
    std::sort(big.begin(), big.end(), [](const ObjectStats& l, const ObjectStats& r) { return l.left_px < r.left_px; });
    return big;
  };
  const std::vector<ObjectStats> apart = objects(0);
  ASSERT_EQ(apart.size(), 2U);
  EXPECT_EQ(apart[0].top_px, 100);
  EXPECT_EQ(apart[0].top_px + apart[0].height_px, 240);  // the pole's foot is lost in the ground
  EXPECT_EQ(apart[1].top_px, 240);                        // the box's top in the sky
  EXPECT_EQ(apart[1].top_px + apart[1].height_px, 350);
  const std::vector<ObjectStats> whole = objects(10);
  ASSERT_EQ(whole.size(), 2U);
  EXPECT_EQ(whole[0].top_px, 100);
  EXPECT_EQ(whole[0].top_px + whole[0].height_px, 400);
  EXPECT_EQ(whole[0].width_px, 20);
  EXPECT_EQ(whole[1].top_px, 150);
  EXPECT_EQ(whole[1].top_px + whole[1].height_px, 350);
  EXPECT_EQ(whole[1].width_px, 60);
}

TEST(Horizon, WithoutASkyBrighterThanTheGroundTheFrameIsOneImage) {
  VisionParams p = level_params();
  p.ground_threshold = GroundThreshold::kRowMedian;
  p.sky_contrast_levels = 30;
  p.min_contrast_levels = 20;
  // A natural-like view splits (its sky is well above its ground) ...
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const cv::Mat g = natural_like(640, 480, 240, seed);
    ASSERT_TRUE(opencv_splits(g, p, std::nan(""))) << seed;
    expect_same(g, p, std::nan(""), "natural " + std::to_string(seed));
    Binarizer b(p);
    EXPECT_EQ(b.decide(gray_view_of(g)).split_row_px, 240);
  }
  // ... a flat one (bright objects on a dark noisy background) is one image
  // with the frame's polarity, as without a horizon; so is a view whose top
  // is darker than its bottom.
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    cv::RNG rng(seed);
    cv::Mat g(480, 640, CV_8UC1);
    rng.fill(g, cv::RNG::UNIFORM, 33, 58);
    for (int k = 0; k < 3; ++k) {
      cv::rectangle(g, cv::Rect(rng.uniform(0, 500), rng.uniform(0, 300), rng.uniform(20, 140), rng.uniform(40, 180)),
                    cv::Scalar(205), cv::FILLED);
    }
    ASSERT_FALSE(opencv_splits(g, p, std::nan(""))) << seed;
    expect_same(g, p, std::nan(""), "flat " + std::to_string(seed));
    Binarizer b(p);
    EXPECT_EQ(b.decide(gray_view_of(g)).split_row_px, BinarizeDecision::kNoSplit);
    VisionParams none = p;
    none.horizon = Horizon::kNone;
    none.ground_threshold = GroundThreshold::kOtsu;
    EXPECT_EQ(cv::countNonZero(our_mask(g, p, std::nan("")) != our_mask(g, none, std::nan(""))), 0);
  }
  const cv::Mat upside_down = [] {
    cv::Mat f;
    cv::flip(natural_like(640, 480, 240, 9), f, 0);
    return f;
  }();
  expect_same(upside_down, p, std::nan(""), "upside down");
}

// The row medians are made before the sky test only when the frame before
// was split; one Binarizer over frames whose test flips back and forth must
// decide each as OpenCV does alone, and count in histogram() what its Otsu
// splits counted: the whole of a frame decided as one image, the sky band
// alone of a split one (its ground is thresholded row by row).
TEST(Horizon, RowMediansAreTheSameWhicheverFrameCameBefore) {
  VisionParams p = level_params();
  p.ground_threshold = GroundThreshold::kRowMedian;
  p.sky_contrast_levels = 30;
  p.sky_contrast_frames = 1;  // each frame's own test: OpenCV's reference has no history
  p.min_contrast_levels = 20;
  const auto flat_frame = [](std::uint64_t seed) {
    cv::RNG rng(seed);
    cv::Mat g(480, 640, CV_8UC1);
    rng.fill(g, cv::RNG::UNIFORM, 33, 58);
    cv::rectangle(g, cv::Rect(rng.uniform(0, 500), rng.uniform(0, 300), 90, 150), cv::Scalar(205), cv::FILLED);
    return g;
  };
  // With the bright ends too: a split frame's ground is ranked from the
  // rows' pass, an unsplit one's from its histogram.
  for (const double share : {0.0, 0.15}) {
    p.sky_bright_share = share;
    Binarizer b(p);
    core::ImageBuffer mask(640, 480);
    int split = 0;
    int unsplit = 0;
    for (std::uint64_t i = 0; i < 12; ++i) {
      // n n f n f f n n f n f f: every transition, both ways.
      const bool natural = (0b011010011010ULL >> (11 - i)) & 1U;
      const cv::Mat g = natural ? natural_like(640, 480, 240, 20 + i) : flat_frame(40 + i);
      const std::string what = "share " + std::to_string(share) + " frame " + std::to_string(i);
      ASSERT_EQ(opencv_splits(g, p, std::nan("")), natural) << what;
      b.process(gray_view_of(g), mask);
      const cv::Mat got(480, 640, CV_8UC1, mask.data());
      EXPECT_EQ(cv::countNonZero(got != opencv_mask(g, p, std::nan(""))), 0) << what;
      cv::Mat hist;
      const int channels[] = {0};
      const int bins[] = {256};
      const float range[] = {0.0F, 256.0F};
      const float* ranges[] = {range};
      const cv::Mat counted = natural ? g.rowRange(0, 240) : g;
      cv::calcHist(&counted, 1, channels, cv::Mat(), hist, 1, bins, ranges);
      for (int v = 0; v < 256; ++v) {
        ASSERT_EQ(static_cast<float>(b.histogram()[static_cast<std::size_t>(v)]), hist.at<float>(v))
            << what << " level " << v;
      }
      (natural ? split : unsplit) += 1;
    }
    EXPECT_EQ(split, 6);
    EXPECT_EQ(unsplit, 6);
  }
  p.sky_bright_share = 0.0;
}

TEST(Horizon, TheSkyTestAveragedOverFramesRidesOutADarkenedSky) {
  VisionParams p = level_params();
  p.sky_contrast_levels = 30;
  p.sky_contrast_frames = 30;
  // Daylight views, then views whose sky a near dark obstacle fills, then
  // daylight again.
  std::vector<cv::Mat> frames;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    cv::Mat g = natural_like(320, 240, 120, seed);
    if (seed > 10 && seed <= 14) g.rowRange(0, 120).setTo(cv::Scalar(50));
    frames.push_back(g);
  }
  Binarizer smoothed(p);
  VisionParams single = p;
  single.sky_contrast_frames = 1;
  Binarizer per_frame(single);
  double average = std::nan("");
  int smoothed_unsplit = 0;
  int per_frame_unsplit = 0;
  for (const cv::Mat& g : frames) {
    const double contrast = band_median(g.rowRange(0, 120)) - band_median(g.rowRange(120, 240));
    average = std::isnan(average) ? contrast : average + (contrast - average) / p.sky_contrast_frames;
    const bool expect_split = average >= p.sky_contrast_levels;
    const BinarizeDecision ds = smoothed.decide(gray_view_of(g));
    EXPECT_EQ(ds.split_row_px != BinarizeDecision::kNoSplit, expect_split);
    smoothed_unsplit += ds.split_row_px == BinarizeDecision::kNoSplit ? 1 : 0;
    per_frame_unsplit += per_frame.decide(gray_view_of(g)).split_row_px == BinarizeDecision::kNoSplit ? 1 : 0;
  }
  EXPECT_EQ(smoothed_unsplit, 0);   // the dark-sky frames stay split ...
  EXPECT_EQ(per_frame_unsplit, 4);  // ... which frame by frame they are not
  // A flat flight never splits, averaged or not.
  Binarizer flat(p);
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    cv::RNG rng(seed);
    cv::Mat g(240, 320, CV_8UC1);
    rng.fill(g, cv::RNG::UNIFORM, 33, 58);
    cv::rectangle(g, cv::Rect(40, 30, 60, 150), cv::Scalar(205), cv::FILLED);
    EXPECT_EQ(flat.decide(gray_view_of(g)).split_row_px, BinarizeDecision::kNoSplit);
  }
}

// A daylight view whose sky band a near dark obstacle mostly covers: the
// sky's median is the obstacle's, not its brightest share, which stays sky.
// A flat view with a bright obstacle standing on the ground, seen from
// about a third of its height (below the horizon 4/9 of what is above it),
// lifts both bands' bright ends and stays one image.
TEST(Horizon, TheSkyTestAtTheBrightEndsSeesASkyANearObstacleMostlyCovers) {
  VisionParams p = level_params();
  p.ground_threshold = GroundThreshold::kRowMedian;
  p.sky_contrast_levels = 30;
  p.min_contrast_levels = 20;
  VisionParams bright = p;
  bright.sky_bright_share = 0.15;
  int seen_only_at_the_bright_ends = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    cv::Mat g = natural_like(640, 480, 240, 60 + seed);
    cv::RNG rng(seed);
    const int width = rng.uniform(384, 480);  // 60-75% of the sky band
    cv::rectangle(g, cv::Rect(rng.uniform(0, 640 - width), 0, width, 300), cv::Scalar(rng.uniform(40, 90)),
                  cv::FILLED);
    const std::string what = "seed " + std::to_string(seed);
    ASSERT_FALSE(opencv_splits(g, p, std::nan(""))) << what;  // the medians see no sky
    // The ground's texture stays within 70-170 (blurred); natural_like's
    // bright box can fill its brightest 5% instead, and then the bright
    // ends see no sky either.
    if (band_bright_level(g.rowRange(240, 480), bright.sky_bright_share / 3.0) <= 170) {
      EXPECT_TRUE(opencv_splits(g, bright, std::nan(""))) << what;
      ++seen_only_at_the_bright_ends;
    }
    Binarizer medians(p);
    Binarizer ends(bright);
    EXPECT_EQ(medians.decide(gray_view_of(g)).split_row_px, BinarizeDecision::kNoSplit) << what;
    core::ImageBuffer mask(640, 480);
    ends.process(gray_view_of(g), mask);
    const cv::Mat got(480, 640, CV_8UC1, mask.data());
    EXPECT_EQ(cv::countNonZero(got != opencv_mask(g, bright, std::nan(""))), 0) << what;
  }
  EXPECT_GE(seen_only_at_the_bright_ends, 3);
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    cv::RNG rng(seed);
    cv::Mat g(480, 640, CV_8UC1);
    rng.fill(g, cv::RNG::UNIFORM, 33, 58);
    const int width = rng.uniform(128, 420);  // 15-49% of the sky band: its median is still the background's
    cv::rectangle(g, cv::Rect(rng.uniform(0, 640 - width + 1), 60, width, 260), cv::Scalar(205), cv::FILLED);
    ASSERT_FALSE(opencv_splits(g, bright, std::nan(""))) << seed;
    Binarizer ends(bright);
    EXPECT_EQ(ends.decide(gray_view_of(g)).split_row_px, BinarizeDecision::kNoSplit) << seed;
  }
}

TEST(Horizon, RowMedianNeedsAHorizon) {
  VisionParams p;
  p.ground_threshold = GroundThreshold::kRowMedian;
  EXPECT_THROW(p.validate(), core::ConfigError);
  p.horizon = Horizon::kLevel;
  EXPECT_NO_THROW(p.validate());
}

TEST(Horizon, PolarityChosenPerFrameIsTheSmallerClass) {
  // One frame with a dark object on a bright background, one the other way:
  // minority finds the object in both; a fixed polarity finds the background in one.
  cv::Mat bright_bg(120, 160, CV_8UC1, cv::Scalar(200));
  cv::rectangle(bright_bg, cv::Rect(10, 10, 30, 30), cv::Scalar(50), cv::FILLED);
  const cv::Mat dark_bg = 255 - bright_bg;
  VisionParams p;
  p.polarity = Polarity::kMinority;
  for (const cv::Mat* g : {static_cast<const cv::Mat*>(&bright_bg), &dark_bg}) {
    expect_same(*g, p, std::nan(""), "minority");
    EXPECT_EQ(cv::countNonZero(our_mask(*g, p, std::nan(""))), 30 * 30);
  }
  Binarizer b(p);
  EXPECT_TRUE(b.decide(gray_view_of(bright_bg)).dark);
  EXPECT_FALSE(b.decide(gray_view_of(dark_bg)).dark);
  // A uniform band has no minority: below the floor it is empty, never full.
  p.min_contrast_levels = 20;
  p.uniform_object_level = 0;
  const cv::Mat flat(50, 50, CV_8UC1, cv::Scalar(200));
  EXPECT_EQ(cv::countNonZero(our_mask(flat, p, std::nan(""))), 0);
  expect_same(flat, p, std::nan(""), "flat minority");
}


// --- A body-fixed camera: the horizon from the attitude ---

// Whether pixel (x, y) of a w x h frame shows the sky for a camera fixed to
// the body at this roll and pitch: its ray turned into the world by the
// rotation itself (Eigen), pointing up.
bool sky_pixel(int x, int y, int w, int h, const HorizonCamera& cam, const CameraAttitude& a) {
  const Eigen::Vector3d ray(1.0, -(x + 0.5 - w / 2.0) / cam.fx_px, -(y + 0.5 - h / 2.0) / cam.fy_px);
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(a.pitch_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(a.roll_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return (r * ray).z() > 0.0;
}

cv::Mat sky_mask(int w, int h, const HorizonCamera& cam, const CameraAttitude& a) {
  cv::Mat m(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) m.at<std::uint8_t>(y, x) = sky_pixel(x, y, w, h, cam, a) ? 255 : 0;
  }
  return m;
}

// A tilted camera's view: natural_like's sky where `sky` is set, its ground
// texture elsewhere, then obstacles of both polarities and noise.
cv::Mat natural_tilted(const cv::Mat& sky, std::uint64_t seed) {
  const int w = sky.cols;
  const int h = sky.rows;
  cv::RNG rng(seed);
  cv::Mat g(h, w, CV_8UC1);
  for (int y = 0; y < h; ++y) g.row(y).setTo(cv::Scalar(150 + 65.0 * y / (h - 1)));
  for (int c = 0; c < 4; ++c) {
    cv::ellipse(g, cv::Point(rng.uniform(0, w), rng.uniform(0, h)), cv::Size(rng.uniform(20, 90), rng.uniform(5, 15)),
                0, 0, 360, cv::Scalar(235), cv::FILLED);
  }
  cv::Mat ground(h, w, CV_8UC1);
  rng.fill(ground, cv::RNG::UNIFORM, 70, 170);
  cv::GaussianBlur(ground, ground, cv::Size(0, 0), 3.0);
  ground.copyTo(g, sky == 0);
  for (const int level : {rng.uniform(30, 80), rng.uniform(200, 250), rng.uniform(40, 70)}) {
    const int bw = rng.uniform(w / 20, w / 5);
    const int bh = rng.uniform(h / 10, h / 2);
    cv::rectangle(g, cv::Rect(rng.uniform(0, w - bw), rng.uniform(0, h - bh), bw, bh), cv::Scalar(level), cv::FILLED);
  }
  cv::Mat noise(g.size(), CV_16SC1);
  rng.fill(noise, cv::RNG::NORMAL, 0, 3);
  cv::Mat g16;
  g.convertTo(g16, CV_16SC1);
  cv::add(g16, noise, g16);
  g16.convertTo(g, CV_8UC1);
  return g;
}

// The pixels of gray under mask, in raster order, as one row.
cv::Mat gather(const cv::Mat& gray, const cv::Mat& mask) {
  std::vector<std::uint8_t> v;
  for (int y = 0; y < gray.rows; ++y) {
    for (int x = 0; x < gray.cols; ++x) {
      if (mask.at<std::uint8_t>(y, x) != 0) v.push_back(gray.at<std::uint8_t>(y, x));
    }
  }
  return cv::Mat(1, static_cast<int>(v.size()), CV_8UC1, v.data()).clone();
}

// gather()'s inverse: values back to the pixels under mask.
void scatter(const cv::Mat& values, const cv::Mat& mask, cv::Mat& out) {
  int i = 0;
  for (int y = 0; y < mask.rows; ++y) {
    for (int x = 0; x < mask.cols; ++x) {
      if (mask.at<std::uint8_t>(y, x) != 0) out.at<std::uint8_t>(y, x) = values.at<std::uint8_t>(0, i++);
    }
  }
}

// opencv_mask() with the bands on either side of the tilted horizon: each
// band's pixels gathered and split by OpenCV alone, and for the row medians
// the ground's lines parallel to the horizon each gathered: pixel (x, y) is
// on line y - round(s (x + 0.5 - W/2)), s the horizon's slope in the image,
// -(fy/fx) tan(roll), limited to +-1 (RowBounds).
cv::Mat opencv_tilted_mask(const cv::Mat& gray, const VisionParams& p, const HorizonCamera& cam,
                           const CameraAttitude& a) {
  const cv::Mat sky = sky_mask(gray.cols, gray.rows, cam, a);
  const cv::Mat ground = sky == 0;
  const int sky_n = cv::countNonZero(sky);
  const int ground_n = cv::countNonZero(ground);
  if (p.sky_contrast_levels > 0 &&
      (sky_n == 0 || ground_n == 0 ||
       sky_test_contrast(gather(gray, sky), gather(gray, ground), p) < p.sky_contrast_levels)) {
    return opencv_band(gray, p.polarity, p.min_contrast_levels, p.uniform_object_level);
  }
  cv::Mat mask(gray.size(), CV_8UC1, cv::Scalar(0));
  if (sky_n > 0) {
    const int sky_floor = p.sky_min_contrast_levels < 0 ? p.min_contrast_levels : p.sky_min_contrast_levels;
    scatter(opencv_band(gather(gray, sky), p.sky_polarity, sky_floor, p.uniform_object_level), sky, mask);
  }
  if (ground_n == 0) return mask;
  if (p.ground_threshold == GroundThreshold::kRowMedian) {
    const double slope = std::clamp(-(cam.fy_px / cam.fx_px) * std::tan(a.roll_rad), -1.0, 1.0);
    std::map<long, std::vector<cv::Point>> lines;
    for (int y = 0; y < gray.rows; ++y) {
      for (int x = 0; x < gray.cols; ++x) {
        if (ground.at<std::uint8_t>(y, x) == 0) continue;
        lines[y - std::lround(slope * (x + 0.5 - gray.cols / 2.0))].emplace_back(x, y);
      }
    }
    for (const auto& [key, pixels] : lines) {
      cv::Mat values(1, static_cast<int>(pixels.size()), CV_8UC1);
      for (std::size_t i = 0; i < pixels.size(); ++i) {
        values.at<std::uint8_t>(0, static_cast<int>(i)) = gray.at<std::uint8_t>(pixels[i]);
      }
      const cv::Mat object = opencv_rows(values, p);
      for (std::size_t i = 0; i < pixels.size(); ++i) {
        mask.at<std::uint8_t>(pixels[i]) = object.at<std::uint8_t>(0, static_cast<int>(i));
      }
    }
  } else {
    scatter(opencv_band(gather(gray, ground), p.ground_polarity, p.min_contrast_levels, p.uniform_object_level),
            ground, mask);
  }
  return mask;
}

void expect_tilted_same(const cv::Mat& gray, const VisionParams& p, const HorizonCamera& cam, const CameraAttitude& a,
                        const std::string& what) {
  const cv::Mat expected = opencv_tilted_mask(gray, p, cam, a);
  Binarizer b(p, cam);
  core::ImageBuffer mask(gray.cols, gray.rows);
  b.process(gray_view_of(gray), mask, &a);
  const cv::Mat got(gray.rows, gray.cols, CV_8UC1, mask.data());
  ASSERT_EQ(cv::countNonZero(expected != got), 0) << what;
  Binarizer fused(p, cam);
  RowBounds rows;
  const BinarizeDecision d = fused.decide(gray_view_of(gray), rows, &a);
  ComponentLabeller labeller(gray.cols, gray.rows);
  testing::expect_set_same_as_opencv(expected, labeller.process(gray_view_of(gray), d), what);
}

VisionParams attitude_params() {
  VisionParams p = level_params();
  p.horizon = Horizon::kAttitude;
  return p;
}

CameraAttitude degrees(double roll_deg, double pitch_deg) {
  return {roll_deg * std::numbers::pi / 180.0, pitch_deg * std::numbers::pi / 180.0};
}

TEST(Horizon, ATiltedHorizonSplitsAsOpenCvSplitsEachSideOfIt) {
  // Rolled both ways, pitched up and down; a vertical horizon (roll 90), one
  // above the frame (nose 45 down: all ground), upside down (the sky at the
  // bottom), and a pitch alone (a row, split as a level camera's).
  const std::vector<CameraAttitude> attitudes = {
      degrees(5, 0),   degrees(-12, 4), degrees(25, -10), degrees(-40, 15), degrees(70, 0), degrees(90, 5),
      degrees(0, 12),  degrees(3, -25), degrees(0, 45),   degrees(-60, -30), degrees(180, 0), degrees(150, 10)};
  std::vector<VisionParams> variants(4, attitude_params());
  variants[1].ground_threshold = GroundThreshold::kRowMedian;
  variants[2].min_contrast_levels = 30;
  variants[2].sky_min_contrast_levels = 50;
  variants[2].ground_polarity = Polarity::kDark;
  variants[3].ground_threshold = GroundThreshold::kRowMedian;
  variants[3].sky_contrast_levels = 30;
  variants[3].min_contrast_levels = 20;
  variants.push_back(variants[3]);
  variants[4].sky_bright_share = 0.15;
  const HorizonCamera cam{.fx_px = 500.0, .fy_px = 489.8};
  int tilted = 0;
  int split_rows = 0;
  for (std::size_t i = 0; i < attitudes.size(); ++i) {
    const CameraAttitude& a = attitudes[i];
    const cv::Mat sky = sky_mask(320, 240, cam, a);
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const cv::Mat g = natural_tilted(sky, 100 * i + seed);
      for (std::size_t v = 0; v < variants.size(); ++v) {
        expect_tilted_same(g, variants[v], cam, a,
                           "attitude " + std::to_string(i) + " seed " + std::to_string(seed) + " variant " +
                               std::to_string(v));
        if (HasFatalFailure()) return;
        Binarizer b(variants[v], cam);
        RowBounds rows;
        const BinarizeDecision d = b.decide(gray_view_of(g), rows, &a);
        tilted += d.tilted() ? 1 : 0;
        split_rows += d.split_row_px >= 0 && d.split_row_px != BinarizeDecision::kNoSplit ? 1 : 0;
      }
    }
  }
  // The rolled attitudes went the tilted way, the pitch alone a row's.
  EXPECT_GE(tilted, 60);
  EXPECT_GE(split_rows, 2);
  // The same at full size with the camera model's defaults, row medians on.
  const HorizonCamera full{.fx_px = 1000.0, .fy_px = 979.59};
  for (const CameraAttitude& a : {degrees(8, 6), degrees(-17, -3)}) {
    expect_tilted_same(natural_tilted(sky_mask(640, 480, full, a), 7), variants[3], full, a, "640x480");
  }
}

TEST(Horizon, AttitudeWithoutRollOrPitchOrWithoutAnyIsTheLevelSplit) {
  VisionParams level = level_params();
  level.ground_threshold = GroundThreshold::kRowMedian;
  VisionParams attitude = level;
  attitude.horizon = Horizon::kAttitude;
  const HorizonCamera cam{.fx_px = 1000.0, .fy_px = 979.59};
  const CameraAttitude zero{};
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const cv::Mat g = natural_like(640, 480, 240, seed);
    Binarizer a(level, cam);
    Binarizer b(attitude, cam);
    Binarizer c(attitude, cam);
    RowBounds ra, rb, rc;
    const BinarizeDecision da = a.decide(gray_view_of(g), ra, nullptr);
    const BinarizeDecision db = b.decide(gray_view_of(g), rb, &zero);
    const BinarizeDecision dc = c.decide(gray_view_of(g), rc, nullptr);
    for (const BinarizeDecision* d : {&db, &dc}) {
      EXPECT_EQ(d->split_row_px, 240);
      EXPECT_EQ(d->threshold, da.threshold);
      EXPECT_EQ(d->ground.fill, da.ground.fill);
    }
    EXPECT_TRUE(rb.lo == ra.lo && rb.hi == ra.hi && rc.lo == ra.lo && rc.hi == ra.hi);
  }
  // Focal lengths unknown: the horizon stays at cy whatever the attitude.
  Binarizer unknown(attitude, HorizonCamera{});
  RowBounds rows;
  const CameraAttitude tilted = degrees(20, 10);
  EXPECT_EQ(unknown.decide(gray_view_of(natural_like(640, 480, 240, 1)), rows, &tilted).split_row_px, 240);
  // A pitch alone moves the row by fy tan(pitch): 10 degrees nose down is
  // 172.7 px up.
  Binarizer pitched(attitude, cam);
  const CameraAttitude nose_down = degrees(0, 10);
  EXPECT_EQ(pitched.decide(gray_view_of(natural_like(640, 480, 67, 1)), rows, &nose_down).split_row_px, 67);
}

TEST(Horizon, SkySpanIsExactlyThePixelsTheLinePutsInTheSky) {
  const HorizonCamera cam{.fx_px = 1000.0, .fy_px = 979.59};
  const Binarizer b(attitude_params(), cam);
  cv::RNG rng(3);
  for (int i = 0; i < 200; ++i) {
    // Every roll, including nearly flat and nearly vertical lines.
    const CameraAttitude a{rng.uniform(-std::numbers::pi, std::numbers::pi) * (i % 4 == 0 ? 1e-4 : 1.0),
                           rng.uniform(-0.6, 0.6)};
    const int w = rng.uniform(1, 700);
    const int h = rng.uniform(1, 500);
    const HorizonLine line = b.horizon_line(w, h, a);
    for (int y = 0; y < h; ++y) {
      const HorizonLine::Span s = line.sky_span(y, w);
      ASSERT_TRUE(s.begin == 0 || s.end == w || s.begin == s.end) << i << " row " << y;
      for (int x = 0; x < w; ++x) {
        ASSERT_EQ(line.sky(x, y), x >= s.begin && x < s.end) << i << " pixel " << x << "," << y;
      }
    }
  }
}

TEST(Horizon, AnObstacleAcrossATiltedHorizonIsOneObject) {
  // Sky 210 above a 20-degree horizon, ground 120 below it; a dark bar
  // crossing it, and a one-pixel line along a row across it (whose two
  // pieces must join into one run: no other row joins them).
  const HorizonCamera cam{.fx_px = 500.0, .fy_px = 489.8};
  const CameraAttitude a = degrees(20, 0);
  const cv::Mat sky = sky_mask(320, 240, cam, a);
  cv::Mat g(240, 320, CV_8UC1, cv::Scalar(120));
  g.setTo(cv::Scalar(210), sky);
  cv::rectangle(g, cv::Rect(250, 60, 20, 120), cv::Scalar(40), cv::FILLED);
  g.row(130).colRange(20, 230).setTo(cv::Scalar(40));
  const HorizonLine::Span row_sky = Binarizer(attitude_params(), cam).horizon_line(320, 240, a).sky_span(130, 320);
  ASSERT_GT(row_sky.end, 20);  // the horizon crosses the line
  ASSERT_LT(row_sky.end, 230);
  VisionParams p = attitude_params();
  p.ground_polarity = Polarity::kDark;
  expect_tilted_same(g, p, cam, a, "bar and line");
  Binarizer b(p, cam);
  RowBounds rows;
  const BinarizeDecision d = b.decide(gray_view_of(g), rows, &a);
  ASSERT_TRUE(d.tilted());
  ComponentLabeller labeller(g.cols, g.rows);
  const ComponentSet s = labeller.process(gray_view_of(g), d);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].area_px, 20 * 120);  // the bar, first in raster order
  EXPECT_EQ(s.objects[1].area_px, 210);
  int line_runs = 0;
  for (const vision::Run& r : s.runs) line_runs += r.y == 130 && r.x_begin < 240 ? 1 : 0;
  EXPECT_EQ(line_runs, 1);
}

}  // namespace
}  // namespace tgboa::vision
