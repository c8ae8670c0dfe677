// The fused path (Binarizer::decide + ComponentLabeller::process(gray, decision,
// polarity)) against the mask path and OpenCV, edge cases of the SIMD run
// extraction (widths around the vector lengths, strides, runs at both row
// ends, T = 0 / 255, kEmpty / kFull), and every Highway target compiled in
// against the others on this machine.

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "support/synthetic_frames.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/core/image_buffer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/simd_targets.hpp"
#include "vision/opencv_components.hpp"

namespace tgboa::vision {
namespace {

BinarizeDecision decision_of(int threshold, BinarizeDecision::Fill fill) {
  BinarizeDecision d;
  d.threshold = threshold;
  d.fill = fill;
  return d;
}

// A ComponentSet's contents, copied out of the labeller's buffers.
struct Labelled {
  std::vector<Run> runs;
  std::vector<std::int32_t> row_offsets;
  std::vector<ObjectStats> objects;
  int width_px = 0;
  int height_px = 0;
};

Labelled copy(const ComponentSet& s) {
  return Labelled{{s.runs.begin(), s.runs.end()},
                  {s.row_offsets.begin(), s.row_offsets.end()},
                  {s.objects.begin(), s.objects.end()},
                  s.width_px,
                  s.height_px};
}

// Bit-identical: every run, offset and statistic, doubles compared exactly.
void expect_identical(const Labelled& a, const Labelled& b, const std::string& what) {
  ASSERT_EQ(a.width_px, b.width_px) << what;
  ASSERT_EQ(a.height_px, b.height_px) << what;
  ASSERT_EQ(a.row_offsets, b.row_offsets) << what;
  ASSERT_EQ(a.runs.size(), b.runs.size()) << what;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    const Run& r = a.runs[i];
    const Run& s = b.runs[i];
    ASSERT_TRUE(r.y == s.y && r.x_begin == s.x_begin && r.x_end == s.x_end && r.label == s.label)
        << what << " run " << i << ": y " << r.y << " [" << r.x_begin << ", " << r.x_end << ") label " << r.label
        << " vs y " << s.y << " [" << s.x_begin << ", " << s.x_end << ") label " << s.label;
  }
  ASSERT_EQ(a.objects.size(), b.objects.size()) << what;
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const ObjectStats& o = a.objects[i];
    const ObjectStats& p = b.objects[i];
    ASSERT_TRUE(o.area_px == p.area_px && o.left_px == p.left_px && o.top_px == p.top_px &&
                o.width_px == p.width_px && o.height_px == p.height_px && o.centroid_u_px == p.centroid_u_px &&
                o.centroid_v_px == p.centroid_v_px)
        << what << " object " << i;
  }
}

// The mask Binarizer::process writes, as a cv::Mat (continuous copy).
cv::Mat binarizer_mask(Binarizer& b, const cv::Mat& gray) {
  core::ImageBuffer mask(gray.cols, gray.rows);
  b.process(gray_view_of(gray), mask);
  return cv::Mat(gray.rows, gray.cols, CV_8UC1, mask.data()).clone();
}

// The fused path on gray equals labelling Binarizer::process()'s mask, and
// OpenCV's labelling of that mask.
void expect_fused_matches(const cv::Mat& gray, const Binarizer& params, const std::string& what,
                          bool against_opencv = true) {
  Binarizer for_mask = params;
  Binarizer for_fused = params;
  const cv::Mat mask = binarizer_mask(for_mask, gray);
  ComponentLabeller mask_labeller(gray.cols, gray.rows);
  const Labelled expected = copy(mask_labeller.process(gray_view_of(mask)));
  const BinarizeDecision d = for_fused.decide(gray_view_of(gray));
  EXPECT_EQ(for_fused.last_low_contrast(), for_mask.last_low_contrast()) << what;
  ComponentLabeller fused_labeller(gray.cols, gray.rows);
  const ComponentSet fused = fused_labeller.process(gray_view_of(gray), d, params.polarity());
  expect_identical(copy(fused), expected, what);
  if (against_opencv) testing::expect_set_same_as_opencv(mask, fused, what);
}

const char* name_of(Polarity p) { return p == Polarity::kBright ? " bright" : " dark"; }

