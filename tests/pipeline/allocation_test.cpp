// Zero heap allocations per frame in steady state, proven with a counting
// global operator new: a source counts every allocation made by any thread
// of the process while it delivers frames 200..800 of a live 90 fps run
// (all stages, the controller at 1 kHz and the telemetry writer included).

#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "support/pipeline_config.hpp"
#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/pipeline/memory_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/vision/horizon_continuation.hpp"
#include "tgboa/vision/otsu.hpp"

namespace tgboa::pipeline {
namespace {

class CountingSource final : public FrameSource {
 public:
  // with_attitude: each frame comes with a camera attitude that rolls and
  // pitches from frame to frame, as a body-fixed camera's.
  CountingSource(std::vector<cv::Mat> frames, std::uint64_t warmup, std::uint64_t measured, bool live,
                 bool with_attitude = false)
      : inner_(std::move(frames), warmup + measured + 90, 90.0, live),
        warmup_(warmup),
        measured_(measured),
        with_attitude_(with_attitude) {}

  SourceEnd run(FrameSink& sink) override {
    struct Tap final : FrameSink {
      CountingSource* self;
      FrameSink* next;
      std::uint64_t n = 0;
      bool on_frame(const SourceFrame& f) noexcept override {
        if (n == self->warmup_) self->start_ = bench::allocation_count();
        if (n == self->warmup_ + self->measured_) self->end_ = bench::allocation_count();
        const auto k = static_cast<double>(n++);
        if (!self->with_attitude_) return next->on_frame(f);
        SourceFrame g = f;
        g.has_camera_attitude = true;
        g.camera_roll_rad = 0.35 * std::sin(0.05 * k);
        g.camera_pitch_rad = 0.12 * std::cos(0.07 * k);
        return next->on_frame(g);
      }
    } tap;
    tap.self = this;
    tap.next = &sink;
    return inner_.run(tap);
  }
  void stop() noexcept override { inner_.stop(); }
  [[nodiscard]] bool live() const noexcept override { return inner_.live(); }
  [[nodiscard]] SourceStats stats() const noexcept override { return inner_.stats(); }
  [[nodiscard]] std::string describe() const override { return "counting " + inner_.describe(); }

  [[nodiscard]] std::uint64_t allocations() const noexcept { return end_ - start_; }

