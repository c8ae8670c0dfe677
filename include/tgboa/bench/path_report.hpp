#pragma once
// The figures of one measured path of `tgboa bench` (a pipeline run or the
// stock path): per-stage latency series with their histograms, throughput,
// CPU, drops; and their rendering as table rows and bench.json objects.
//
// Threading: plain values; the caller's thread.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "tgboa/bench/pipeline_runs.hpp"
#include "tgboa/bench/stock_path.hpp"
#include "tgboa/core/latency_histogram.hpp"

namespace tgboa::bench {

// A named per-frame series in microseconds, with its histogram.
struct Series {
  std::string key;
  std::string label;
  std::vector<double> us;
  core::LatencyHistogram hist;
  void add(double v);
  [[nodiscard]] double p(double q) const { return hist.count() ? hist.percentile_us(q) : 0.0; }
};

struct PathReport {
  std::string key;
  std::string title;
  std::vector<Series> stages;  // "vision" and "total" always among them
  std::uint64_t frames_expected = 0;
  std::uint64_t frames = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  std::uint64_t drops = 0;
  nlohmann::json drop_detail = nlohmann::json::object();
  nlohmann::json allocs = nullptr;  // per frame, from tgboa_bench_allocs
  // Throws std::logic_error for a stage it does not have.
  [[nodiscard]] const Series& stage(const std::string& key) const;
  [[nodiscard]] double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0; }
  [[nodiscard]] double cpu_ms_per_frame() const { return frames ? cpu_s * 1e3 / static_cast<double>(frames) : 0.0; }
};

// A pipeline run: ingest, binarize, label, correlate, plan, vision, total
// (and capture_to_plan when the frames were stamped). Paced and live runs
// take their rate from the arrivals (they idle before and after).
[[nodiscard]] PathReport ours_report(const std::string& key, const std::string& title, const PipelineRun& run,
                                     std::uint64_t expected_frames);

// The stock path: decode, cvtcolor, threshold, cc, count, vision, total (and
// our kernels on the same thread when they were checked).
[[nodiscard]] PathReport stock_report(const StockRun& run, std::uint64_t expected_frames);

// Frames where the stock path's free set differs from the pipeline's decision
// for the same frame (matched by seq = frame index in the file).
struct FreeSetCheck {
  std::uint64_t compared = 0;
  std::uint64_t mismatches = 0;
  std::string first;
};
[[nodiscard]] FreeSetCheck compare_free_sets(const StockRun& stock, const PipelineRun& ours);

// "12.3", "456", "12.3ms": the table's latency cell.
[[nodiscard]] std::string fmt_us(double us);
// The title line and one row per stage: p50, p99, p99.9, max.
void print_latency_block(std::ostream& os, const PathReport& report);
// The path's bench.json object (docs/benchmarks.md lists its keys).
[[nodiscard]] nlohmann::json path_json(const PathReport& report);

}  // namespace tgboa::bench
