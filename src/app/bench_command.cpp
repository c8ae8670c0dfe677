// `tgboa bench [--quick] [--out DIR] [--duration S] [--seed N] [--config FILE] [--port P]`
// The whole system measured the way the paper's 26-30 ms claim is, next to
// the path a user would write with stock tools, in one run:
//   1. a seeded 640x480, 90 fps H.264 recording of moving obstacles
//      (ingest::VideoFileWriter);
//   2. the recording through run_pipeline() fast (lock-step) and paced at
//      90 fps (live pipeline), and the same frames over a live RTP loopback;
//   3. the stock path on the same file, single thread (bench_stock_path);
//   4. a table (stdout), bench.json, bench_samples.json and bench.png
//      (tools/plot_bench.py).
// Allocations per frame come from a separate process, tgboa_bench_allocs,
// which links the counting allocator (the tgboa executable must not).
// Wiring only.

#include <fmt/format.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bench_runs.hpp"
#include "bench_stock_path.hpp"
#include "commands.hpp"
#include "python_tools.hpp"
#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/pipeline/run_summary.hpp"
#include "tgboa/plan/reference_plan.hpp"

#ifndef TGBOA_BENCH_ALLOCS_PATH
#define TGBOA_BENCH_ALLOCS_PATH ""
#endif

