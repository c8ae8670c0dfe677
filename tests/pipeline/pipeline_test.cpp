// The threaded pipeline end to end on an in-process source (the GStreamer
// paths are in tests/integration): every frame accounted for, every free set
// equal to the known layout, lock-step replay deterministic, clean stop.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "support/pipeline_config.hpp"
#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/pipeline/frame_observer.hpp"
#include "tgboa/pipeline/memory_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/plan/camera_model.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::pipeline {
namespace {

// Layouts cycled by the source: frame seq uses layouts[seq % 4].
const std::vector<std::vector<int>> kLayouts = {{1, 9, 10, 11, 12, 13}, {2, 9, 10, 11, 12, 13}, {1, 8}, {}};

std::vector<cv::Mat> layout_frames() {
  const vision::RegionGrid grid(640, 480, 4, 4);
  std::vector<cv::Mat> frames;
  for (std::size_t i = 0; i < kLayouts.size(); ++i) {
    frames.push_back(testing::frame_with_objects_in(grid, kLayouts[i], 500u + static_cast<unsigned>(i)));
  }
  return frames;
}

std::vector<int> expected_free(std::uint64_t seq) {
  std::vector<int> free;
  const auto& blocked = kLayouts[seq % kLayouts.size()];
  for (int id = 1; id <= 13; ++id) {
    if (std::find(blocked.begin(), blocked.end(), id) == blocked.end()) free.push_back(id);
  }
  return free;
}

PipelineConfig test_config(const std::string& dir, bool lock_step) {
  PipelineConfig c = testing::pipeline_test_config(dir, lock_step);
  c.vision.min_contrast_levels = 40;  // the empty layout must come out all free
  return c;
}

// The frame records of a JSONL file. Flight event lines ({"event": "stale", ...})
// sit between them whenever the plans stop for the stale timeout, which a
// loaded machine can cause in any live run; they are skipped.
std::vector<nlohmann::json> read_jsonl(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    nlohmann::json j = nlohmann::json::parse(line);
    if (!j.contains("event")) out.push_back(std::move(j));
  }
  return out;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("pipeline"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(PipelineTest, ReplayProcessesEveryFrameAndIsDeterministic) {
  constexpr std::uint64_t kFrames = 450;  // 5 s at 90 fps
  std::vector<std::string> jsonl_without_clock, csv;
  for (int run = 0; run < 2; ++run) {
    const std::string d = dir_ + "/run" + std::to_string(run);
    std::filesystem::create_directories(d);
    MemoryFrameSource source(layout_frames(), kFrames, 90.0, false);
    const RunResult r = run_pipeline(test_config(d, true), source);
    ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
    EXPECT_EQ(r.frames_in, kFrames);
    EXPECT_EQ(r.frames_planned, kFrames);
    EXPECT_EQ(r.dropped_no_slot, 0u);
    EXPECT_EQ(r.telemetry.records_dropped, 0u);
    EXPECT_FALSE(r.control.diverged);
    EXPECT_NEAR(r.control.simulated_s, (kFrames - 1) / 90.0, 2e-3);  // PTS of the last frame
    const auto lines = read_jsonl(d + "/frames.jsonl");
    ASSERT_EQ(lines.size(), kFrames);
    std::string stripped;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto& j = lines[i];
      ASSERT_EQ(j["seq"].get<std::uint64_t>(), i);
      ASSERT_EQ(j["free"].get<std::vector<int>>(), expected_free(i)) << "frame " << i;
      for (const char* k : {"pts_ns", "threshold", "selected", "flown", "latency_us"}) ASSERT_TRUE(j.contains(k)) << k;
      for (const char* k : {"binarize", "label", "correlate", "plan", "total"}) ASSERT_TRUE(j["latency_us"].contains(k));
      auto copy = j;
      copy.erase("latency_us");  // the only wall-clock field
      stripped += copy.dump() + "\n";
    }
    jsonl_without_clock.push_back(stripped);
    csv.push_back(slurp(d + "/control.csv"));
  }
  EXPECT_EQ(jsonl_without_clock[0], jsonl_without_clock[1]);
  EXPECT_EQ(csv[0], csv[1]) << "lock-step flights must be bit-for-bit identical";
  EXPECT_GT(std::count(csv[0].begin(), csv[0].end(), '\n'), 400);
}

TEST_F(PipelineTest, LiveAt90FpsKeepsUpAndDecidesEveryFrameCorrectly) {
  constexpr std::uint64_t kFrames = 270;  // 3 s
  MemoryFrameSource source(layout_frames(), kFrames, 90.0, true);
  const RunResult r = run_pipeline(test_config(dir_, false), source);
  ASSERT_TRUE(r.source_end.ok);
  EXPECT_EQ(r.frames_in, kFrames);
#if defined(__SANITIZE_THREAD__)
  // TSan slows the vision kernels ~10x: only correctness is checked there.
  EXPECT_GT(r.frames_planned, 0u);
#else
  EXPECT_GE(r.frames_planned, kFrames * 99 / 100);
#endif
  EXPECT_EQ(r.to_binarize.dropped + r.to_label.dropped + r.to_correlate.dropped + r.to_plan.dropped, 0u);
  const auto lines = read_jsonl(dir_ + "/frames.jsonl");
  EXPECT_EQ(lines.size(), r.frames_planned);
  for (const auto& j : lines) {
    ASSERT_EQ(j["free"].get<std::vector<int>>(), expected_free(j["seq"].get<std::uint64_t>()));
  }
  EXPECT_GT(r.control.steps, 2500u);  // ~1 kHz for 3 s
  EXPECT_GT(r.control.wake_lateness.count(), 2500u);
  EXPECT_GE(r.control.replans, 1u);
}

TEST_F(PipelineTest, StopMidStreamEndsCleanlyWithCompleteJsonl) {
  MemoryFrameSource source(layout_frames(), 1'000'000, 90.0, true);
  std::thread stopper([&] {
    // Stop once frames are flowing (bounded: 20 s), so slow sanitizer
    // builds still stop mid-stream rather than before the first frame.
    for (int i = 0; i < 400 && source.stats().frames < 30; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    source.stop();
  });
  const RunResult r = run_pipeline(test_config(dir_, false), source);
  stopper.join();
  EXPECT_LT(r.wall_s, 30.0);
  const std::string text = slurp(dir_ + "/frames.jsonl");
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(read_jsonl(dir_ + "/frames.jsonl").size(), r.frames_planned);  // every line parses
}

TEST_F(PipelineTest, FramesSmallerThanTheGridAreCountedAndSkipped) {
  // 2x2 px cannot hold a 4x4 grid; a live stream must skip it, not die.
  std::vector<cv::Mat> frames = layout_frames();
  frames.insert(frames.begin() + 1, cv::Mat(2, 2, CV_8UC1, cv::Scalar(200)));
  MemoryFrameSource source(frames, 50, 500.0, /*live=*/false);
  const RunResult r = run_pipeline(test_config(dir_, /*lock_step=*/true), source);
  EXPECT_EQ(r.rejected_frames, 10u);  // every fifth frame
  EXPECT_EQ(r.frames_in, 50u);        // every delivered frame has a seq and one fate
  EXPECT_EQ(r.frames_planned, 40u);
  EXPECT_TRUE(r.source_end.ok);
  EXPECT_FALSE(r.error.has_value());
  // Frame identity: the JSONL's seq is the delivery index, so the rejected
  // frames (1, 6, 11, ...) are the gaps.
  const auto lines = read_jsonl(dir_ + "/frames.jsonl");
  ASSERT_EQ(lines.size(), 40u);
  for (const auto& j : lines) EXPECT_NE(j["seq"].get<std::uint64_t>() % 5, 1u);
}

TEST_F(PipelineTest, UnwritableOutputFailsBeforeStarting) {
  PipelineConfig c = test_config(dir_, true);
  c.telemetry.jsonl_path = "/nonexistent/dir/frames.jsonl";
  MemoryFrameSource source(layout_frames(), 10, 90.0, false);
  EXPECT_THROW((void)run_pipeline(c, source), std::runtime_error);
  EXPECT_EQ(source.stats().frames, 0u);
}

// vision.prefilter on the pipeline's path: the binarize stage filters into
// the slot and the label stage thresholds what binarize decided on. On
// low-contrast, noisy frames (the case the filter is for) every frame's free
// set is the layout's, and each threshold is the one FrameAnalyzer (the
// single-threaded chain of tgboa analyze) finds on the same frame.
TEST_F(PipelineTest, APrefilterIsWhatBinarizeAndLabelBothSee) {
  const vision::RegionGrid grid(640, 480, 4, 4);
  const testing::FrameStyle style = testing::low_contrast_style();
  std::vector<cv::Mat> frames;
  for (std::size_t i = 0; i < kLayouts.size(); ++i) {
    frames.push_back(testing::frame_with_objects_in(grid, kLayouts[i], 700u + static_cast<unsigned>(i), style));
  }
  PipelineConfig c = test_config(dir_, true);
  c.vision.prefilter = vision::Prefilter::kBox3;
  c.vision.min_contrast_levels = 30;
  c.vision.min_object_area_px = 64;
  plan::FrameAnalyzer analyzer(c.vision, c.camera, c.plan);
  std::vector<int> thresholds;
  for (const cv::Mat& f : frames) thresholds.push_back(analyzer.analyze(vision::gray_view_of(f)).threshold);
  constexpr std::uint64_t kFrames = 40;
  MemoryFrameSource source(frames, kFrames, 90.0, false);
  const RunResult r = run_pipeline(c, source);
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_EQ(r.frames_planned, kFrames);
  const auto lines = read_jsonl(dir_ + "/frames.jsonl");
  ASSERT_EQ(lines.size(), kFrames);
  for (const auto& j : lines) {
    const auto seq = j["seq"].get<std::uint64_t>();
    EXPECT_EQ(j["free"].get<std::vector<int>>(), expected_free(seq)) << "frame " << seq;
    EXPECT_EQ(j["threshold"].get<int>(), thresholds[seq % frames.size()]) << "frame " << seq;
  }
}

// The nice value of the thread it is called on: the plan thread, here.
class PlanThreadNice final : public FrameObserver {
 public:
  void on_frame(const FrameRecord&) override { nice_ = ::getpriority(PRIO_PROCESS, static_cast<id_t>(::gettid())); }
  int nice_ = -100;
};

TEST_F(PipelineTest, LockStepReplayLowersItsStagesBelowTheDecoderAndLiveDoesNot) {
  for (const bool lock_step : {true, false}) {
    PipelineConfig c = test_config(dir_, lock_step);
    c.pipeline.lock_step_stage_nice = 7;
    const int before = ::getpriority(PRIO_PROCESS, 0);
    MemoryFrameSource source(layout_frames(), 20, lock_step ? 500.0 : 90.0, /*live=*/!lock_step);
    PlanThreadNice observer;
    const RunResult r = run_pipeline(c, PipelineParts{source, nullptr, {&observer}});
    EXPECT_FALSE(r.error.has_value());
    EXPECT_EQ(observer.nice_, lock_step ? before + 7 : before) << (lock_step ? "lock-step" : "live");
    EXPECT_EQ(::getpriority(PRIO_PROCESS, 0), before) << "the caller's own thread is left as it was";
  }
}

// A replay source whose frames carry the camera's attitude, as a renderer's do.
class AttitudeSource final : public FrameSource {
 public:
  AttitudeSource(std::vector<cv::Mat> frames, std::vector<vision::CameraAttitude> attitudes)
      : frames_(std::move(frames)), attitudes_(std::move(attitudes)) {}
  SourceEnd run(FrameSink& sink) override {
    for (std::size_t k = 0; k < frames_.size(); ++k) {
      SourceFrame f;
      f.y = vision::gray_view_of(frames_[k]);
      f.pts_ns = static_cast<std::int64_t>(k) * 11'111'111;
      f.arrival_ns = core::monotonic_ns();
      f.has_camera_attitude = true;
      f.camera_roll_rad = attitudes_[k].roll_rad;
      f.camera_pitch_rad = attitudes_[k].pitch_rad;
      if (!sink.on_frame(f)) return {true, false, "stopped"};
    }
    return {true, true, "end of stream"};
  }
  void stop() noexcept override {}
  [[nodiscard]] bool live() const noexcept override { return false; }
  [[nodiscard]] SourceStats stats() const noexcept override { return {}; }
  [[nodiscard]] std::string describe() const override { return "frames with attitudes"; }

 private:
  std::vector<cv::Mat> frames_;
  std::vector<vision::CameraAttitude> attitudes_;
};

// A rolled and pitched camera's frames (a bright sky over a mid-grey
// ground, a dark obstacle somewhere), their attitudes, and the free regions
// FrameAnalyzer decides for each with its attitude; the level analysis
// must differ on enough of them for the test to tell the two apart.
struct TiltedFrames {
  std::vector<cv::Mat> frames;
  std::vector<vision::CameraAttitude> attitudes;
  std::vector<std::vector<int>> expected_free;
};

PipelineConfig attitude_config(const std::string& dir) {
  PipelineConfig c = test_config(dir, true);
  c.vision.horizon = vision::Horizon::kAttitude;
  c.vision.sky_polarity = vision::Polarity::kDark;
  c.vision.ground_polarity = vision::Polarity::kDark;
  c.vision.min_contrast_levels = 30;
  return c;
}

TiltedFrames tilted_frames(const PipelineConfig& c) {
  TiltedFrames t;
  const vision::Binarizer geometry(c.vision, plan::horizon_camera(c.camera));
  cv::RNG rng(11);
  for (int k = 0; k < 24; ++k) {
    const vision::CameraAttitude a{rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2)};
    const vision::HorizonLine line = geometry.horizon_line(640, 480, a);
    cv::Mat g(480, 640, CV_8UC1);
    rng.fill(g, cv::RNG::UNIFORM, 105, 125);
    for (int y = 0; y < 480; ++y) {
      const vision::HorizonLine::Span sky = line.sky_span(y, 640);
      for (int x = sky.begin; x < sky.end; ++x) {
        g.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(rng.uniform(200, 220));
      }
    }
    cv::rectangle(g, cv::Rect(rng.uniform(0, 560), rng.uniform(0, 360), 80, 120), cv::Scalar(30), cv::FILLED);
    t.frames.push_back(g);
    t.attitudes.push_back(a);
  }
  plan::FrameAnalyzer tilted(c.vision, c.camera, c.plan);
  plan::FrameAnalyzer level(c.vision, c.camera, c.plan);
  int differs_from_level = 0;
  for (std::size_t k = 0; k < t.frames.size(); ++k) {
    const plan::FrameAnalysis& a = tilted.analyze(vision::gray_view_of(t.frames[k]), 0, -1, &t.attitudes[k]);
    const plan::FrameAnalysis& l = level.analyze(vision::gray_view_of(t.frames[k]));
    std::vector<int> free;
    bool same = true;
    for (int i = 0; i < a.occupancy.region_count; ++i) {
      if (a.occupancy.is_free(i)) free.push_back(i + 1);
      same = same && a.occupancy.is_free(i) == l.occupancy.is_free(i);
    }
    differs_from_level += same ? 0 : 1;
    t.expected_free.push_back(free);
  }
  EXPECT_GE(differs_from_level, 12) << "the frames do not tell a tilted horizon from a level one";
  return t;
}

void expect_free_sets(const std::string& dir, const TiltedFrames& t) {
  const auto lines = read_jsonl(dir + "/frames.jsonl");
  ASSERT_EQ(lines.size(), t.frames.size());
  for (const auto& j : lines) {
    const auto seq = j["seq"].get<std::size_t>();
    EXPECT_EQ(j["free"].get<std::vector<int>>(), t.expected_free[seq]) << "frame " << seq;
  }
}

// The binarize stage splits each frame along the horizon of the attitude
// its source gave with it, as FrameAnalyzer does with that attitude.
TEST_F(PipelineTest, TheHorizonFollowsEachFramesCameraAttitude) {
  const PipelineConfig c = attitude_config(dir_);
  const TiltedFrames t = tilted_frames(c);
  AttitudeSource source(t.frames, t.attitudes);
  const RunResult r = run_pipeline(c, source);
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  expect_free_sets(dir_, t);
}

// A vehicle that reports the k-th attitude to the k-th question (the
// ingest stage asks once a frame, in order) and flies nothing.
class AttitudeVehicle final : public Vehicle {
 public:
  explicit AttitudeVehicle(std::vector<vision::CameraAttitude> attitudes)
      : Vehicle(VehicleSnapshot{}), attitudes_(std::move(attitudes)) {}
  void fly(PlanInbox& inbox, TelemetryWriter::Producer*) override {
    PlanMessage m;
    while (!inbox.ended() && !inbox.aborted()) (void)inbox.next(m, std::chrono::milliseconds(50));
  }
  void report(ControlStats&) const override {}
  [[nodiscard]] std::string describe() const override { return "attitudes in frame order"; }
  [[nodiscard]] Eigen::Vector2d roll_pitch_at(std::int64_t) const override {
    const vision::CameraAttitude& a = attitudes_.at(asked_.fetch_add(1) % attitudes_.size());
    return {a.roll_rad, a.pitch_rad};
  }
  [[nodiscard]] std::size_t asked() const noexcept { return asked_.load(); }

 private:
  std::vector<vision::CameraAttitude> attitudes_;
  mutable std::atomic<std::size_t> asked_{0};
};

// A stream's frames carry no attitude: the binarize stage splits each along
// the horizon of the attitude the vehicle gives for it.
TEST_F(PipelineTest, AFrameWithoutAnAttitudeTakesTheVehicles) {
  const PipelineConfig c = attitude_config(dir_);
  const TiltedFrames t = tilted_frames(c);
  MemoryFrameSource source(t.frames, t.frames.size(), 90.0, false);
  AttitudeVehicle vehicle(t.attitudes);
  const RunResult r = run_pipeline(c, PipelineParts{source, &vehicle, {}});
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_EQ(vehicle.asked(), t.frames.size());
  expect_free_sets(dir_, t);
}

}  // namespace
}  // namespace tgboa::pipeline
