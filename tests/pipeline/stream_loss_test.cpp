// Stream loss on the live pipeline: a camera that goes silent
// mid-flight. No frame for stale_timeout_ms -> the controller holds and the
// state is `stale`; for failsafe_timeout_ms -> the failsafe (hold: resume
// when frames return; land: descend to z = 0 and stay there). Reported in
// the summary counters and as event lines in the JSONL.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::pipeline {
namespace {

// A live camera at 90 fps that sends `before` frames, is silent for gap_s,
// then sends `after` more (the PTS jumps over the gap, as a real stream's does).
class SilentCamera final : public FrameSource {
 public:
  SilentCamera(int before, double gap_s, int after) : before_(before), gap_s_(gap_s), after_(after) {
    const vision::RegionGrid grid(640, 480, 4, 4);
    frame_ = testing::frame_with_objects_in(grid, {}, 7);  // nothing in view: fly R1
  }
  SourceEnd run(FrameSink& sink) override {
    const auto period = std::chrono::nanoseconds(1'000'000'000 / 90);
    auto next = std::chrono::steady_clock::now();
    std::int64_t pts_ns = 0;
    for (int i = 0; i < before_ + after_ && !stop_.load(); ++i) {
      if (i == before_) {
        next += std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(gap_s_));
        pts_ns += static_cast<std::int64_t>(gap_s_ * 1e9);
      }
      std::this_thread::sleep_until(next);
      next += period;
      SourceFrame f;
      f.y = vision::gray_view_of(frame_);
      f.pts_ns = pts_ns;
      f.arrival_ns = core::monotonic_ns();
      pts_ns += period.count();
      if (!sink.on_frame(f)) break;
    }
    return {true, true, {}};
  }
  void stop() noexcept override { stop_.store(true); }
  [[nodiscard]] bool live() const noexcept override { return true; }
  [[nodiscard]] SourceStats stats() const noexcept override { return {}; }
  [[nodiscard]] std::string describe() const override { return "silent camera"; }

 private:
  int before_;
  double gap_s_;
  int after_;
  cv::Mat frame_;
  std::atomic<bool> stop_{false};
};

PipelineConfig loss_config(const std::string& dir, FailsafeAction action) {
  PipelineConfig c;
  c.pipeline.realtime_priority = 0;
  c.pipeline.lock_memory = false;
  c.pipeline.max_width_px = 640;
  c.pipeline.max_height_px = 480;
  // Longer than the default 100 ms, so an instrumented (TSan) build's slow
  // frames do not go stale on their own; the gaps below are far longer.
  c.pipeline.stale_timeout_ms = 250.0;
  c.pipeline.failsafe_timeout_ms = 800.0;
  c.pipeline.failsafe = action;
  c.pipeline.land_speed_m_s = 2.0;
  c.simulation.initial_position_m = {0.0, 0.0, 2.0};
  c.vision.min_contrast_levels = 40;
  c.telemetry.jsonl_path = dir + "/frames.jsonl";
  c.telemetry.progress = false;
  return c;
}

std::vector<std::string> jsonl_sequence(const std::string& path) {
  // "frame" for each frame record, the event name for each event line.
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    out.push_back(j.contains("event") ? j["event"].get<std::string>() : "frame");
  }
  return out;
}

class StreamLoss : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("loss"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(StreamLoss, GoesStaleThenHoldFailsafeAndResumesWhenFramesReturn) {
  SilentCamera camera(90, 1.5, 90);
  const RunResult r = run_pipeline(loss_config(dir_, FailsafeAction::kHold), camera);
  EXPECT_GE(r.control.stale_periods, 1u);
  EXPECT_EQ(r.control.failsafe_activations, 1u);
  EXPECT_FALSE(r.control.landed_by_failsafe);
  EXPECT_EQ(r.telemetry.stale_events, r.control.stale_periods);
  EXPECT_EQ(r.telemetry.failsafe_events, 1u);
  const auto seq = jsonl_sequence(dir_ + "/frames.jsonl");
  // Frames, then stale and failsafe with no frame between them (the link is
  // silent), then resumed once frames return -- written by the control
  // thread when it applies the first new plan, so the first returning frame
  // records (plan thread) may precede it by a frame or two.
  const auto failsafe = std::find(seq.begin(), seq.end(), "failsafe");
  ASSERT_NE(failsafe, seq.end());
  ASSERT_NE(failsafe, seq.begin());
  const auto stale = failsafe - 1;
  EXPECT_EQ(*stale, "stale");
  const auto resumed = std::find(stale, seq.end(), "resumed");
  ASSERT_NE(resumed, seq.end());
  EXPECT_LE(std::count(stale, resumed, "frame"), 3);
  // 90 frames on each side; live, a slow (instrumented) build drops some.
  EXPECT_GT(std::count(seq.begin(), stale, "frame"), 45);
  EXPECT_GT(std::count(stale, seq.end(), "frame"), 45);
  EXPECT_EQ(r.control.final_mode, "flying");  // the planner resumed from where the vehicle held
}

TEST_F(StreamLoss, LandFailsafeDescendsToTheGroundAndStaysThere) {
  SilentCamera camera(90, 3.0, 90);
  const RunResult r = run_pipeline(loss_config(dir_, FailsafeAction::kLand), camera);
  EXPECT_EQ(r.control.failsafe_activations, 1u);
  EXPECT_TRUE(r.control.landed_by_failsafe);
  EXPECT_EQ(r.control.final_mode, "failsafe");  // frames came back, but a landed vehicle stays landed
  EXPECT_NEAR(r.control.final_state.position_m().z(), 0.0, 0.1);
}

}  // namespace
}  // namespace tgboa::pipeline