TEST(FusedLabel, MatchesMaskPathAndOpenCvOnSeededObjectFrames) {
  for (const Polarity pol : {Polarity::kBright, Polarity::kDark}) {
    // components_test's frames.
    for (std::uint32_t seed = 1; seed <= 40; ++seed) {
      const cv::Mat f = tgboa::testing::random_object_frame(640, 480, 1 + static_cast<int>(seed % 12), seed);
      expect_fused_matches(f, Binarizer(pol), "objects seed " + std::to_string(seed) + name_of(pol));
    }
    // otsu_test's frames (odd sizes).
    for (std::uint32_t seed = 1; seed <= 60; ++seed) {
      const cv::Mat f = tgboa::testing::random_object_frame(320 + static_cast<int>(seed % 7) * 13,
                                                            240 + static_cast<int>(seed % 5) * 7,
                                                            1 + static_cast<int>(seed % 9), seed);
      expect_fused_matches(f, Binarizer(pol), "otsu seed " + std::to_string(seed) + name_of(pol));
    }
  }
}

TEST(FusedLabel, MatchesMaskPathOnArbitraryHistogramsAndNoise) {
  // otsu_test's random-histogram images, both polarities.
  const std::vector<cv::Mat> frames = tgboa::testing::random_histogram_frames(200, 1234);
  for (std::size_t n = 0; n < frames.size(); ++n) {
    const Polarity pol = n % 2 ? Polarity::kDark : Polarity::kBright;
    expect_fused_matches(frames[n], Binarizer(pol), "case " + std::to_string(n) + name_of(pol));
  }
  // components_test's binary noise (every grey level: uniform noise too).
  for (std::uint32_t seed = 1; seed <= 30; ++seed) {
    const cv::Mat noise = tgboa::testing::random_noise_frame(1 + static_cast<int>(seed * 37 % 130),
                                                             1 + static_cast<int>(seed * 11 % 90), seed);
    expect_fused_matches(noise, Binarizer(seed % 2 ? Polarity::kDark : Polarity::kBright),
                         "noise seed " + std::to_string(seed));
  }
}

TEST(FusedLabel, HonoursStrideOfARoi) {
  const cv::Mat big = tgboa::testing::random_object_frame(640, 480, 5, 77);
  for (const cv::Rect r : {cv::Rect(13, 7, 301, 203), cv::Rect(1, 0, 65, 40), cv::Rect(0, 3, 7, 9)}) {
    const cv::Mat roi = big(r);
    ASSERT_FALSE(roi.isContinuous());
    for (const Polarity pol : {Polarity::kBright, Polarity::kDark}) {
      expect_fused_matches(roi, Binarizer(pol), "roi " + std::to_string(r.width) + name_of(pol));
    }
  }
}

// Widths around every vector length (16, 32, 64 lanes) and the 64-px words
// of the bit scan, with runs of every length starting and ending anywhere,
// including both row ends.
TEST(FusedLabel, EdgeWidthsStridesAndRowEnds) {
  for (const int w : {1, 2, 7, 8, 15, 16, 17, 31, 32, 33, 63, 64, 65, 127, 128, 129, 641, 1023, 1024, 1025, 2049}) {
    for (const int pad : {0, 13, 64}) {
      const int h = 9;
      std::mt19937 rng(static_cast<std::uint32_t>(w * 131 + pad));
      cv::Mat storage(h, w + pad, CV_8UC1, cv::Scalar(7));
      cv::Mat gray = storage(cv::Rect(0, 0, w, h));
      for (int y = 0; y < h; ++y) {
        auto* row = gray.ptr<std::uint8_t>(y);
        // Row kinds: noise, all object, all background, objects at both ends
        // only, long runs of random length.
        for (int x = 0; x < w; ++x) {
          switch (y % 5) {
            case 0: row[x] = static_cast<std::uint8_t>(rng() % 256); break;
            case 1: row[x] = 200; break;
            case 2: row[x] = 10; break;
            case 3: row[x] = (x == 0 || x == w - 1 || (x >= 60 && x < 70)) ? 220 : 20; break;
            default: row[x] = ((x / (1 + static_cast<int>(rng() % 3) * 40 + 1)) % 2) ? 230 : 30; break;
          }
        }
      }
      // Padding bytes beyond the width are object-bright: they must never be read as pixels.
      if (pad > 0) storage(cv::Rect(w, 0, pad, h)).setTo(cv::Scalar(255));
      for (const Polarity pol : {Polarity::kBright, Polarity::kDark}) {
        const std::string what = "w " + std::to_string(w) + " pad " + std::to_string(pad) + name_of(pol);
        expect_fused_matches(gray, Binarizer(pol), what);
        // Fixed thresholds, T = 0 and T = 255 included, against a mask made by OpenCV.
        for (const int t : {0, 1, 127, 200, 254, 255}) {
          cv::Mat mask;
          cv::threshold(gray, mask, t, 255, pol == Polarity::kBright ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV);
          ComponentLabeller ref(w, h);
          const Labelled expected = copy(ref.process(gray_view_of(mask)));
          ComponentLabeller fused(w, h);
          const ComponentSet got = fused.process(gray_view_of(gray), decision_of(t, BinarizeDecision::Fill::kThreshold), pol);
          expect_identical(copy(got), expected, what + " T " + std::to_string(t));
          tgboa::testing::expect_set_same_as_opencv(mask, got, what + " T " + std::to_string(t));
        }
      }
    }
  }
}

