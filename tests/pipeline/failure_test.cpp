// The pipeline's failure path, end to end on real threads: a stage
// component, the source and the vehicle each throw mid-run, live and
// lock-step. Each time the run must return (never std::terminate), within
// 1 s of the throw, name the stage and the message in the result and in the
// summary JSON, and leave a JSONL that is complete up to the failure. And
// the feedback edge's frame identity: frames that ingest rejects never hang
// a lock-step closed-loop source.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "support/pipeline_config.hpp"
#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/pipeline/memory_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/pipeline/run_summary.hpp"
#include "tgboa/pipeline/simulated_vehicle.hpp"

namespace tgboa::pipeline {
namespace {

// The run returns within 1 s of the throw. Under ThreadSanitizer every
// unwind step and every thread switch of the stop is instrumented, and on two
// shared cores the stop alone can take most of a second (docs/testing.md):
// there the bound is 3 s.
#if defined(__SANITIZE_THREAD__)
constexpr std::int64_t kReturnBoundNs = 3'000'000'000;
#else
constexpr std::int64_t kReturnBoundNs = 1'000'000'000;
#endif

std::vector<cv::Mat> frames() {
  const vision::RegionGrid grid(640, 480, 4, 4);
  return {testing::frame_with_objects_in(grid, {1, 9, 10, 11, 12, 13}, 1),
          testing::frame_with_objects_in(grid, {2, 9, 10, 11, 12, 13}, 2), testing::frame_with_objects_in(grid, {1, 8}, 3)};
}

PipelineConfig config_in(const std::string& dir, bool lock_step) { return testing::pipeline_test_config(dir, lock_step); }

// Every line parses, the file ends with a newline; returns the frame records' seqs.
std::vector<std::uint64_t> jsonl_seqs(const std::string& path) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  std::vector<std::uint64_t> seqs;
  if (text.empty()) return seqs;
  EXPECT_EQ(text.back(), '\n');
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    // An event line (the link going stale while the run stops) carries the
    // seq of the plan it concerns, not a frame of its own.
    if (!j.contains("event")) seqs.push_back(j["seq"].get<std::uint64_t>());
  }
  return seqs;
}

// When a part threw (CLOCK_MONOTONIC ns), 0 before.
struct ThrowClock {
  std::atomic<std::int64_t> at_ns{0};
  [[noreturn]] void raise(const std::string& what) {
    at_ns.store(core::monotonic_ns());
    throw std::runtime_error(what);
  }
};

// Throws on the `at`-th frame it sees (live runs may drop frames, so not by seq).
class ThrowingObserver final : public FrameObserver {
 public:
  ThrowingObserver(std::uint64_t at, ThrowClock& clock) : at_(at), clock_(clock) {}
  void on_frame(const FrameRecord& r) override {
    if (++seen_ == at_) clock_.raise("observer refused frame " + std::to_string(r.seq));
  }
  std::uint64_t seen_ = 0;

 private:
  std::uint64_t at_;
  ThrowClock& clock_;
};

class ThrowingSource final : public FrameSource {
 public:
  ThrowingSource(std::uint64_t after, bool live, ThrowClock& clock)
      : inner_(frames(), after, 90.0, live), clock_(clock) {}
  SourceEnd run(FrameSink& sink) override {
    const SourceEnd end = inner_.run(sink);
    if (end.end_of_stream) clock_.raise("camera unplugged");
    return end;
  }
  void stop() noexcept override { inner_.stop(); }
  [[nodiscard]] bool live() const noexcept override { return inner_.live(); }
  [[nodiscard]] SourceStats stats() const noexcept override { return inner_.stats(); }
  [[nodiscard]] std::string describe() const override { return "throwing " + inner_.describe(); }

 private:
  MemoryFrameSource inner_;
  ThrowClock& clock_;
};

// A vehicle that takes plans (settling each, as a lock-step vehicle does)
// and throws at the `after`-th; it reports the simulated vehicle's stats.
class ThrowingVehicle final : public Vehicle {
 public:
  ThrowingVehicle(const PipelineConfig& c, std::uint64_t after, ThrowClock& clock)
      : Vehicle(VehicleSnapshot{}), inner_(c), after_(after), clock_(clock) {}
  void fly(PlanInbox& inbox, TelemetryWriter::Producer*) override {
    PlanMessage m;
    while (!inbox.ended() && !inbox.aborted()) {
      if (!inbox.next(m, std::chrono::milliseconds(50))) continue;
      if (inbox.received() >= after_) clock_.raise("autopilot link lost after plan " + std::to_string(m.seq));
      VehicleSnapshot v;
      v.applied_seq = m.seq;
      feedback().publish_applied(v);  // settles the frame, as a lock-step vehicle does
    }
  }
  void report(ControlStats& stats) const override { inner_.report(stats); }
  [[nodiscard]] std::string describe() const override { return "throwing vehicle"; }

