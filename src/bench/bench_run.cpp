#include "tgboa/bench/bench_run.hpp"

#include <fmt/format.h>
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "tgboa/bench/alloc_probe.hpp"
#include "tgboa/bench/control_step.hpp"
#include "tgboa/bench/path_report.hpp"
#include "tgboa/bench/udp_port.hpp"

namespace tgboa::bench {

namespace {

using nlohmann::json;

constexpr double kPaperLowMs = 26.0;
constexpr double kPaperHighMs = 30.0;

std::string fmt_allocs(const json& a) {
  if (a.is_null()) return "-";
  auto one = [](const json& v) { return v.is_null() ? std::string("n/a") : fmt::format("{:.2f}", v.get<double>()); };
  return one(a["operator_new_per_frame"]) + " / " + one(a["malloc_per_frame"]);
}

json target(const std::string& what, double value, const std::string& op, double goal, const std::string& unit) {
  const bool met = op == ">=" ? value >= goal : value <= goal;
  return {{"what", what}, {"value", value}, {"goal", op + " " + fmt::format("{}", goal)}, {"unit", unit}, {"met", met}};
}

}  // namespace

bool run_bench(const BenchSettings& s, std::ostream& table) {
  const std::filesystem::path out(s.out_dir);
  const SceneSpec& spec = s.scene;
  const double duration_s = s.duration_s;
  const int port = s.port > 0 ? s.port : free_udp_port();
  double load0[3] = {0, 0, 0};
  if (getloadavg(load0, 3) < 0) load0[0] = load0[1] = load0[2] = -1;
  const auto step = [](int i, const std::string& what) { std::fprintf(stderr, "tgboa bench: [%d/7] %s\n", i, what.c_str()); };

  const std::string video = (out / "bench.mkv").string();
  step(1, fmt::format("recording {} frames {}x{} H.264 @ {} fps (seed {}) -> {}", spec.frames, spec.width_px,
                      spec.height_px, spec.fps, spec.seed, video));
  const double encode_s = make_recording(video, spec);

  step(2, "fast replay (lock-step, as fast as possible)");
  const PipelineRun fast =
      run_replay("fast_replay", video, false, s.runs, (out / "frames_fast_replay.jsonl").string(), spec.frames);
  step(3, fmt::format("paced replay at {} fps (live pipeline)", spec.fps));
  const PipelineRun paced =
      run_replay("paced_replay", video, true, s.runs, (out / "frames_paced_replay.jsonl").string(), spec.frames);
  step(4, fmt::format("live RTP loopback at {} fps on 127.0.0.1:{}", spec.fps, port));
  const PipelineRun live =
      run_rtp_loopback("live_rtp", spec, port, s.runs, (out / "frames_live_rtp.jsonl").string());
  step(5, "stock path (decode -> BGR -> OpenCV), one thread");
  StockOptions sopt;
  sopt.expected_frames = spec.frames;
  const StockRun stock = run_stock_path(video, s.stock, sopt);
  step(6, "allocations per frame (tgboa_bench_allocs) and one control step");
  std::string alloc_note;
  const json allocs = measure_allocations(
      {s.alloc_probe, video, std::min<std::uint64_t>(100, spec.frames / 4), s.config_path}, alloc_note);
  const double control_us = control_step_us(s.quick ? 20000 : 200000);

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
  std::ostream& os = table;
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
  j["quick"] = s.quick;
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
      json series = json::object();
      for (const Series& st : r.stages) series[st.key] = st.us;
      samples[r.key] = series;
    }
    std::ofstream f(out / "bench_samples.json");
    f << samples.dump() << "\n";
    if (!f) throw std::runtime_error((out / "bench_samples.json").string() + ": cannot write");
  }
  step(7, "plot -> " + (out / "bench.png").string());
  if (s.plot) s.plot((out / "bench.json").string(), (out / "bench_samples.json").string(), (out / "bench.png").string());
  os.flush();
  const bool sane = check_fast.mismatches == 0 && stock.kernel_mismatches == 0;
  if (!sane) std::fprintf(stderr, "tgboa bench: sanity check failed: the stock path and ours disagree (see above)\n");
  return sane;
}

}  // namespace tgboa::bench