TEST(FusedLabel, EmptyAndFullDecisionsEqualTheirMasks) {
  for (const int w : {1, 17, 64, 65, 640}) {
    const int h = 1 + w % 7;
    cv::Mat gray(h, w, CV_8UC1, cv::Scalar(100));
    ComponentLabeller empty_ref(w, h);
    ComponentLabeller full_ref(w, h);
    const Labelled empty = copy(empty_ref.process(gray_view_of(cv::Mat(h, w, CV_8UC1, cv::Scalar(0)))));
    const Labelled full = copy(full_ref.process(gray_view_of(cv::Mat(h, w, CV_8UC1, cv::Scalar(255)))));
    ASSERT_TRUE(empty.runs.empty());
    ASSERT_EQ(full.objects.size(), 1u);
    ComponentLabeller labeller(w, h);
    for (const Polarity pol : {Polarity::kBright, Polarity::kDark}) {
      // The threshold does not matter for kEmpty / kFull.
      for (const int t : {0, 255}) {
        expect_identical(copy(labeller.process(gray_view_of(gray), decision_of(t, BinarizeDecision::Fill::kEmpty), pol)),
                         empty, "empty w " + std::to_string(w));
        expect_identical(copy(labeller.process(gray_view_of(gray), decision_of(t, BinarizeDecision::Fill::kFull), pol)),
                         full, "full w " + std::to_string(w));
      }
    }
  }
}

TEST(FusedLabel, ContrastFloorDecisionsMatchTheMasks) {
  const RegionGrid grid(320, 240, 4, 4);
  const cv::Mat dark_empty = tgboa::testing::frame_with_objects_in(grid, {}, 9);
  const cv::Mat bright_full = dark_empty + cv::Scalar(150);
  const cv::Mat busy = tgboa::testing::frame_with_objects_in(grid, {1, 5}, 9);
  for (const Polarity pol : {Polarity::kBright, Polarity::kDark}) {
    const Binarizer floor(pol, 40, 128);
    for (const cv::Mat* f : {&dark_empty, &bright_full, &busy}) {
      expect_fused_matches(*f, floor, std::string("contrast floor") + name_of(pol));
    }
  }
  Binarizer floor(Polarity::kBright, 40, 128);
  EXPECT_EQ(floor.decide(gray_view_of(dark_empty)).fill, BinarizeDecision::Fill::kEmpty);
  EXPECT_TRUE(floor.last_low_contrast());
  EXPECT_EQ(floor.decide(gray_view_of(bright_full)).fill, BinarizeDecision::Fill::kFull);
  const BinarizeDecision d = floor.decide(gray_view_of(busy));
  EXPECT_EQ(d.fill, BinarizeDecision::Fill::kThreshold);
  EXPECT_FALSE(floor.last_low_contrast());
  EXPECT_EQ(d.threshold, bench::StockChain().threshold(busy));
}

TEST(FusedLabel, GrowsPastASmallRunCapacityAsTheMaskPathDoes) {
  const cv::Mat noise = tgboa::testing::random_noise_frame(160, 120, 11);
  ComponentLabeller mask_labeller(640, 480, 64);
  ComponentLabeller fused_labeller(640, 480, 64);
  Binarizer b;
  const cv::Mat mask = binarizer_mask(b, noise);
  const BinarizeDecision d = b.decide(gray_view_of(noise));
  expect_identical(copy(fused_labeller.process(gray_view_of(noise), d, Polarity::kBright)),
                   copy(mask_labeller.process(gray_view_of(mask))), "noise");
  EXPECT_GT(fused_labeller.growths(), 0u);
  EXPECT_EQ(fused_labeller.growths(), mask_labeller.growths());
  const auto grown = fused_labeller.growths();
  (void)fused_labeller.process(gray_view_of(noise), d, Polarity::kBright);
  EXPECT_EQ(fused_labeller.growths(), grown);
}