 private:
  SimulatedVehicle inner_;
  std::uint64_t after_;
  ThrowClock& clock_;
};

// The first exception of a process makes the C++ runtime load its unwind
// tables; under ThreadSanitizer that alone takes a few hundred ms. It is a
// one-time cost of the runtime, not of the pipeline's stop, so it is paid
// before the clock starts.
void warm_up_exceptions() {
  try {
    throw std::runtime_error("warm-up");
  } catch (const std::runtime_error&) {
  }
}

class FailureTest : public ::testing::TestWithParam<bool> {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("failure");
    warm_up_exceptions();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The checks every failure shares.
  void expect_failed(const RunResult& r, const ThrowClock& clock, const std::string& stage, const std::string& what) {
    const std::int64_t returned_ns = core::monotonic_ns();
    ASSERT_NE(clock.at_ns.load(), 0) << "nothing threw";
    std::printf("[%s] returned %.1f ms after the throw\n", stage.c_str(),
                static_cast<double>(returned_ns - clock.at_ns.load()) / 1e6);
    EXPECT_LT(returned_ns - clock.at_ns.load(), kReturnBoundNs) << "the run must stop soon after the throw";
    ASSERT_TRUE(r.error.has_value());
    EXPECT_EQ(r.error->stage, stage);
    EXPECT_NE(r.error->what.find(what), std::string::npos) << r.error->what;
    const nlohmann::json j = summary_json(r);
    ASSERT_TRUE(j.contains("error")) << j.dump();
    EXPECT_EQ(j["error"]["stage"], stage);
    EXPECT_EQ(j["error"]["what"], r.error->what);
    EXPECT_NE(summary_text(r).find("FAILED in stage " + stage), std::string::npos);
    // Every record planned before the failure reached the JSONL.
    const auto seqs = jsonl_seqs(dir_ + "/frames.jsonl");
    EXPECT_EQ(seqs.size(), r.telemetry.frames);
    EXPECT_EQ(r.telemetry.records_dropped, 0u);
    EXPECT_EQ(r.frames_in, r.frames_planned + r.dropped_no_slot + r.rejected_frames + in_flight(r));
  }

  // Frames that were in a stage when the run stopped: never decided.
  static std::uint64_t in_flight(const RunResult& r) {
    return r.frames_in - r.frames_planned - r.dropped_no_slot - r.rejected_frames;
  }

  std::string dir_;
};

TEST_P(FailureTest, AThrowingStageComponentFailsTheRunNamingThePlanStage) {
  const bool lock_step = GetParam();
  ThrowClock clock;
  ThrowingObserver observer(31, clock);
  MemoryFrameSource source(frames(), 1'000'000, 90.0, /*live=*/!lock_step);
  const RunResult r = run_pipeline(config_in(dir_, lock_step), PipelineParts{source, nullptr, {&observer}});
  expect_failed(r, clock, "plan", "observer refused frame ");
  EXPECT_EQ(observer.seen_, 31u) << "the plan stage stopped at the throw";
  const auto seqs = jsonl_seqs(dir_ + "/frames.jsonl");
  ASSERT_GE(seqs.size(), 31u);  // the failing frame's record was queued before the observer saw it
  if (lock_step) {
    for (std::uint64_t i = 0; i < 31; ++i) EXPECT_EQ(seqs[i], i);
    EXPECT_EQ(r.error->what, "observer refused frame 30");
  }
  EXPECT_LT(r.frames_in, 1'000'000u) << "the source was stopped";
}

TEST_P(FailureTest, ASourceWhoseRunThrowsFailsTheRunNamingTheSource) {
  const bool lock_step = GetParam();
  ThrowClock clock;
  ThrowingSource source(45, /*live=*/!lock_step, clock);
  const RunResult r = run_pipeline(config_in(dir_, lock_step), source);
  expect_failed(r, clock, "source", "camera unplugged");
  EXPECT_FALSE(r.source_end.ok);
  EXPECT_EQ(r.source_end.message, "camera unplugged");
  EXPECT_EQ(r.frames_in, 45u);
}

TEST_P(FailureTest, AVehicleThatThrowsFailsTheRunNamingTheVehicle) {
  const bool lock_step = GetParam();
  ThrowClock clock;
  const PipelineConfig c = config_in(dir_, lock_step);
  ThrowingVehicle vehicle(c, 20, clock);
  MemoryFrameSource source(frames(), 1'000'000, 90.0, /*live=*/!lock_step);
  const RunResult r = run_pipeline(c, PipelineParts{source, &vehicle, {}});
  expect_failed(r, clock, "vehicle", "autopilot link lost");
  EXPECT_LT(r.frames_in, 1'000'000u) << "the source was stopped";
  EXPECT_TRUE(vehicle.feedback().closed());
}

