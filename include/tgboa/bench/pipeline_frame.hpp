#pragma once
// One decided frame of a pipeline run as `tgboa bench` analyses it: the
// per-stage latencies in microseconds, exactly as the JSONL reports them
// (pipeline::TelemetryWriter, rounded to 0.1 us), and the free set. Built
// in process from pipeline::FrameRecord (FrameCollector), or read back from a
// JSONL file; both give the same values.
//
// Threading: FrameCollector::on_frame() on the plan thread (it is a
// pipeline::FrameObserver); everything else on the caller's thread, the
// collector's frames() only after run_pipeline() returned.

#include <cstdint>
#include <string>
#include <vector>

#include "tgboa/bench/stock_chain.hpp"
#include "tgboa/pipeline/frame_observer.hpp"
#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::bench {

struct PipelineFrame {
  std::uint64_t seq = 0;
  double ingest_us = 0, binarize_us = 0, label_us = 0, correlate_us = 0, plan_us = 0, total_us = 0;
  double capture_to_plan_us = -1.0;  // < 0: no RFC 6051 stamp
  FreeBits free{};
};

// The JSONL's figure for a duration: ns / 1e3 printed with one decimal.
[[nodiscard]] double jsonl_us(std::int64_t ns);

// The frame as its JSONL line would report it.
[[nodiscard]] PipelineFrame to_pipeline_frame(const pipeline::FrameRecord& record);

// Keeps every decided frame's record, in frame order, in storage reserved
// up front: no allocation on the plan thread until more than
// expected_frames frames arrived.
class FrameCollector final : public pipeline::FrameObserver {
 public:
  explicit FrameCollector(std::size_t expected_frames) { records_.reserve(expected_frames); }
  void on_frame(const pipeline::FrameRecord& record) override { records_.push_back(record); }
  [[nodiscard]] std::vector<PipelineFrame> frames() const;

 private:
  std::vector<pipeline::FrameRecord> records_;
};

// Reads a pipeline JSONL (flight event lines skipped); throws
// std::runtime_error on a malformed line.
[[nodiscard]] std::vector<PipelineFrame> read_frames_jsonl(const std::string& path);

}  // namespace tgboa::bench
