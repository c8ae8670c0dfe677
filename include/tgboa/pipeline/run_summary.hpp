#pragma once
// The run summary: JSON (for --summary FILE and tools) and the human text
// printed at exit. Built on the main thread after run_pipeline() returned.

#include <nlohmann/json.hpp>
#include <string>

#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/pipeline/pipeline.hpp"

namespace tgboa::pipeline {

// {"count","mean","p50","p90","p99","p999","max"} in microseconds.
[[nodiscard]] nlohmann::json histogram_json(const core::LatencyHistogram& h);

[[nodiscard]] nlohmann::json summary_json(const RunResult& r);
[[nodiscard]] std::string summary_text(const RunResult& r);

}  // namespace tgboa::pipeline