namespace tgboa::app {

namespace {

using nlohmann::json;
using bench::FreeBits;

constexpr double kPaperLowMs = 26.0;
constexpr double kPaperHighMs = 30.0;

struct BenchOptions {
  bool quick = false;
  std::string out = "out/bench";
  double duration_s = 0.0;  // 0: 60 s, or 5 s with --quick
  std::uint32_t seed = 1;
  std::string config;
  int port = 0;  // 0: pick a free one
};

// A named per-frame series in microseconds, with its histogram.
struct Series {
  std::string key;
  std::string label;
  std::vector<double> us;
  core::LatencyHistogram hist;
  void add(double v) {
    us.push_back(v);
    hist.record_ns(static_cast<std::int64_t>(std::llround(v * 1e3)));
  }
  [[nodiscard]] double p(double q) const { return hist.count() ? hist.percentile_us(q) : 0.0; }
};

struct PathReport {
  std::string key;
  std::string title;
  std::vector<Series> stages;  // the last one is end to end
  std::uint64_t frames_expected = 0;
  std::uint64_t frames = 0;
  double wall_s = 0.0;
  double cpu_s = 0.0;
  std::uint64_t drops = 0;
  json drop_detail = json::object();
  json allocs = nullptr;  // per frame, from tgboa_bench_allocs
  [[nodiscard]] const Series& stage(const std::string& k) const {
    for (const Series& s : stages) {
      if (s.key == k) return s;
    }
    throw std::logic_error("no stage " + k);
  }
  [[nodiscard]] double fps() const { return wall_s > 0 ? static_cast<double>(frames) / wall_s : 0.0; }
  [[nodiscard]] double cpu_ms_per_frame() const { return frames ? cpu_s * 1e3 / static_cast<double>(frames) : 0.0; }
};

PathReport ours_report(const std::string& key, const std::string& title, const bench::PipelineRun& run,
                       std::uint64_t expected) {
  PathReport r;
  r.key = key;
  r.title = title;
  r.stages = {{"ingest", "ingest (copy Y plane into a slot)", {}, {}},
              {"binarize", "binarize (histogram, Otsu, mask)", {}, {}},
              {"label", "label (runs, union-find, stats)", {}, {}},
              {"correlate", "correlate (13 regions)", {}, {}},
              {"plan", "plan (select, trajectory, mailbox)", {}, {}},
              {"vision", "vision chain (binarize..correlate)", {}, {}},
              {"total", "end to end (arrival -> plan)", {}, {}}};
  Series capture{"capture_to_plan", "capture -> plan (sender stamp; incl. x264 encode)", {}, {}};
  for (const bench::PipelineFrame& f : run.frames) {
    r.stages[0].add(f.ingest_us);
    r.stages[1].add(f.binarize_us);
    r.stages[2].add(f.label_us);
    r.stages[3].add(f.correlate_us);
    r.stages[4].add(f.plan_us);
    r.stages[5].add(f.binarize_us + f.label_us + f.correlate_us);
    r.stages[6].add(f.total_us);
    if (f.capture_to_plan_us >= 0) capture.add(f.capture_to_plan_us);
  }
  if (capture.hist.count() > 0) r.stages.push_back(std::move(capture));
  const pipeline::RunResult& res = run.result;
  r.frames_expected = expected;
  r.frames = res.frames_planned;
  r.wall_s = res.wall_s;
  const double span_s = static_cast<double>(res.telemetry.last_arrival_ns - res.telemetry.first_arrival_ns) / 1e9;
  if (!res.lock_step && span_s > 0 && r.frames > 1) {
    // Paced and live runs idle before the first and after the last frame:
    // their rate is the arrival rate.
    r.wall_s = span_s * static_cast<double>(r.frames) / static_cast<double>(r.frames - 1);
  }
  r.cpu_s = res.cpu_s;
  r.drops = expected > res.frames_planned ? expected - res.frames_planned : 0;
  r.drop_detail = {{"frames_in", res.frames_in},
                   {"dropped_no_free_slot", res.dropped_no_slot},
                   {"dropped_at_appsink", res.source_stats.frames_dropped_at_sink},
                   {"packets_lost", res.source_stats.packets_lost},
                   {"decoder_errors", res.source_stats.decoder_errors},
                   {"telemetry_records_dropped", res.telemetry.records_dropped},
                   {"control_overruns", res.control.overruns}};
  return r;
}

PathReport stock_report(const bench::StockRun& run, std::uint64_t expected) {
  PathReport r;
  r.key = "stock";
  r.title = "stock path: decode -> BGR -> cvtColor -> threshold OTSU -> CC -> countNonZero, one thread";
  r.stages = {{"decode", "decode + videoconvert to BGR (wait in pull)", {}, {}},
              {"cvtcolor", "cvtColor BGR2GRAY", {}, {}},
              {"threshold", "threshold OTSU", {}, {}},
              {"cc", "connectedComponentsWithStats", {}, {}},
              {"count", "countNonZero per region", {}, {}},
              {"vision", "vision chain (cvtColor..count)", {}, {}},
              {"total", "end to end (pull -> counts)", {}, {}}};
  Series ours_vision{"ours_vision_same_thread", "for comparison: our binarize+label+correlate", {}, {}};
  Series ours_chain{"ours_chain_same_thread", "for comparison: our kernels incl. plan", {}, {}};
  for (const bench::StockFrame& f : run.frames) {
    if (f.ours_chain_us > 0) {
      ours_vision.add(f.ours_vision_us);
      ours_chain.add(f.ours_chain_us);
    }
    const auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
    r.stages[0].add(us(f.decode_ns));
    r.stages[1].add(us(f.cvt_ns));
    r.stages[2].add(us(f.threshold_ns));
    r.stages[3].add(us(f.cc_ns));
    r.stages[4].add(us(f.count_ns));
    r.stages[5].add(us(f.cvt_ns + f.threshold_ns + f.cc_ns + f.count_ns));
    r.stages[6].add(us(f.decode_ns + f.cvt_ns + f.threshold_ns + f.cc_ns + f.count_ns));
  }
  if (ours_vision.hist.count() > 0) {
    r.stages.push_back(std::move(ours_vision));
    r.stages.push_back(std::move(ours_chain));
  }
  r.frames_expected = expected;
  r.frames = run.frames.size();
  r.wall_s = run.wall_s;
  r.cpu_s = run.cpu_s;
  r.drops = expected > r.frames ? expected - r.frames : 0;
  return r;
}

// Frames where the stock path's free set differs from the pipeline's decision
// for the same frame (matched by seq = frame index in the file).
struct FreeSetCheck {
  std::uint64_t compared = 0;
  std::uint64_t mismatches = 0;
  std::string first;
};
FreeSetCheck compare_free_sets(const bench::StockRun& stock, const bench::PipelineRun& ours) {
  FreeSetCheck c;
  for (const bench::PipelineFrame& f : ours.frames) {
    if (f.seq >= stock.frames.size()) continue;
    ++c.compared;
    if (stock.frames[f.seq].free != f.free) {
      if (c.mismatches++ == 0) c.first = fmt::format("frame {}", f.seq);
    }
  }
  return c;
}

// Mean time of one 1 kHz control step (reference + controller + RK4), flying
// the paper's f7 vector: the same work the control thread does per period.
double control_step_us(std::uint64_t steps) {
  flight::ClosedLoop loop(dynamics::VehicleParams{}, dynamics::SimulationParams{}, control::ControllerParams{},
                          plan::ReferenceParams{});
  loop.start_plan(plan::ReferencePlan::from_vector(Eigen::Vector3d(10.0, 2.4, 0.613), 5, 5.0, 7));
  for (int i = 0; i < 1000; ++i) loop.step();  // warm up
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (std::uint64_t i = 0; i < steps; ++i) sink += loop.step().control.u[0];
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!std::isfinite(sink) || loop.diverged()) throw std::runtime_error("control step benchmark diverged");
  return s * 1e6 / static_cast<double>(steps);
}

std::string allocs_probe_path() {
  if (const char* env = std::getenv("TGBOA_BENCH_ALLOCS"); env != nullptr && *env != '\0') return env;
  return TGBOA_BENCH_ALLOCS_PATH;
}

// Runs tgboa_bench_allocs on the recording; null (with a note) when it is not built.
json measure_allocations(const std::string& video, std::uint64_t warmup, const std::string& config,
                         std::string& note) {
  const std::string exe = allocs_probe_path();
  std::error_code ec;
  if (exe.empty() || !std::filesystem::exists(exe, ec)) {
    note = "tgboa_bench_allocs not built (cmake --build ... --target tgboa_bench_allocs)";
    return nullptr;
  }
  std::string cmd = shell_quote(exe) + " " + shell_quote(video) + " --warmup " + std::to_string(warmup);
  if (!config.empty()) cmd += " --config " + shell_quote(config);
  std::FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) {
    note = "cannot start " + exe;
    return nullptr;
  }
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) text.append(buf, n);
  const int rc = ::pclose(p);
  json j = json::parse(text, nullptr, false);
  if (rc != 0 || j.is_discarded()) {
    note = fmt::format("{} failed (status {})", exe, rc);
    return nullptr;
  }
  return j;
}

