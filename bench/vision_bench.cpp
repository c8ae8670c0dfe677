// Vision chain benchmarks: every stage kernel and the whole chain at three
// frame sizes, beside the stock OpenCV chain a user would write
// (cvtColor -> bench::StockChain: threshold OTSU -> connectedComponentsWithStats
// -> per-region countNonZero, the same chain `tgboa bench` runs), on the same
// seeded frames in the same binary. Each benchmark of ours checks its result against
// OpenCV before timing and reports heap allocations per iteration.

#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>
#include <cstring>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "support/synthetic_frames.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/prefilter.hpp"
#include "tgboa/vision/simd_targets.hpp"
#include "tgboa/world/world_camera.hpp"
#include "tgboa/world/world_generator.hpp"

namespace {

using namespace tgboa;

constexpr int kFrames = 8;  // cycled, so timings are not one frame's cache state
constexpr int kObjects = 6;

struct FrameSet {
  std::vector<cv::Mat> gray;
  std::vector<cv::Mat> bgr;
};

const FrameSet& frames(int width, int height) {
  static std::map<std::pair<int, int>, FrameSet> cache;
  auto& set = cache[{width, height}];
  if (set.gray.empty()) {
    for (int i = 0; i < kFrames; ++i) {
      set.gray.push_back(testing::random_object_frame(width, height, kObjects, 1000u + static_cast<unsigned>(i)));
      cv::Mat bgr;
      cv::cvtColor(set.gray.back(), bgr, cv::COLOR_GRAY2BGR);
      set.bgr.push_back(bgr);
    }
  }
  return set;
}

void set_size_args(benchmark::internal::Benchmark* b) {
  b->Args({320, 240})->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMicrosecond);
}

void report(benchmark::State& state, const bench::AllocCounter& allocs) {
  state.counters["allocs_per_frame"] = allocs.per_iteration(state.iterations());
  state.SetItemsProcessed(state.iterations());
}

// Verifies our chain against the stock chain on every frame of the set.
bool chain_matches_opencv(const FrameSet& set, plan::FrameAnalyzer& analyzer, std::string& why) {
  for (const cv::Mat& g : set.gray) {
    const auto& a = analyzer.analyze(vision::gray_view_of(g));
    bench::StockChain chain;
    const int t = chain.run(g, analyzer.grid());
    const int n = chain.objects();
    const std::vector<int>& counts = chain.counts();
    if (t != a.threshold) {
      why = "Otsu threshold differs from OpenCV";
      return false;
    }
    if (n != static_cast<int>(a.components.objects.size())) {
      why = "component count differs from OpenCV";
      return false;
    }
    for (std::size_t i = 0; i < counts.size(); ++i) {
      if (counts[i] != a.occupancy.overlap_px[i]) {
        why = "region overlap differs from OpenCV";
        return false;
      }
    }
  }
  return true;
}

// The stock chain's Otsu masks of the set.
std::vector<cv::Mat> otsu_masks(const FrameSet& set) {
  bench::StockChain chain;
  std::vector<cv::Mat> masks;
  for (const auto& g : set.gray) {
    chain.threshold(g);
    masks.push_back(chain.mask().clone());
  }
  return masks;
}

void BM_Otsu(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  vision::Binarizer binarizer;
  core::ImageBuffer mask(set.gray[0].cols, set.gray[0].rows);
  bench::StockChain chain;
  for (const auto& g : set.gray) {
    if (binarizer.process(vision::gray_view_of(g), mask) != chain.threshold(g)) {
      state.SkipWithError("Otsu threshold differs from OpenCV");
      return;
    }
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(binarizer.process(vision::gray_view_of(set.gray[i++ % kFrames]), mask));
    benchmark::ClobberMemory();
  }
  report(state, allocs);
}
BENCHMARK(BM_Otsu)->Apply(set_size_args);

// The frame's 256-level histogram alone, the chain's largest part: one
// increment of a counter in L1 per pixel, so bound by the core's load and
// store ports, not by memory. Beside it, cv::calcHist on one thread (the same
// counts, checked) and one read of the frame (the memory floor of any pass).
// cv::calcHist of an 8-bit frame: 256 bins of one level each, as float counts.
void opencv_histogram(const cv::Mat& gray, cv::Mat& hist) {
  const int channels[] = {0};
  const int bins[] = {256};
  const float range[] = {0.0F, 256.0F};
  const float* ranges[] = {range};
  cv::calcHist(&gray, 1, channels, cv::Mat(), hist, 1, bins, ranges);
}

