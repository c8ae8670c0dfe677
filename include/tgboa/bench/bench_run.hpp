#pragma once
// `tgboa bench` as one call: the whole system measured the way the paper's
// 26-30 ms claim is, next to the path a user would write with stock tools:
//   1. a seeded recording (recording.hpp);
//   2. the recording through run_pipeline() fast (lock-step) and paced, and
//      the same scene over a live RTP loopback (pipeline_runs.hpp);
//   3. the stock path on the same file, single thread (stock_path.hpp);
//   4. allocations per frame from the probe process (alloc_probe.hpp) and
//      one control step (control_step.hpp);
//   5. the table (the given stream), bench.json, bench_samples.json, and the
//      plot through the caller's hook (docs/benchmarks.md).
// Progress lines go to stderr.
//
// Threading: the caller's (main) thread; it starts and joins every other.

#include <cstdint>
#include <functional>
#include <ostream>
#include <string>

#include "tgboa/bench/pipeline_runs.hpp"
#include "tgboa/bench/recording.hpp"
#include "tgboa/bench/stock_path.hpp"

namespace tgboa::bench {

struct BenchSettings {
  std::string out_dir;      // exists and is writable
  SceneSpec scene;          // scene.frames = duration_s * fps
  double duration_s = 0.0;  // as reported
  bool quick = false;       // as reported; fewer control steps
  int port = 0;             // RTP loopback; 0: a free one
  RunSetup runs;            // the pipeline runs' settings and source adapter
  StockParams stock;        // the stock path's settings (the profile's vision, camera, plan)
  std::string alloc_probe;  // tgboa_bench_allocs; empty: not built
  std::string config_path;  // passed on to the probe (empty: built-in profile)
  // Draws bench.png from bench.json and bench_samples.json (tools/plot_bench.py); null: no plot.
  std::function<void(const std::string& json, const std::string& samples, const std::string& png)> plot;
};

// Runs it all and writes the outputs. Returns false when the sanity checks
// failed (the stock path and ours disagree; said on stderr). Throws
// std::runtime_error (or core::ConfigError) when a step cannot run.
[[nodiscard]] bool run_bench(const BenchSettings& settings, std::ostream& table);

}  // namespace tgboa::bench