std::string fmt_us(double us) {
  if (us >= 10000) return fmt::format("{:.1f}ms", us / 1e3);
  if (us >= 100) return fmt::format("{:.0f}", us);
  return fmt::format("{:.1f}", us);
}

std::string fmt_allocs(const json& a) {
  if (a.is_null()) return "-";
  auto one = [](const json& v) { return v.is_null() ? std::string("n/a") : fmt::format("{:.2f}", v.get<double>()); };
  return one(a["operator_new_per_frame"]) + " / " + one(a["malloc_per_frame"]);
}

void print_latency_block(std::ostream& os, const PathReport& r) {
  os << fmt::format("{}\n", r.title);
  for (const Series& s : r.stages) {
    os << fmt::format("  {:<48}{:>9}{:>9}{:>9}{:>9}\n", s.label, fmt_us(s.p(0.50)), fmt_us(s.p(0.99)),
                      fmt_us(s.p(0.999)), fmt_us(s.hist.max_us()));
  }
}

json series_json(const Series& s) {
  json j = pipeline::histogram_json(s.hist);
  j["label"] = s.label;
  return j;
}

json path_json(const PathReport& r) {
  json stages = json::object();
  for (const Series& s : r.stages) stages[s.key] = series_json(s);
  return {{"title", r.title},
          {"frames_expected", r.frames_expected},
          {"frames", r.frames},
          {"wall_s", r.wall_s},
          {"frames_per_s", r.fps()},
          {"cpu_s", r.cpu_s},
          {"cpu_ms_per_frame", r.cpu_ms_per_frame()},
          {"drops", r.drops},
          {"drop_detail", r.drop_detail},
          {"allocs_per_frame", r.allocs},
          {"latency_us", stages}};
}

json target(const std::string& what, double value, const std::string& op, double goal, const std::string& unit) {
  const bool met = op == ">=" ? value >= goal : value <= goal;
  return {{"what", what}, {"value", value}, {"goal", op + " " + fmt::format("{}", goal)}, {"unit", unit}, {"met", met}};
}