void BM_Histogram(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (const auto& g : set.gray) {
    vision::Histogram ours{};
    vision::compute_histogram(vision::gray_view_of(g), ours);
    cv::Mat theirs;
    opencv_histogram(g, theirs);
    for (int v = 0; v < 256; ++v) {
      if (static_cast<float>(ours[static_cast<std::size_t>(v)]) != theirs.at<float>(v)) {
        state.SkipWithError("histogram differs from cv::calcHist");
        return;
      }
    }
  }
  vision::Histogram h{};
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    vision::compute_histogram(vision::gray_view_of(set.gray[i++ % kFrames]), h);
    benchmark::DoNotOptimize(h.data());
    benchmark::ClobberMemory();
  }
  report(state, allocs);
}
BENCHMARK(BM_Histogram)->Apply(set_size_args);

// cv::calcHist on one OpenCV thread (tgboa's histogram is one thread).
void BM_OpenCvCalcHistOneThread(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const int before = cv::getNumThreads();
  cv::setNumThreads(1);
  cv::Mat hist;
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    opencv_histogram(set.gray[i++ % kFrames], hist);
    benchmark::DoNotOptimize(hist.data);
  }
  report(state, allocs);
  cv::setNumThreads(before);
}
BENCHMARK(BM_OpenCvCalcHistOneThread)->Apply(set_size_args);

// One read of the frame, 8 bytes at a time, summed: what any pass over it costs at least.
void BM_ReadFrame(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    const cv::Mat& g = set.gray[i++ % kFrames];
    std::uint64_t sum = 0;
    for (int y = 0; y < g.rows; ++y) {
      const std::uint8_t* p = g.ptr<std::uint8_t>(y);
      int x = 0;
      for (; x + 8 <= g.cols; x += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + x, 8);
        sum += w;
      }
      for (; x < g.cols; ++x) sum += p[x];
    }
    benchmark::DoNotOptimize(sum);
  }
  report(state, allocs);
}
BENCHMARK(BM_ReadFrame)->Apply(set_size_args);

