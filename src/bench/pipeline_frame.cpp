#include "tgboa/bench/pipeline_frame.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace tgboa::bench {

double jsonl_us(std::int64_t ns) {
  // Printed and parsed back as the JSONL writer and reader do, so the
  // in-process figures equal the file's to the last bit.
  char buf[32];
  const auto end = fmt::format_to_n(buf, sizeof buf - 1, "{:.1f}", static_cast<double>(ns) / 1e3).out;
  *end = '\0';
  return std::strtod(buf, nullptr);
}

PipelineFrame to_pipeline_frame(const pipeline::FrameRecord& r) {
  const pipeline::FrameTimes& t = r.t;
  PipelineFrame f;
  f.seq = r.seq;
  f.ingest_us = jsonl_us(t.ingested_ns - t.arrival_ns);
  f.binarize_us = jsonl_us(t.binarized_ns - t.ingested_ns);
  f.label_us = jsonl_us(t.labelled_ns - t.binarized_ns);
  f.correlate_us = jsonl_us(t.correlated_ns - t.labelled_ns);
  f.plan_us = jsonl_us(t.planned_ns - t.correlated_ns);
  f.total_us = jsonl_us(t.planned_ns - t.arrival_ns);
  if (r.has_capture_time) f.capture_to_plan_us = jsonl_us(r.capture_to_plan_ns);
  for (int i = 0; i < r.region_count && i < vision::kMaxRegions; ++i) {
    const auto word = static_cast<std::size_t>(i / 64);
    const std::uint64_t bit = std::uint64_t{1} << (i % 64);
    if (r.free_bits[word] & bit) f.free[word] |= bit;
  }
  return f;
}

std::vector<PipelineFrame> FrameCollector::frames() const {
  std::vector<PipelineFrame> out;
  out.reserve(records_.size());
  for (const pipeline::FrameRecord& r : records_) out.push_back(to_pipeline_frame(r));
  return out;
}

std::vector<PipelineFrame> read_frames_jsonl(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::vector<PipelineFrame> frames;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.contains("event")) continue;  // a flight event line, not a frame
    if (j.is_discarded() || !j.contains("latency_us")) {
      throw std::runtime_error(path + ":" + std::to_string(n) + ": not a frame record");
    }
    PipelineFrame f;
    f.seq = j.at("seq").get<std::uint64_t>();
    const auto& l = j.at("latency_us");
    f.ingest_us = l.at("ingest").get<double>();
    f.binarize_us = l.at("binarize").get<double>();
    f.label_us = l.at("label").get<double>();
    f.correlate_us = l.at("correlate").get<double>();
    f.plan_us = l.at("plan").get<double>();
    f.total_us = l.at("total").get<double>();
    if (j.contains("capture_to_plan_us")) f.capture_to_plan_us = j.at("capture_to_plan_us").get<double>();
    for (const auto& id : j.at("free")) {
      const int i = id.get<int>() - 1;
      if (i >= 0 && i < vision::kMaxRegions) f.free[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
    frames.push_back(f);
  }
  return frames;
}

}  // namespace tgboa::bench