INSTANTIATE_TEST_SUITE_P(LiveAndLockStep, FailureTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "LockStep" : "Live"; });

// A lock-step closed-loop source like the demo's world camera: frame k is
// produced only once the k frames before it are settled. Every
// `reject_every`-th frame is too small for the grid.
class ClosedLoopSource final : public FrameSource {
 public:
  ClosedLoopSource(VehicleFeedback& feedback, std::uint64_t count, std::uint64_t reject_every)
      : feedback_(feedback), count_(count), reject_every_(reject_every), good_(frames()[0]), tiny_(2, 2, CV_8UC1) {}
  SourceEnd run(FrameSink& sink) override {
    for (std::uint64_t k = 0; k < count_; ++k) {
      VehicleSnapshot v;
      while (!feedback_.wait_settled(k, std::chrono::milliseconds(50), v)) {
        if (stop_.load()) return {true, false, "stopped"};
        if (feedback_.closed()) return {false, false, "feedback closed before frame " + std::to_string(k)};
        if (++waits_ > 200) return {false, false, "waited 10 s for frame " + std::to_string(k) + " to settle"};
      }
      const cv::Mat& m = (reject_every_ > 0 && k % reject_every_ == reject_every_ - 1) ? tiny_ : good_;
      SourceFrame f;
      f.y = core::GrayView{m.data, m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step)};
      f.pts_ns = static_cast<std::int64_t>(k) * 11'111'111;
      f.arrival_ns = core::monotonic_ns();
      delivered_.fetch_add(1);
      if (!sink.on_frame(f)) return {true, false, "stopped by the pipeline"};
    }
    return {true, true, "end"};
  }
  void stop() noexcept override { stop_.store(true); }
  [[nodiscard]] bool live() const noexcept override { return false; }
  [[nodiscard]] SourceStats stats() const noexcept override {
    SourceStats s;
    s.frames = delivered_.load();
    return s;
  }
  [[nodiscard]] std::string describe() const override { return "closed-loop test source"; }

 private:
  VehicleFeedback& feedback_;
  std::uint64_t count_, reject_every_;
  cv::Mat good_, tiny_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> delivered_{0};
  int waits_ = 0;
};

TEST(FeedbackEdge, FramesIngestRejectsNeverHangALockStepClosedLoop) {
  const std::string dir = testing::make_temp_dir("feedback");
  const PipelineConfig c = config_in(dir, /*lock_step=*/true);
  SimulatedVehicle vehicle(c);
  ClosedLoopSource source(vehicle.feedback(), 60, 4);
  const RunResult r = run_pipeline(c, PipelineParts{source, &vehicle, {}});
  EXPECT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_TRUE(r.source_end.end_of_stream) << r.source_end.message;
  EXPECT_FALSE(r.error.has_value());
  EXPECT_EQ(r.frames_in, 60u);
  EXPECT_EQ(r.rejected_frames, 15u);
  EXPECT_EQ(r.frames_planned, 45u);
  EXPECT_EQ(vehicle.feedback().settled(), 60u) << "every delivered frame settled exactly once";
  // The JSONL's seqs are the source's own frame indices, the rejected ones missing.
  const auto seqs = jsonl_seqs(dir + "/frames.jsonl");
  ASSERT_EQ(seqs.size(), 45u);
  for (std::uint64_t s : seqs) EXPECT_NE(s % 4, 3u);
  EXPECT_EQ(vehicle.feedback().latest().applied_seq, 58u);  // the last decided frame
  std::filesystem::remove_all(dir);
}

TEST(FeedbackEdge, AThrowingVehicleWakesAClosedLoopSourceWaitingOnIt) {
  warm_up_exceptions();
  const std::string dir = testing::make_temp_dir("feedback");
  const PipelineConfig c = config_in(dir, /*lock_step=*/true);
  ThrowClock clock;
  ThrowingVehicle vehicle(c, 5, clock);
  ClosedLoopSource source(vehicle.feedback(), 1000, 0);
  const RunResult r = run_pipeline(c, PipelineParts{source, &vehicle, {}});
  ASSERT_TRUE(r.error.has_value());
  EXPECT_EQ(r.error->stage, "vehicle");
  EXPECT_LT(core::monotonic_ns() - clock.at_ns.load(), kReturnBoundNs);
  EXPECT_EQ(r.frames_in, 5u);  // frame 5 waited on the 5th plan, which the vehicle never settled
  EXPECT_EQ(r.source_end.message.find("waited 10 s"), std::string::npos) << "woken by the failure, not by its own limit";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tgboa::pipeline