// vision.prefilter: box3 beside cv::blur doing the same (3x3, replicated
// edges), checked byte for byte before timing.
void BM_Box3(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  core::ImageBuffer out(set.gray[0].cols, set.gray[0].rows);
  for (const auto& g : set.gray) {
    vision::box3_filter(vision::gray_view_of(g), out);
    cv::Mat expected;
    cv::blur(g, expected, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    const cv::Mat got(out.height_px(), out.width_px(), CV_8UC1, out.data());
    if (cv::norm(got, expected, cv::NORM_INF) != 0.0) {
      state.SkipWithError("box3 differs from cv::blur");
      return;
    }
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    vision::box3_filter(vision::gray_view_of(set.gray[i++ % kFrames]), out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  report(state, allocs);
}
BENCHMARK(BM_Box3)->Apply(set_size_args);

void BM_OpenCvBlur3(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat out(set.gray[0].size(), CV_8UC1);
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    cv::blur(set.gray[i++ % kFrames], out, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    benchmark::DoNotOptimize(out.data);
    benchmark::ClobberMemory();
  }
  report(state, allocs);
}
BENCHMARK(BM_OpenCvBlur3)->Apply(set_size_args);

void BM_Label(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<cv::Mat> masks = otsu_masks(set);
  vision::ComponentLabeller labeller(masks[0].cols, masks[0].rows);
  bench::StockChain chain;
  for (const auto& m : masks) {
    if (static_cast<int>(labeller.process(vision::gray_view_of(m)).objects.size()) != chain.label(m)) {
      state.SkipWithError("component count differs from OpenCV");
      return;
    }
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(labeller.process(vision::gray_view_of(masks[i++ % kFrames])).objects.data());
  }
  report(state, allocs);
}
BENCHMARK(BM_Label)->Apply(set_size_args);

void BM_Correlate(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  plan::FrameAnalyzer analyzer(vision::VisionParams{}, plan::CameraParams{}, plan::PlanParams{});
  std::string why;
  if (!chain_matches_opencv(set, analyzer, why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  std::vector<std::vector<vision::Run>> runs;
  std::vector<std::vector<std::int32_t>> offsets;
  std::vector<std::vector<vision::ObjectStats>> objects;
  for (const auto& g : set.gray) {
    const auto& a = analyzer.analyze(vision::gray_view_of(g));
    runs.emplace_back(a.components.runs.begin(), a.components.runs.end());
    offsets.emplace_back(a.components.row_offsets.begin(), a.components.row_offsets.end());
    objects.emplace_back(a.components.objects.begin(), a.components.objects.end());
  }
  vision::RegionCorrelator correlator(vision::VisionParams{});
  correlator.reserve(set.gray[0].cols, set.gray[0].rows);
  vision::Occupancy occ;
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    const std::size_t k = i++ % kFrames;
    const vision::ComponentSet cs{runs[k], offsets[k], objects[k], set.gray[0].cols, set.gray[0].rows};
    correlator.process(cs, analyzer.grid(), occ);
    benchmark::DoNotOptimize(occ.free_count);
  }
  report(state, allocs);
}
BENCHMARK(BM_Correlate)->Apply(set_size_args);

// Binary masks for the safety-margin benchmarks: the seeded object frames
// (Otsu, as the chain binarizes them) or 1-px vertical stripes, the worst case
// for runs (W / 2 per row) that fuzzing found stalling the margin dilation.
std::vector<cv::Mat> margin_masks(int width, int height, bool stripes) {
  std::vector<cv::Mat> masks;
  if (stripes) {
    cv::Mat m = cv::Mat::zeros(height, width, CV_8UC1);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; x += 2) m.at<std::uint8_t>(y, x) = 255;
    }
    masks.push_back(m);
    return masks;
  }
  return otsu_masks(frames(width, height));
}

// Per-region pixel counts of the mask dilated by a (2m+1)^2 square (OpenCV).
std::vector<std::int64_t> dilated_region_counts(const cv::Mat& mask, int margin_px, const vision::RegionGrid& grid) {
  cv::Mat dilated;
  const int k = 2 * margin_px + 1;
  cv::dilate(mask, dilated, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)), cv::Point(-1, -1), 1,
             cv::BORDER_CONSTANT, cv::Scalar(0));
  bench::StockChain chain;
  chain.count(dilated, grid);
  return {chain.counts().begin(), chain.counts().end()};
}

// The correlator with a safety margin: args width, height, margin_px,
// stripes (0: the seeded object frames, 1: 1-px vertical stripes).
void BM_CorrelateMargin(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const int height = static_cast<int>(state.range(1));
  const auto masks = margin_masks(width, height, state.range(3) != 0);
  vision::VisionParams params;
  params.safety_margin_px = static_cast<int>(state.range(2));
  const vision::RegionGrid grid(width, height, params.grid_rows, params.grid_cols);
  vision::ComponentLabeller labeller(width, height);
  vision::RegionCorrelator correlator(params);
  correlator.reserve(width, height);
  std::vector<std::vector<vision::Run>> runs;
  std::vector<std::vector<std::int32_t>> offsets;
  std::vector<std::vector<vision::ObjectStats>> objects;
  vision::Occupancy occ;
  for (const auto& m : masks) {
    const vision::ComponentSet cs = labeller.process(vision::gray_view_of(m));
    runs.emplace_back(cs.runs.begin(), cs.runs.end());
    offsets.emplace_back(cs.row_offsets.begin(), cs.row_offsets.end());
    objects.emplace_back(cs.objects.begin(), cs.objects.end());
    correlator.process(cs, grid, occ);
    const auto expected = dilated_region_counts(m, params.safety_margin_px, grid);
    for (std::size_t i = 0; i < expected.size(); ++i) {
      if (occ.overlap_px[i] != expected[i]) {
        state.SkipWithError("dilated region overlap differs from OpenCV's dilate");
        return;
      }
    }
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    const std::size_t k = i++ % masks.size();
    const vision::ComponentSet cs{runs[k], offsets[k], objects[k], width, height};
    correlator.process(cs, grid, occ);
    benchmark::DoNotOptimize(occ.free_count);
  }
  const bool allocated = allocs.count() != 0;
  report(state, allocs);
  if (allocated) state.SkipWithError("the correlator allocated in steady state");
}
BENCHMARK(BM_CorrelateMargin)
    ->ArgNames({"w", "h", "margin", "stripes"})
    ->Args({640, 480, 4, 0})
    ->Args({640, 480, 16, 0})
    ->Args({1280, 720, 16, 0})
    ->Args({640, 480, 64, 0})
    ->Args({640, 480, 16, 1})
    ->Args({640, 480, 64, 1})
    ->Args({640, 480, 256, 1})
    ->Args({2031, 113, 256, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_Plan(benchmark::State& state) {
  const vision::RegionGrid grid(640, 480, 4, 4);
  plan::TrajectoryPlanner planner(plan::PlanParams{}, plan::CameraParams{}, grid);
  vision::Occupancy occ;
  occ.region_count = grid.region_count();
  for (int i = 0; i < occ.region_count; ++i) occ.free[static_cast<std::size_t>(i)] = (i % 3) != 0;
  if (planner.plan(occ, Eigen::Vector3d::Zero(), 0, -1).kind != plan::PlanKind::kGo) {
    state.SkipWithError("planner did not find the free regions");
    return;
  }
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planner.plan(occ, Eigen::Vector3d::Zero(), 0, 4));
  }
  report(state, allocs);
}
BENCHMARK(BM_Plan)->Unit(benchmark::kMicrosecond);

