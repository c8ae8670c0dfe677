// The figures `tgboa bench` reports from a run: per-stage series from the
// frames, the arrival rate of live runs, drops against the expected count,
// the stock path's stages, the free-set comparison by frame index, and the
// bench.json keys of a path (docs/benchmarks.md).

#include <gtest/gtest.h>

#include <sstream>

#include "tgboa/bench/path_report.hpp"

namespace tgboa::bench {
namespace {

PipelineFrame frame(std::uint64_t seq, double total_us, std::uint64_t free = 0, double capture_us = -1.0) {
  PipelineFrame f;
  f.seq = seq;
  f.ingest_us = 1.0;
  f.binarize_us = 2.0;
  f.label_us = 3.0;
  f.correlate_us = 4.0;
  f.plan_us = 5.0;
  f.total_us = total_us;
  f.capture_to_plan_us = capture_us;
  f.free[0] = free;
  return f;
}

TEST(PathReport, PipelineRunStagesRateAndDrops) {
  PipelineRun run;
  run.name = "live";
  for (std::uint64_t i = 0; i < 10; ++i) run.frames.push_back(frame(i, 20.0 + static_cast<double>(i), 0, 500.0));
  run.result.lock_step = false;
  run.result.frames_planned = 10;
  run.result.wall_s = 5.0;  // idle before and after the frames
  run.result.cpu_s = 0.02;
  run.result.telemetry.first_arrival_ns = 1'000'000'000;
  run.result.telemetry.last_arrival_ns = 1'000'000'000 + 9 * 11'111'111;  // 10 frames at 90 fps
  const PathReport r = ours_report("ours_live", "live", run, 12);
  EXPECT_EQ(r.frames, 10u);
  EXPECT_EQ(r.drops, 2u);
  EXPECT_NEAR(r.fps(), 90.0, 0.01);
  EXPECT_NEAR(r.cpu_ms_per_frame(), 2.0, 1e-9);
  EXPECT_EQ(r.stage("vision").us.front(), 9.0);  // binarize + label + correlate
  EXPECT_EQ(r.stage("total").us.back(), 29.0);
  EXPECT_EQ(r.stage("capture_to_plan").us.size(), 10u);
  EXPECT_THROW((void)r.stage("nope"), std::logic_error);
  EXPECT_NEAR(r.stage("total").p(0.5), 24.5, 0.5);  // the histogram's median of 20..29

  const nlohmann::json j = path_json(r);
  for (const char* key : {"title", "frames_expected", "frames", "wall_s", "frames_per_s", "cpu_s", "cpu_ms_per_frame",
                          "drops", "drop_detail", "allocs_per_frame", "latency_us"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  for (const char* q : {"p50", "p99", "p999", "max"}) EXPECT_TRUE(j["latency_us"]["total"].contains(q)) << q;
  EXPECT_EQ(j["latency_us"]["total"]["label"], "end to end (arrival -> plan)");

  std::ostringstream table;
  print_latency_block(table, r);
  EXPECT_NE(table.str().find("end to end (arrival -> plan)"), std::string::npos) << table.str();
}

TEST(PathReport, LockStepRateIsTheWallTimeAndUnstampedFramesHaveNoCaptureSeries) {
  PipelineRun run;
  for (std::uint64_t i = 0; i < 4; ++i) run.frames.push_back(frame(i, 10.0));
  run.result.lock_step = true;
  run.result.frames_planned = 4;
  run.result.wall_s = 0.002;
  const PathReport r = ours_report("ours_fast", "fast", run, 4);
  EXPECT_NEAR(r.fps(), 2000.0, 1e-6);
  EXPECT_EQ(r.drops, 0u);
  EXPECT_THROW((void)r.stage("capture_to_plan"), std::logic_error);
}

TEST(PathReport, StockStagesAndOurKernelsOnTheSameThread) {
  StockRun run;
  for (std::uint64_t i = 0; i < 3; ++i) {
    StockFrame f;
    f.seq = i;
    f.decode_ns = 1000;
    f.cvt_ns = 2000;
    f.threshold_ns = 3000;
    f.cc_ns = 4000;
    f.count_ns = 5000;
    f.ours_vision_us = 1.5;
    f.ours_chain_us = 2.5;
    run.frames.push_back(f);
  }
  run.wall_s = 0.01;
  const PathReport r = stock_report(run, 5);
  EXPECT_EQ(r.key, "stock");
  EXPECT_EQ(r.frames, 3u);
  EXPECT_EQ(r.drops, 2u);
  EXPECT_EQ(r.stage("vision").us.front(), 14.0);
  EXPECT_EQ(r.stage("total").us.front(), 15.0);
  EXPECT_EQ(r.stage("ours_vision_same_thread").us.front(), 1.5);
  EXPECT_EQ(r.stage("ours_chain_same_thread").us.front(), 2.5);
}

TEST(PathReport, FreeSetsAreComparedByFrameIndex) {
  StockRun stock;
  for (std::uint64_t i = 0; i < 4; ++i) {
    StockFrame f;
    f.seq = i;
    f.free[0] = i;
    stock.frames.push_back(f);
  }
  PipelineRun ours;
  ours.frames = {frame(0, 1, 0), frame(2, 1, 2), frame(3, 1, 7), frame(9, 1, 9)};  // frame 3 differs, 9 has no stock frame
  const FreeSetCheck c = compare_free_sets(stock, ours);
  EXPECT_EQ(c.compared, 3u);
  EXPECT_EQ(c.mismatches, 1u);
  EXPECT_EQ(c.first, "frame 3");
}

TEST(PathReport, LatencyCells) {
  EXPECT_EQ(fmt_us(12.34), "12.3");
  EXPECT_EQ(fmt_us(456.4), "456");
  EXPECT_EQ(fmt_us(17'100.0), "17.1ms");
}

}  // namespace
}  // namespace tgboa::bench
