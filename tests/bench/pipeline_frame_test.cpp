// Bench frames from the plan thread (FrameCollector) equal the JSONL's:
// the same seq, latencies to the last bit (the writer's 0.1 us rounding),
// capture stamps and free sets, for a real lock-step run; and the JSONL
// reader skips event lines and rejects what is not a frame record.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/bench/pipeline_frame.hpp"
#include "tgboa/pipeline/memory_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"

namespace tgboa::bench {
namespace {

TEST(PipelineFrame, LatenciesAreTheJsonlsOneDecimalMicroseconds) {
  EXPECT_EQ(jsonl_us(0), 0.0);
  EXPECT_EQ(jsonl_us(12'345), 12.3);
  EXPECT_EQ(jsonl_us(12'355), 12.4);
  EXPECT_EQ(jsonl_us(1'999'999), 2000.0);

  pipeline::FrameRecord r;
  r.seq = 41;
  r.region_count = 13;
  r.free_bits[0] = (std::uint64_t{1} << 0) | (std::uint64_t{1} << 12) | (std::uint64_t{1} << 20);  // R21: no such region
  r.t = {1'000'000, 1'012'340, 1'112'340, 1'150'000, 1'160'000, 1'170'049};
  PipelineFrame f = to_pipeline_frame(r);
  EXPECT_EQ(f.seq, 41u);
  EXPECT_EQ(f.ingest_us, 12.3);
  EXPECT_EQ(f.binarize_us, 100.0);
  EXPECT_EQ(f.label_us, 37.7);
  EXPECT_EQ(f.correlate_us, 10.0);
  EXPECT_EQ(f.plan_us, 10.0);
  EXPECT_EQ(f.total_us, 170.0);
  EXPECT_LT(f.capture_to_plan_us, 0.0);
  EXPECT_EQ(f.free[0], (std::uint64_t{1} << 0) | (std::uint64_t{1} << 12));
  r.has_capture_time = true;
  r.capture_to_plan_ns = 3'456'789;
  EXPECT_EQ(to_pipeline_frame(r).capture_to_plan_us, 3456.8);
}

TEST(PipelineFrame, CollectorEqualsTheJsonlOfTheSameRun) {
  const std::string dir = testing::make_temp_dir("benchframes");
  const vision::RegionGrid grid(640, 480, 4, 4);
  std::vector<cv::Mat> frames;
  for (int e = 1; e <= 3; ++e) {
    frames.push_back(testing::frame_with_objects_in(grid, testing::paper_experiment_blocked(e), static_cast<std::uint32_t>(e)));
  }
  frames.push_back(testing::random_object_frame(640, 480, 7, 9));
  pipeline::PipelineConfig c;
  c.pipeline.realtime_priority = 0;
  c.pipeline.lock_memory = false;
  c.telemetry.jsonl_path = dir + "/frames.jsonl";
  c.telemetry.progress = false;
  c.lock_step = true;
  pipeline::MemoryFrameSource source(frames, 120, 90.0, false);
  FrameCollector collector(120);
  const pipeline::RunResult r = run_pipeline(c, pipeline::PipelineParts{source, nullptr, {&collector}});
  ASSERT_FALSE(r.error) << r.error->stage << ": " << r.error->what;
  ASSERT_EQ(r.frames_planned, 120u);

  const std::vector<PipelineFrame> ours = collector.frames();
  const std::vector<PipelineFrame> file = read_frames_jsonl(c.telemetry.jsonl_path);
  std::filesystem::remove_all(dir);
  ASSERT_EQ(ours.size(), 120u);
  ASSERT_EQ(file.size(), ours.size());
  for (std::size_t i = 0; i < ours.size(); ++i) {
    EXPECT_EQ(ours[i].seq, i);
    EXPECT_EQ(ours[i].seq, file[i].seq);
    EXPECT_EQ(ours[i].ingest_us, file[i].ingest_us) << i;
    EXPECT_EQ(ours[i].binarize_us, file[i].binarize_us) << i;
    EXPECT_EQ(ours[i].label_us, file[i].label_us) << i;
    EXPECT_EQ(ours[i].correlate_us, file[i].correlate_us) << i;
    EXPECT_EQ(ours[i].plan_us, file[i].plan_us) << i;
    EXPECT_EQ(ours[i].total_us, file[i].total_us) << i;
    EXPECT_EQ(ours[i].capture_to_plan_us, file[i].capture_to_plan_us) << i;
    EXPECT_EQ(ours[i].free, file[i].free) << i;
  }
  // Experiment 1's frame leaves R2..R8 free (R1 and R9..R13 blocked).
  EXPECT_EQ(ours[0].free[0], std::uint64_t{0b1111111} << 1);
}

TEST(PipelineFrame, JsonlReaderSkipsEventsAndRejectsOtherLines) {
  const std::string dir = testing::make_temp_dir("benchjsonl");
  const std::string path = dir + "/f.jsonl";
  {
    std::ofstream f(path);
    f << R"({"seq":3,"free":[2,13],"latency_us":{"ingest":1.5,"binarize":2,"label":3,"correlate":4,"plan":5,"total":15.5},"capture_to_plan_us":900.1})"
      << "\n"
      << R"({"event":"replan","t_s":1.0})" << "\n";
  }
  const std::vector<PipelineFrame> frames = read_frames_jsonl(path);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].seq, 3u);
  EXPECT_EQ(frames[0].total_us, 15.5);
  EXPECT_EQ(frames[0].capture_to_plan_us, 900.1);
  EXPECT_EQ(frames[0].free[0], (std::uint64_t{1} << 1) | (std::uint64_t{1} << 12));
  { std::ofstream(path, std::ios::app) << "not json\n"; }
  EXPECT_THROW((void)read_frames_jsonl(path), std::runtime_error);
  EXPECT_THROW((void)read_frames_jsonl(dir + "/missing.jsonl"), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tgboa::bench