// Our whole chain on the gray (Y-plane) frame.
void BM_Chain(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  plan::FrameAnalyzer analyzer(vision::VisionParams{}, plan::CameraParams{}, plan::PlanParams{});
  std::string why;
  if (!chain_matches_opencv(set, analyzer, why)) {
    state.SkipWithError(why.c_str());
    return;
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyzer.analyze(vision::gray_view_of(set.gray[i++ % kFrames])).plan.selected_index);
  }
  report(state, allocs);
}
BENCHMARK(BM_Chain)->Apply(set_size_args);

// The chain with the natural profile's vision (pipelines/natural.yaml: the
// 3 x 3 mean, the horizon split, each ground row against its median) on
// natural frames of seeded worlds, rendered by the world camera from a third
// of the way to the goal. Before timing, the sky band's threshold is checked
// against OpenCV's Otsu split of the same rows of cv::blur's frame; the row
// medians and the labels have their independent references in
// tests/vision/horizon_test.cpp and prefilter_test.cpp.
// kFrames natural 640x480 frames of the profile's seeded worlds 5000..,
// from a third of the way to the goal, looking at it, the body (and a
// body-fixed camera) at this roll and pitch.
std::vector<cv::Mat> natural_frames(const app::Profile& p, const vision::CameraAttitude& attitude) {
  std::vector<cv::Mat> gray(kFrames);
  for (int i = 0; i < kFrames; ++i) {
    const auto seed = 5000u + static_cast<std::uint32_t>(i);
    const world::World w = world::generate_world(p.world, seed);
    world::WorldCamera camera(p.camera, 640, 480, p.render, seed);
    const Eigen::Vector3d along = w.goal_m - w.start_m;
    world::CameraPose pose;
    pose.p_world_m = w.start_m + along / 3.0;
    pose.euler_rad = {attitude.roll_rad, attitude.pitch_rad, std::atan2(along.y(), along.x())};
    camera.render(w, pose, 0, gray[static_cast<std::size_t>(i)]);
  }
  return gray;
}