 private:
  MemoryFrameSource inner_;
  std::uint64_t warmup_, measured_;
  bool with_attitude_;
  std::uint64_t start_ = 0, end_ = 0;
};

std::vector<cv::Mat> frames() {
  const vision::RegionGrid grid(640, 480, 4, 4);
  return {testing::frame_with_objects_in(grid, {1, 9, 10, 11, 12, 13}, 1),
          testing::frame_with_objects_in(grid, {2, 9, 10, 11, 12, 13}, 2),
          testing::frame_with_objects_in(grid, {1, 8}, 3), testing::random_object_frame(640, 480, 9, 4)};
}

// Daylight views for the natural profile's vision (the frames above are
// flat, and its sky test would take each as one image): a sky brighter than
// a textured ground, a dark pole and a bright box across the horizon, so
// that every frame is split, its ground thresholded row by row and its
// objects continued across the horizon.
std::vector<cv::Mat> daylight_frames() {
  std::vector<cv::Mat> out;
  for (int k = 0; k < 4; ++k) {
    cv::RNG rng(static_cast<std::uint64_t>(40 + k));
    cv::Mat g(480, 640, CV_8UC1, cv::Scalar(215));
    cv::Mat ground(240, 640, CV_8UC1);
    rng.fill(ground, cv::RNG::UNIFORM, 80, 131);
    ground.copyTo(g.rowRange(240, 480));
    cv::rectangle(g, cv::Rect(60 + 90 * k, 120, 24, 260), cv::Scalar(100), cv::FILLED);
    cv::rectangle(g, cv::Rect(420 - 40 * k, 180, 80, 150), cv::Scalar(205), cv::FILLED);
    out.push_back(g);
  }
  return out;
}

#if defined(__SANITIZE_THREAD__)
constexpr bool kUnderTsan = true;
#else
constexpr bool kUnderTsan = false;
#endif

enum class Vision { kPaper, kNatural, kNaturalBodyCamera };

void expect_no_allocations(bool live, Vision vision = Vision::kPaper) {
  const bool natural_vision = vision != Vision::kPaper;
  const std::string dir = testing::make_temp_dir("alloc");
  PipelineConfig c = testing::pipeline_test_config(dir, /*lock_step=*/!live);
  if (natural_vision) {
    // Every per-frame buffer the natural profile's vision adds: the
    // prefiltered frame, the ground's row bounds, the averaged sky test (at
    // the bands' bright ends too), the continuation across the horizon.
    c.vision.prefilter = vision::Prefilter::kBox3;
    c.vision.horizon = vision::Horizon::kLevel;
    c.vision.ground_threshold = vision::GroundThreshold::kRowMedian;
    c.vision.sky_contrast_levels = 30;
    c.vision.sky_contrast_frames = 90;
    c.vision.sky_bright_share = 0.15;
    c.vision.min_object_area_px = 64;
    c.vision.horizon_continuation_levels = 10;
  }
  // A body-fixed camera's horizon: tilted, its ground along lines parallel to it.
  if (vision == Vision::kNaturalBodyCamera) c.vision.horizon = vision::Horizon::kAttitude;
  if (vision == Vision::kNatural) {
    // The frames do take that path: split, and continued across the horizon.
    vision::Binarizer binarizer(c.vision);
    for (const cv::Mat& f : daylight_frames()) {
      const vision::BinarizeDecision d = binarizer.decide(vision::gray_view_of(f));
      ASSERT_EQ(d.split_row_px, 240);
      vision::HorizonContinuation across;
      vision::continue_across_horizon(vision::gray_view_of(f), d, across);
      ASSERT_TRUE(across.any());
    }
  }
  CountingSource source(natural_vision ? daylight_frames() : frames(), 200, 600, live,
                        vision == Vision::kNaturalBodyCamera);
  const RunResult r = run_pipeline(c, source);
  std::filesystem::remove_all(dir);
  // Live, a frame that finds no free slot is dropped by design; under TSan
  // beside other tests the stages are slow enough that about half can be
  // (docs/testing.md). The allocation window counts what the source
  // emitted, so it still covers 600 frames; enough of them must have gone
  // through.
  ASSERT_GE(r.frames_planned, live && kUnderTsan ? 200u : 790u);
  EXPECT_EQ(source.allocations(), 0u) << "heap allocations while 600 frames went through the "
                                      << (live ? "live" : "lock-step") << " pipeline";
}

TEST(PipelineAllocations, NoneInSteadyStateLive) { expect_no_allocations(true); }
TEST(PipelineAllocations, NoneInSteadyStateLockStep) { expect_no_allocations(false); }
TEST(PipelineAllocations, NoneInSteadyStateWithTheNaturalProfilesVision) {
  expect_no_allocations(false, Vision::kNatural);
}
TEST(PipelineAllocations, NoneInSteadyStateWithABodyFixedCamerasHorizon) {
  expect_no_allocations(false, Vision::kNaturalBodyCamera);
}

// Positive control: the same counting window sees an allocation made on a
// pipeline thread. Buffers are reserved for 320x240 and a 640x480 frame
// comes every 251 frames (first inside the window at frame 250): the ingest
// thread grows the slot it lands in (FrameSlot::reserve), so the window must
// count at least one allocation, or the zero above would prove nothing.
std::vector<cv::Mat> frames_outgrowing_the_reserve() {
  const cv::Mat small = testing::random_object_frame(320, 240, 4, 7);
  std::vector<cv::Mat> out(250, small);  // headers sharing one image
  out.push_back(testing::random_object_frame(640, 480, 4, 8));
  return out;
}

TEST(PipelineAllocations, CountsAFrameThatOutgrowsTheReservedBuffers) {
  PipelineConfig c;
  c.pipeline.realtime_priority = 0;
  c.pipeline.lock_memory = false;
  c.pipeline.max_width_px = 320;
  c.pipeline.max_height_px = 240;
  c.telemetry.progress = false;
  c.lock_step = true;
  CountingSource source(frames_outgrowing_the_reserve(), 200, 600, /*live=*/false);
  const RunResult r = run_pipeline(c, source);
  ASSERT_FALSE(r.error) << r.error->stage << ": " << r.error->what;
  ASSERT_GE(r.resized_buffers, 1u);
  EXPECT_GT(source.allocations(), 0u) << "a slot grew inside the window but the counter saw no allocation";
}

}  // namespace
}  // namespace tgboa::pipeline
