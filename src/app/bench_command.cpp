// `tgboa bench [--quick] [--out DIR] [--duration S] [--seed N] [--config FILE] [--port P]`
// Flags -> bench::BenchSettings -> bench::run_bench() (include/tgboa/bench/
// bench_run.hpp; docs/benchmarks.md). What stays here is what only the CLI
// knows: the profile, where the allocation probe was built and how the plot
// is drawn (tools/plot_bench.py).

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "python_tools.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/bench/bench_run.hpp"

#ifndef TGBOA_BENCH_ALLOCS_PATH
#define TGBOA_BENCH_ALLOCS_PATH ""
#endif

namespace tgboa::app {

namespace {

struct BenchOptions {
  bool quick = false;
  std::string out = "out/bench";
  double duration_s = 0.0;  // 0: 60 s, or 5 s with --quick
  std::uint32_t seed = 1;
  std::string config;
  int port = 0;  // 0: pick a free one
};

bench::BenchSettings bench_settings(const BenchOptions& opt) {
  const Profile profile = load_profile(opt.config);
  if (profile.vision.safety_margin_px > 0) {
    throw UsageError("bench: vision.safety_margin_px > 0 has no stock-path equivalent; use a profile without it");
  }
  std::error_code ec;
  std::filesystem::create_directories(opt.out, ec);
  if (!std::filesystem::is_directory(opt.out, ec)) throw UsageError("--out: cannot create directory " + opt.out);

  bench::BenchSettings s;
  s.out_dir = opt.out;
  s.quick = opt.quick;
  s.scene.seed = opt.seed;
  s.duration_s = opt.duration_s > 0 ? opt.duration_s : (opt.quick ? 5.0 : 60.0);
  s.scene.frames = static_cast<std::uint64_t>(std::llround(s.duration_s * s.scene.fps));
  s.port = opt.port;
  s.runs.config = pipeline_config(profile, /*lock_step=*/false);
  s.runs.ingest = profile.ingest;
  s.stock = {profile.vision, profile.camera, profile.plan};
  const char* probe = std::getenv("TGBOA_BENCH_ALLOCS");
  s.alloc_probe = probe != nullptr && *probe != '\0' ? probe : TGBOA_BENCH_ALLOCS_PATH;
  s.config_path = opt.config;
  s.plot = [](const std::string& json, const std::string& samples, const std::string& png) {
    run_python_tool(tool_script("plot_bench.py", "TGBOA_PLOT_BENCH_SCRIPT"), {json, samples, png}, "bench");
  };
  return s;
}

}  // namespace

void add_bench_command(CLI::App& app, CommandRegistry& registry) {
  auto opt = std::make_shared<BenchOptions>();
  CLI::App* sub = app.add_subcommand(
      "bench", "End-to-end benchmark: record, replay (fast, paced), live RTP loopback, and the stock OpenCV path");
  sub->add_flag("--quick", opt->quick, "About 5 s of video instead of a minute (CI; figures are not meaningful)");
  sub->add_option("--out", opt->out, "Output directory (created): bench.json, bench.png, JSONL, the recording")
      ->capture_default_str();
  sub->add_option("--duration", opt->duration_s, "Seconds of video (overrides the default 60 s / 5 s with --quick)")
      ->check(CLI::Range(0.5, 3600.0));
  sub->add_option("--seed", opt->seed, "Scene seed");
  sub->add_option("--config", opt->config, "YAML run profile (default: built-in)");
  sub->add_option("--port", opt->port, "UDP port for the RTP loopback (default: a free one)")
      ->check(CLI::Range(1, 65535));
  registry.add(sub, [opt] { return bench::run_bench(bench_settings(*opt), std::cout) ? kExitOk : kExitFailure; });
}

}  // namespace tgboa::app