void BM_ChainNatural(benchmark::State& state) {
  const app::Profile p = app::load_demo_profile(TGBOA_SOURCE_DIR "/pipelines/natural.yaml");
  const std::vector<cv::Mat> gray = natural_frames(p, vision::CameraAttitude{});
  plan::FrameAnalyzer analyzer(p.vision, p.camera, p.plan);
  for (const cv::Mat& g : gray) {
    const auto& a = analyzer.analyze(vision::gray_view_of(g));
    if (a.decision.split_row_px == vision::BinarizeDecision::kNoSplit) continue;
    cv::Mat blurred;
    cv::Mat mask;
    cv::blur(g, blurred, cv::Size(3, 3), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    const double t = cv::threshold(blurred.rowRange(0, a.decision.split_row_px), mask, 0, 255,
                                   cv::THRESH_BINARY | cv::THRESH_OTSU);
    if (static_cast<int>(t) != a.threshold) {
      state.SkipWithError("sky band threshold differs from OpenCV's Otsu split of the blurred sky rows");
      return;
    }
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(analyzer.analyze(vision::gray_view_of(gray[i++ % kFrames])).plan.selected_index);
  }
  report(state, allocs);
}
BENCHMARK(BM_ChainNatural)->Unit(benchmark::kMicrosecond);

// The same for a body-fixed camera (render.camera_mount: body, vision.horizon:
// attitude) rolled 12 degrees and pitched 6 down: each row split at the
// tilted horizon, the ground's medians along lines parallel to it, each
// ground pixel labelled against its own line's bounds (one scalar compare).
// The tilted split and the line medians have their OpenCV reference in
// tests/vision/horizon_test.cpp; here every frame must go the tilted way.
void BM_ChainNaturalBodyCamera(benchmark::State& state) {
  app::Profile p = app::load_demo_profile(TGBOA_SOURCE_DIR "/pipelines/natural.yaml");
  p.render.camera_mount = world::CameraMount::kBody;
  p.vision.horizon = vision::Horizon::kAttitude;
  const vision::CameraAttitude attitude{12.0 * std::numbers::pi / 180.0, 6.0 * std::numbers::pi / 180.0};
  const std::vector<cv::Mat> gray = natural_frames(p, attitude);
  plan::FrameAnalyzer analyzer(p.vision, p.camera, p.plan);
  int tilted = 0;
  for (const cv::Mat& g : gray) tilted += analyzer.analyze(vision::gray_view_of(g), 0, -1, &attitude).decision.tilted();
  if (tilted == 0) {
    state.SkipWithError("no frame was split along the tilted horizon");
    return;
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        analyzer.analyze(vision::gray_view_of(gray[i++ % kFrames]), 0, -1, &attitude).plan.selected_index);
  }
  report(state, allocs);
  state.counters["tilted_frames"] = tilted;
}
BENCHMARK(BM_ChainNaturalBodyCamera)->Unit(benchmark::kMicrosecond);

// The chain as it was before the label stage thresholded the frame itself:
// Binarizer::process writes the mask, the labeller reads it back. Beside
// BM_Chain (the fused path the pipeline and analyze run), what the fusion buys.
void BM_ChainMaskPath(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const int w = set.gray[0].cols;
  const int h = set.gray[0].rows;
  const vision::RegionGrid grid(w, h, vision::VisionParams{}.grid_rows, vision::VisionParams{}.grid_cols);
  vision::Binarizer binarizer;
  vision::ComponentLabeller labeller(w, h);
  vision::RegionCorrelator correlator(vision::VisionParams{});
  correlator.reserve(w, h);
  core::ImageBuffer mask(w, h);
  vision::Occupancy occupancy;
  bench::StockChain chain;
  for (const auto& g : set.gray) {
    const int t = binarizer.process(vision::gray_view_of(g), mask);
    correlator.process(labeller.process(mask.view()), grid, occupancy);
    bool same = t == chain.run(g, grid);
    for (std::size_t r = 0; r < chain.counts().size(); ++r) same = same && chain.counts()[r] == occupancy.overlap_px[r];
    if (!same) {
      state.SkipWithError("mask path differs from OpenCV");
      return;
    }
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    binarizer.process(vision::gray_view_of(set.gray[i++ % kFrames]), mask);
    correlator.process(labeller.process(mask.view()), grid, occupancy);
    benchmark::DoNotOptimize(occupancy.overlap_px.data());
  }
  report(state, allocs);
}
BENCHMARK(BM_ChainMaskPath)->Apply(set_size_args);