int run_bench(const BenchOptions& opt) {
  const Profile profile = load_profile(opt.config);
  if (profile.vision.safety_margin_px > 0) {
    throw UsageError("bench: vision.safety_margin_px > 0 has no stock-path equivalent; use a profile without it");
  }
  std::error_code ec;
  std::filesystem::create_directories(opt.out, ec);
  if (!std::filesystem::is_directory(opt.out, ec)) throw UsageError("--out: cannot create directory " + opt.out);
  const std::filesystem::path out(opt.out);

  bench::SceneSpec spec;
  spec.seed = opt.seed;
  const double duration_s = opt.duration_s > 0 ? opt.duration_s : (opt.quick ? 5.0 : 60.0);
  spec.frames = static_cast<std::uint64_t>(std::llround(duration_s * spec.fps));
  const int port = opt.port > 0 ? opt.port : bench::free_udp_port();
  double load0[3] = {0, 0, 0};
  if (getloadavg(load0, 3) < 0) load0[0] = load0[1] = load0[2] = -1;
  const auto step = [](int i, const std::string& what) { std::fprintf(stderr, "tgboa bench: [%d/7] %s\n", i, what.c_str()); };

  const std::string video = (out / "bench.mkv").string();
  step(1, fmt::format("recording {} frames {}x{} H.264 @ {} fps (seed {}) -> {}", spec.frames, spec.width_px,
                      spec.height_px, spec.fps, spec.seed, video));
  const double encode_s = bench::make_recording(video, spec);

  step(2, "fast replay (lock-step, as fast as possible)");
  const bench::PipelineRun fast =
      bench::run_replay("fast_replay", video, false, profile, (out / "frames_fast_replay.jsonl").string());
  step(3, fmt::format("paced replay at {} fps (live pipeline)", spec.fps));
  const bench::PipelineRun paced =
      bench::run_replay("paced_replay", video, true, profile, (out / "frames_paced_replay.jsonl").string());
  step(4, fmt::format("live RTP loopback at {} fps on 127.0.0.1:{}", spec.fps, port));
  const bench::PipelineRun live =
      bench::run_rtp_loopback("live_rtp", spec, port, profile, (out / "frames_live_rtp.jsonl").string());
  step(5, "stock path (decode -> BGR -> OpenCV), one thread");
  bench::StockOptions sopt;
  sopt.expected_frames = spec.frames;
  const bench::StockRun stock = bench::run_stock_path(video, profile, sopt);
  step(6, "allocations per frame (tgboa_bench_allocs) and one control step");
  std::string alloc_note;
  const json allocs = measure_allocations(video, std::min<std::uint64_t>(100, spec.frames / 4), opt.config, alloc_note);
  const double control_us = control_step_us(opt.quick ? 20000 : 200000);

  std::vector<PathReport> paths;
  paths.push_back(ours_report("ours_fast_replay", "ours, fast replay (lock-step; latency includes queueing under backpressure)", fast, spec.frames));
  paths.push_back(ours_report("ours_paced_replay", fmt::format("ours, paced replay at {} fps (live pipeline, lock_step=false)", spec.fps), paced, spec.frames));
  paths.push_back(ours_report("ours_live_rtp", fmt::format("ours, live RTP loopback at {} fps (RtpSender -> open_rtp -> live pipeline)", spec.fps), live, spec.frames));
  paths.push_back(stock_report(stock, spec.frames));
  PathReport& ours_fast = paths[0];
  const PathReport& ours_paced = paths[1];
  const PathReport& ours_live = paths[2];
  PathReport& stock_r = paths[3];
  if (!allocs.is_null()) {
    ours_fast.allocs = allocs["pipeline"];
    stock_r.allocs = allocs["stock"];
  }

  const FreeSetCheck check_fast = compare_free_sets(stock, fast);
  const FreeSetCheck check_paced = compare_free_sets(stock, paced);

  const double stock_vision_p50 = stock_r.stage("vision").p(0.5);
  const double vision_ratio_pipeline = stock_vision_p50 / std::max(1e-9, ours_paced.stage("vision").p(0.5));
  const double vision_ratio_thread =
      stock_vision_p50 / std::max(1e-9, stock_r.stage("ours_vision_same_thread").p(0.5));
  const double e2e_ratio = stock_vision_p50 / std::max(1e-9, ours_paced.stage("total").p(0.5));
  const double fps_ratio = ours_fast.fps() / std::max(1e-9, stock_r.fps());
  const double cpu_ratio = stock_r.cpu_ms_per_frame() / std::max(1e-9, ours_fast.cpu_ms_per_frame());
  const double live_p99_us = ours_live.stage("total").p(0.99);
  const json ours_new = allocs.is_null() ? json(nullptr) : allocs["pipeline"]["operator_new_per_frame"];

  // ---- the table
  std::ostream& os = std::cout;
  os << fmt::format("tgboa bench: {} frames {}x{} H.264 @ {} fps ({:.0f} s, seed {}), {} cores, load {:.2f} {:.2f} {:.2f}\n",
                    spec.frames, spec.width_px, spec.height_px, spec.fps, duration_s, spec.seed,
                    std::thread::hardware_concurrency(), load0[0], load0[1], load0[2]);
  os << fmt::format("paper (for reference): {:.0f}-{:.0f} ms per frame\n\n", kPaperLowMs, kPaperHighMs);
  os << fmt::format("latency per frame (us unless marked){:>22}{:>9}{:>9}{:>9}\n", "p50", "p99", "p99.9", "max");
  for (const PathReport& r : paths) {
    print_latency_block(os, r);
  }
  os << fmt::format("\n{:<22}{:>8}{:>10}{:>10}{:>8}  {}\n", "throughput and cost", "frames", "frames/s", "CPU ms/f",
                    "drops", "allocs/frame (operator new / malloc)");
  for (const PathReport& r : paths) {
    os << fmt::format("{:<22}{:>8}{:>10.0f}{:>10.3f}{:>8}  {}\n", r.key, r.frames, r.fps(), r.cpu_ms_per_frame(),
                      r.drops, fmt_allocs(r.allocs));
  }
  os << "  (frames/s: fast replay and stock frames / wall time; paced and live the arrival rate.\n"
        "   CPU: whole process, all threads, GStreamer decode included; ours also runs the 1 kHz controller,\n"
        "   and live RTP also the sender's x264 encoding (same process).\n"
        "   allocs: steady state, measured in a separate process by tgboa_bench_allocs on a lock-step replay\n"
        "   of the same file; operator new = C++ heap, malloc = every library incl. GStreamer/libav.";
  os << (alloc_note.empty() ? ")\n" : "\n   " + alloc_note + ")\n");
  os << fmt::format("\nratios (stock / ours, medians)\n");
  os << fmt::format("  vision chain, same thread and gray frame (stock cvtColor..count vs our kernels) {:>6.1f}x  (target >= 4x)\n",
                    vision_ratio_thread);
  os << fmt::format("  vision chain, stock vs ours in the paced pipeline (incl. 2 thread hops)      {:>6.1f}x\n",
                    vision_ratio_pipeline);
  os << fmt::format("  decoded frame -> result (stock cvtColor..count vs ours arrival -> plan)      {:>6.1f}x\n", e2e_ratio);
  os << fmt::format("  throughput, ours fast replay vs stock (both decode H.264)                   {:>6.1f}x\n", fps_ratio);
  os << fmt::format("  CPU per frame, stock vs ours fast replay                                   {:>6.1f}x\n", cpu_ratio);
  os << fmt::format("targets\n");
  os << fmt::format("  live RTP end to end p99 (arrival -> plan)    {:>10} us   (target <= 1000 us; paper {:.0f}-{:.0f} ms)\n",
                    fmt_us(live_p99_us), kPaperLowMs, kPaperHighMs);
  os << fmt::format("  fast replay                                  {:>10.0f} f/s  (target >= 1500)\n", ours_fast.fps());
  os << fmt::format("  allocations per frame, steady state (ours)   {:>10}      (target 0)\n",
                    ours_new.is_null() ? std::string("n/a") : fmt::format("{:.2f}", ours_new.get<double>()));
  os << fmt::format("  one control step (mean, in-process)          {:>10.2f} us   (target <= 2 us)\n", control_us);
  os << fmt::format("sanity\n");
  os << fmt::format("  free sets, stock vs pipeline, same frame: fast replay {} mismatches / {} frames, paced {} / {}\n",
                    check_fast.mismatches, check_fast.compared, check_paced.mismatches, check_paced.compared);
  os << fmt::format("  stock counts vs our kernels on the stock gray image: {} mismatches / {} frames{}\n",
                    stock.kernel_mismatches, stock.frames.size(),
                    stock.first_mismatch.empty() ? "" : " (first: " + stock.first_mismatch + ")");

  // ---- JSON
  json j;
  j["version"] = 1;
  j["quick"] = opt.quick;
  j["scene"] = {{"width_px", spec.width_px}, {"height_px", spec.height_px}, {"fps", spec.fps}, {"frames", spec.frames},
                {"duration_s", duration_s}, {"seed", spec.seed}, {"obstacles", spec.obstacles}, {"codec", "h264"}};
  j["machine"] = {{"cores", std::thread::hardware_concurrency()}, {"load_avg_at_start", {load0[0], load0[1], load0[2]}}};
  j["paper_budget_ms"] = {kPaperLowMs, kPaperHighMs};
  j["encode_s"] = encode_s;
  json runs = json::object();
  for (const PathReport& r : paths) runs[r.key] = path_json(r);
  j["paths"] = runs;
  j["ratios"] = {{"vision_chain_p50_stock_over_ours_same_thread", vision_ratio_thread},
                 {"vision_chain_p50_stock_over_ours_paced", vision_ratio_pipeline},
                 {"result_p50_stock_vision_over_ours_paced_total", e2e_ratio},
                 {"throughput_ours_fast_over_stock", fps_ratio},
                 {"cpu_per_frame_stock_over_ours_fast", cpu_ratio}};
  j["control_step_us"] = control_us;
  j["targets"] = json::array({target("vision chain p50 speed-up, same thread and frame", vision_ratio_thread, ">=", 4, "x"),
                              target("vision chain p50 speed-up, paced pipeline", vision_ratio_pipeline, ">=", 4, "x"),
                              target("live RTP end to end p99 (arrival -> plan)", live_p99_us, "<=", 1000, "us"),
                              target("fast replay throughput", ours_fast.fps(), ">=", 1500, "frames/s"),
                              target("one control step (mean)", control_us, "<=", 2, "us")});
  if (!ours_new.is_null()) {
    j["targets"].push_back(target("operator new per frame, steady state", ours_new.get<double>(), "<=", 0, "allocs"));
  }
  j["allocations"] = allocs.is_null() ? json{{"note", alloc_note}} : allocs;
  j["sanity"] = {{"free_set_mismatches_fast_replay", check_fast.mismatches},
                 {"free_set_frames_compared_fast_replay", check_fast.compared},
                 {"free_set_mismatches_paced_replay", check_paced.mismatches},
                 {"free_set_frames_compared_paced_replay", check_paced.compared},
                 {"stock_vs_our_kernels_mismatches", stock.kernel_mismatches},
                 {"first_mismatch", check_fast.first.empty() ? stock.first_mismatch : check_fast.first}};
  j["files"] = {{"video", "bench.mkv"}, {"samples", "bench_samples.json"}, {"plot", "bench.png"},
                {"jsonl", {"frames_fast_replay.jsonl", "frames_paced_replay.jsonl", "frames_live_rtp.jsonl"}}};
  {
    std::ofstream f(out / "bench.json");
    f << j.dump(2) << "\n";
    if (!f) throw std::runtime_error((out / "bench.json").string() + ": cannot write");
  }
  {
    json samples = json::object();
    for (const PathReport& r : paths) {
      json s = json::object();
      for (const Series& st : r.stages) s[st.key] = st.us;
      samples[r.key] = s;
    }
    std::ofstream f(out / "bench_samples.json");
    f << samples.dump() << "\n";
    if (!f) throw std::runtime_error((out / "bench_samples.json").string() + ": cannot write");
  }
  step(7, "plot -> " + (out / "bench.png").string());
  run_python_tool(tool_script("plot_bench.py", "TGBOA_PLOT_BENCH_SCRIPT"),
                  {(out / "bench.json").string(), (out / "bench_samples.json").string(), (out / "bench.png").string()},
                  "bench");
  os.flush();
  const bool sane = check_fast.mismatches == 0 && stock.kernel_mismatches == 0;
  if (!sane) std::fprintf(stderr, "tgboa bench: sanity check failed: the stock path and ours disagree (see above)\n");
  return sane ? kExitOk : kExitFailure;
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
  registry.add(sub, [opt] { return run_bench(*opt); });
}

}  // namespace tgboa::app