TEST(FusedLabel, DoesNotAllocateInSteadyState) {
  const cv::Mat f = tgboa::testing::random_object_frame(640, 480, 6, 1000);
  Binarizer b;
  ComponentLabeller labeller(640, 480);
  core::ImageBuffer mask(640, 480);
  (void)labeller.process(gray_view_of(f), b.decide(gray_view_of(f)), Polarity::kBright);
  const bench::AllocCounter allocs;
  for (int i = 0; i < 10; ++i) {
    const BinarizeDecision d = b.decide(gray_view_of(f));
    (void)labeller.process(gray_view_of(f), d, Polarity::kBright);
    (void)b.process(gray_view_of(f), mask);
    (void)labeller.process(mask.view());
  }
  EXPECT_EQ(allocs.count(), 0u);
}

// Frames for the per-target check: the bench's frames, odd widths, strides
// and uniform noise (many short runs).
std::vector<cv::Mat> target_check_frames() {
  std::vector<cv::Mat> frames;
  for (std::uint32_t seed = 1000; seed < 1008; ++seed) frames.push_back(tgboa::testing::random_object_frame(640, 480, 6, seed));
  for (const int w : {1, 7, 15, 17, 63, 64, 65, 641}) frames.push_back(tgboa::testing::random_noise_frame(w, 11, static_cast<std::uint32_t>(w)));
  const cv::Mat big = tgboa::testing::random_object_frame(1280, 720, 9, 5);
  frames.push_back(big(cv::Rect(3, 5, 1001, 301)));
  frames.push_back(tgboa::testing::random_noise_frame(320, 240, 3));
  return frames;
}

struct TargetResult {
  Histogram histogram{};
  int threshold = 0;
  std::vector<std::uint8_t> mask;
  Labelled from_mask;
  Labelled fused;
};

std::vector<TargetResult> run_all(const std::vector<cv::Mat>& frames, Polarity pol) {
  std::vector<TargetResult> out;
  for (const cv::Mat& f : frames) {
    TargetResult r;
    compute_histogram(gray_view_of(f), r.histogram);
    Binarizer b(pol);
    core::ImageBuffer mask(f.cols, f.rows);
    r.threshold = b.process(gray_view_of(f), mask);
    r.mask.assign(mask.data(), mask.data() + f.total());
    ComponentLabeller labeller(f.cols, f.rows);
    r.from_mask = copy(labeller.process(mask.view()));
    r.fused = copy(labeller.process(gray_view_of(f), b.decide(gray_view_of(f)), pol));
    out.push_back(std::move(r));
  }
  return out;
}

TEST(FusedLabel, EveryCompiledSimdTargetGivesTheSameResults) {
  const std::vector<SimdTarget> targets = supported_simd_targets();
  ASSERT_FALSE(targets.empty());
  std::string names;
  for (const SimdTarget& t : targets) names += std::string(" ") + t.name;
  std::cout << "SIMD targets compiled in and supported here:" << names << "; active: " << active_simd_target().name
            << "\n";
  // A vector target wherever the CPU has one (x86-64 always has SSE2, Arm64
  // NEON). The scalar fallback is compiled in only where the baseline has no
  // vectors: x86 builds it (SSSE3 is above x86-64's baseline), Arm64 does not.
  bool vectors = false;
  for (const SimdTarget& t : targets) vectors = vectors || (std::string(t.name) != "SCALAR" && std::string(t.name) != "EMU128");
  EXPECT_TRUE(vectors) << names;
  EXPECT_EQ(active_simd_target().bit, targets.front().bit);
  const std::vector<cv::Mat> frames = target_check_frames();
  for (const Polarity pol : {Polarity::kBright, Polarity::kDark}) {
    std::vector<TargetResult> reference;
    for (const SimdTarget& t : targets) {
      pin_simd_target(t.bit);
      ASSERT_EQ(active_simd_target().bit, t.bit) << t.name << " was not the one dispatched to";
      std::vector<TargetResult> got = run_all(frames, pol);
      if (reference.empty()) {
        reference = std::move(got);
        continue;
      }
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const std::string what = std::string(t.name) + " vs " + targets.front().name + " frame " + std::to_string(i) + name_of(pol);
        EXPECT_EQ(got[i].histogram, reference[i].histogram) << what;
        EXPECT_EQ(got[i].threshold, reference[i].threshold) << what;
        EXPECT_EQ(got[i].mask, reference[i].mask) << what;
        expect_identical(got[i].from_mask, reference[i].from_mask, what + " mask path");
        expect_identical(got[i].fused, reference[i].fused, what + " fused");
      }
    }
    pin_simd_target(0);
  }
  EXPECT_EQ(active_simd_target().bit, targets.front().bit);
}

}  // namespace
}  // namespace tgboa::vision