// BM_Chain at 640x480 on each SIMD target this CPU supports (Highway's
// dynamic dispatch pinned to one), SCALAR being the same source with no
// vectors: what SIMD buys, in one binary, on the same frames.
void BM_ChainOnTarget(benchmark::State& state, std::int64_t target) {
  vision::pin_simd_target(target);
  BM_Chain(state);
  vision::pin_simd_target(0);
}
const bool kTargetsRegistered = [] {
  for (const vision::SimdTarget& t : vision::supported_simd_targets()) {
    benchmark::RegisterBenchmark((std::string("BM_ChainOnTarget/") + t.name).c_str(), BM_ChainOnTarget, t.bit)
        ->Args({640, 480})
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

// The stock chain as a user would write it from a decoded BGR frame.
void stock_chain(const cv::Mat* bgr, const cv::Mat& gray_in, const vision::RegionGrid& grid, cv::Mat& gray,
                 bench::StockChain& chain) {
  if (bgr != nullptr) {
    cv::cvtColor(*bgr, gray, cv::COLOR_BGR2GRAY);
  } else {
    gray = gray_in;
  }
  chain.run(gray, grid);
}

void run_stock(benchmark::State& state, bool from_bgr) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const vision::RegionGrid grid(set.gray[0].cols, set.gray[0].rows, 4, 4);
  cv::Mat gray;
  bench::StockChain chain;
  stock_chain(&set.bgr[0], set.gray[0], grid, gray, chain);
  if (cv::countNonZero(gray != set.gray[0]) != 0) {
    state.SkipWithError("cvtColor did not reproduce the gray frame");
    return;
  }
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    const std::size_t k = i++ % kFrames;
    stock_chain(from_bgr ? &set.bgr[k] : nullptr, set.gray[k], grid, gray, chain);
    benchmark::DoNotOptimize(chain.counts().data());
  }
  report(state, allocs);
}
void BM_StockChainFromBgr(benchmark::State& state) { run_stock(state, true); }
void BM_StockChainFromGray(benchmark::State& state) { run_stock(state, false); }
BENCHMARK(BM_StockChainFromBgr)->Apply(set_size_args);
BENCHMARK(BM_StockChainFromGray)->Apply(set_size_args);

// The two above run OpenCV as a user gets it, on all cores (cvtColor and
// connectedComponentsWithStats use its parallel_for_). Our chain is one
// thread: this is the stock chain held to one thread as well, in the same
// run, so both ratios (one core, all cores) come from one binary.
void BM_StockChainFromGrayOneThread(benchmark::State& state) {
  const int before = cv::getNumThreads();
  cv::setNumThreads(1);
  run_stock(state, false);
  cv::setNumThreads(before);
}
BENCHMARK(BM_StockChainFromGrayOneThread)->Apply(set_size_args);

// OpenCV's kernels alone, for the stage-by-stage comparison.
void BM_OpenCvConnectedComponentsWithStats(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const std::vector<cv::Mat> masks = otsu_masks(set);
  bench::StockChain chain;
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(chain.label(masks[i++ % kFrames]));
  }
  report(state, allocs);
}
BENCHMARK(BM_OpenCvConnectedComponentsWithStats)->Apply(set_size_args);

void BM_OpenCvThresholdOtsu(benchmark::State& state) {
  const auto& set = frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  bench::StockChain chain;
  std::size_t i = 0;
  const bench::AllocCounter allocs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(chain.threshold(set.gray[i++ % kFrames]));
  }
  report(state, allocs);
}
BENCHMARK(BM_OpenCvThresholdOtsu)->Apply(set_size_args);

// The two kernels again on one OpenCV thread: which stage of the stock chain
// grows when OpenCV is held to one thread (BM_StockChainFromGrayOneThread).
void on_one_opencv_thread(benchmark::State& state, void (*kernel)(benchmark::State&)) {
  const int before = cv::getNumThreads();
  cv::setNumThreads(1);
  kernel(state);
  cv::setNumThreads(before);
}
void BM_OpenCvConnectedComponentsWithStatsOneThread(benchmark::State& state) {
  on_one_opencv_thread(state, BM_OpenCvConnectedComponentsWithStats);
}
void BM_OpenCvThresholdOtsuOneThread(benchmark::State& state) { on_one_opencv_thread(state, BM_OpenCvThresholdOtsu); }
BENCHMARK(BM_OpenCvConnectedComponentsWithStatsOneThread)->Apply(set_size_args);
BENCHMARK(BM_OpenCvThresholdOtsuOneThread)->Apply(set_size_args);

}  // namespace

BENCHMARK_MAIN();
