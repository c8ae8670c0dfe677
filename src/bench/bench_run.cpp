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

#include "tgboa/autopilot/mavlink_vehicle.hpp"
#include "tgboa/bench/alloc_probe.hpp"
#include "tgboa/bench/mavlink_responder.hpp"
#include "tgboa/bench/control_step.hpp"
#include "tgboa/bench/path_report.hpp"
#include "tgboa/bench/udp_port.hpp"
#include "tgboa/ingest/decode_only.hpp"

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

// What the runs measured (steps 1-6).
struct Measured {
  int port = 0;
  double load0[3] = {0, 0, 0};  // load average at the start (-1: unknown)
  double encode_s = 0.0;
  PipelineRun fast, paced, live, mavlink;
  ingest::DecodeOnlyResult decoder;  // the decoder alone on the same file, right after fast replay
  std::uint64_t mavlink_setpoints_received = 0;
  StockRun stock;
  json allocs;  // null: see alloc_note
  std::string alloc_note;
  double control_us = 0.0;
};

// The reports and the figures derived from them: paths are fast, paced, live, stock.
struct Figures {
  std::vector<PathReport> paths;
  FreeSetCheck check_fast, check_paced;
  double vision_ratio_pipeline = 0, vision_ratio_thread = 0, e2e_ratio = 0, fps_ratio = 0, cpu_ratio = 0;
  double live_p99_us = 0;
  double decoder_share = 0;  // fast replay frames/s over the decoder alone's
  double setpoint_p50_us = 0, setpoint_p99_us = 0, setpoint_max_us = 0;  // arrival -> setpoint on the wire
  json ours_new;  // operator new per frame of ours, or null
};

void step(int i, const std::string& what) { std::fprintf(stderr, "tgboa bench: [%d/9] %s\n", i, what.c_str()); }

// The live RTP loopback again, with the vehicle a real MAVLink link to a
// stand-in autopilot on 127.0.0.1 (udpout -> udpin), engaged in OFFBOARD.
PipelineRun run_mavlink_loopback(const SceneSpec& spec, int rtp_port, const RunSetup& runs, const std::string& jsonl,
                                 std::uint64_t& setpoints_received) {
  const int mavlink_port = free_udp_port();
  MavlinkResponder responder(mavlink_port);
  const std::string url = "udpout://127.0.0.1:" + std::to_string(mavlink_port);
  pipeline::PipelineConfig config = runs.config;
  autopilot::MavlinkVehicle vehicle(mavlink::open_link(url), url, autopilot::MavlinkParams{}, config);
  PipelineRun run = run_rtp_loopback("live_rtp_mavlink", spec, rtp_port, runs, jsonl, &vehicle);
  responder.stop();
  setpoints_received = responder.setpoints_received();
  return run;
}

Measured measure(const BenchSettings& s, const std::filesystem::path& out) {
  const SceneSpec& spec = s.scene;
  Measured m;
  m.port = s.port > 0 ? s.port : free_udp_port();
  if (getloadavg(m.load0, 3) < 0) m.load0[0] = m.load0[1] = m.load0[2] = -1;
  const std::string video = (out / "bench.mkv").string();
  step(1, fmt::format("recording {} frames {}x{} H.264 @ {} fps (seed {}) -> {}", spec.frames, spec.width_px,
                      spec.height_px, spec.fps, spec.seed, video));
  m.encode_s = make_recording(video, spec);

  step(2, "fast replay (lock-step, as fast as possible)");
  m.fast =
      run_replay("fast_replay", video, false, s.runs, (out / "frames_fast_replay.jsonl").string(), spec.frames);
  step(3, "the decoder alone on the same file (filesrc ! decodebin ! fakesink sync=false)");
  m.decoder = ingest::decode_only(video, s.runs.ingest);
  step(4, fmt::format("paced replay at {} fps (live pipeline)", spec.fps));
  m.paced =
      run_replay("paced_replay", video, true, s.runs, (out / "frames_paced_replay.jsonl").string(), spec.frames);
  step(5, fmt::format("live RTP loopback at {} fps on 127.0.0.1:{}", spec.fps, m.port));
  m.live =
      run_rtp_loopback("live_rtp", spec, m.port, s.runs, (out / "frames_live_rtp.jsonl").string());
  step(6, fmt::format("live RTP loopback with the MAVLink vehicle (setpoints to a stand-in autopilot on 127.0.0.1)"));
  m.mavlink = run_mavlink_loopback(spec, m.port, s.runs, (out / "frames_live_rtp_mavlink.jsonl").string(),
                                   m.mavlink_setpoints_received);
  step(7, "stock path (decode -> BGR -> OpenCV), one thread");
  StockOptions sopt;
  sopt.expected_frames = spec.frames;
  m.stock = run_stock_path(video, s.stock, sopt);
  step(8, "allocations per frame (tgboa_bench_allocs) and one control step");
  m.allocs = measure_allocations(
      {s.alloc_probe, video, std::min<std::uint64_t>(100, spec.frames / 4), s.config_path}, m.alloc_note);
  m.control_us = control_step_us(s.quick ? 20000 : 200000);

  return m;
}

Figures figures(const Measured& m, const SceneSpec& spec) {
  Figures f;
  std::vector<PathReport>& paths = f.paths;
  paths.push_back(ours_report("ours_fast_replay", "ours, fast replay (lock-step; latency includes queueing under backpressure)", m.fast, spec.frames));
  paths.push_back(ours_report("ours_paced_replay", fmt::format("ours, paced replay at {} fps (live pipeline, lock_step=false)", spec.fps), m.paced, spec.frames));
  paths.push_back(ours_report("ours_live_rtp", fmt::format("ours, live RTP loopback at {} fps (RtpSender -> open_rtp -> live pipeline)", spec.fps), m.live, spec.frames));
  paths.push_back(stock_report(m.stock, spec.frames));
  PathReport& ours_fast = paths[0];
  const PathReport& ours_paced = paths[1];
  const PathReport& ours_live = paths[2];
  PathReport& stock_r = paths[3];
  if (!m.allocs.is_null()) {
    ours_fast.allocs = m.allocs["pipeline"];
    stock_r.allocs = m.allocs["stock"];
  }

  f.check_fast = compare_free_sets(m.stock, m.fast);
  f.check_paced = compare_free_sets(m.stock, m.paced);

  const double stock_vision_p50 = stock_r.stage("vision").p(0.5);
  f.vision_ratio_pipeline = stock_vision_p50 / std::max(1e-9, ours_paced.stage("vision").p(0.5));
  f.vision_ratio_thread = stock_vision_p50 / std::max(1e-9, stock_r.stage("ours_vision_same_thread").p(0.5));
  f.e2e_ratio = stock_vision_p50 / std::max(1e-9, ours_paced.stage("total").p(0.5));
  f.fps_ratio = ours_fast.fps() / std::max(1e-9, stock_r.fps());
  f.cpu_ratio = stock_r.cpu_ms_per_frame() / std::max(1e-9, ours_fast.cpu_ms_per_frame());
  f.live_p99_us = ours_live.stage("total").p(0.99);
  f.decoder_share = ours_fast.fps() / std::max(1e-9, m.decoder.fps());
  const core::LatencyHistogram& sp = m.mavlink.result.control.link.arrival_to_setpoint;
  f.setpoint_p50_us = sp.percentile_us(0.5);
  f.setpoint_p99_us = sp.percentile_us(0.99);
  f.setpoint_max_us = sp.max_us();
  f.ours_new = m.allocs.is_null() ? json(nullptr) : m.allocs["pipeline"]["operator_new_per_frame"];

  return f;
}

void print_table(std::ostream& os, const BenchSettings& s, const Measured& m, const Figures& f) {
  const SceneSpec& spec = s.scene;
  os << fmt::format("tgboa bench: {} frames {}x{} H.264 @ {} fps ({:.0f} s, seed {}), {} cores, load {:.2f} {:.2f} {:.2f}\n",
                    spec.frames, spec.width_px, spec.height_px, spec.fps, s.duration_s, spec.seed,
                    std::thread::hardware_concurrency(), m.load0[0], m.load0[1], m.load0[2]);
  os << fmt::format("paper (for reference): {:.0f}-{:.0f} ms per frame\n\n", kPaperLowMs, kPaperHighMs);
  os << fmt::format("latency per frame (us unless marked){:>22}{:>9}{:>9}{:>9}\n", "p50", "p99", "p99.9", "max");
  for (const PathReport& r : f.paths) {
    print_latency_block(os, r);
  }
  os << fmt::format("\n{:<22}{:>8}{:>10}{:>10}{:>8}  {}\n", "throughput and cost", "frames", "frames/s", "CPU ms/f",
                    "drops", "allocs/frame (operator new / malloc)");
  for (const PathReport& r : f.paths) {
    os << fmt::format("{:<22}{:>8}{:>10.0f}{:>10.3f}{:>8}  {}\n", r.key, r.frames, r.fps(), r.cpu_ms_per_frame(),
                      r.drops, fmt_allocs(r.allocs));
  }
  os << fmt::format("{:<22}{:>8}{:>10.0f}{:>10.3f}{:>8}  {}\n", "decoder_alone", m.decoder.frames, m.decoder.fps(),
                    m.decoder.cpu_ms_per_frame(), "-", fmt::format("{} only (max-threads {}, thread-type {})", m.decoder.decoder,
                                                      m.decoder.decoder_max_threads, m.decoder.decoder_thread_type));
  os << "  (frames/s: fast replay, decoder alone and stock frames / wall time; paced and live the arrival rate.\n"
        "   CPU: whole process, all threads, GStreamer decode included; ours also runs the 1 kHz controller,\n"
        "   and live RTP also the sender's x264 encoding (same process).\n"
        "   allocs: steady state, measured in a separate process by tgboa_bench_allocs on a lock-step replay\n"
        "   of the same file; operator new = C++ heap, malloc = every library incl. GStreamer/libav.";
  os << (m.alloc_note.empty() ? ")\n" : "\n   " + m.alloc_note + ")\n");
  os << fmt::format("\nratios (stock / ours, medians)\n");
  os << fmt::format("  vision chain, same thread and gray frame (stock cvtColor..count vs our kernels) {:>6.1f}x  (target >= 4x)\n",
                    f.vision_ratio_thread);
  os << fmt::format("  vision chain, stock vs ours in the paced pipeline (incl. 2 thread hops)      {:>6.1f}x\n",
                    f.vision_ratio_pipeline);
  os << fmt::format("  decoded frame -> result (stock cvtColor..count vs ours arrival -> plan)      {:>6.1f}x\n", f.e2e_ratio);
  os << fmt::format("  throughput, ours fast replay vs stock (both decode H.264)                   {:>6.1f}x\n", f.fps_ratio);
  os << fmt::format("  CPU per frame, stock vs ours fast replay                                   {:>6.1f}x\n", f.cpu_ratio);
  os << fmt::format("targets\n");
  os << fmt::format("  live RTP end to end p99 (arrival -> plan)    {:>10} us   (target <= 1000 us; paper {:.0f}-{:.0f} ms)\n",
                    fmt_us(f.live_p99_us), kPaperLowMs, kPaperHighMs);
  os << fmt::format("  live RTP + MAVLink p99 (arrival -> setpoint on the wire) {:>7} us   (target <= 2000 us; p50 {} us, "
                    "max {} us, {} setpoints sent, {} received by the stand-in autopilot)\n",
                    fmt_us(f.setpoint_p99_us), fmt_us(f.setpoint_p50_us), fmt_us(f.setpoint_max_us),
                    m.mavlink.result.control.link.setpoints_sent, m.mavlink_setpoints_received);
  os << fmt::format("  fast replay                                  {:>10.0f} f/s  (target >= 1500)\n", f.paths[0].fps());
  os << fmt::format("  fast replay / decoder alone, same file       {:>10.1f} %    (target >= 90%; {:.0f} of {:.0f} f/s)\n",
                    100.0 * f.decoder_share, f.paths[0].fps(), m.decoder.fps());
  os << fmt::format("  allocations per frame, steady state (ours)   {:>10}      (target 0)\n",
                    f.ours_new.is_null() ? std::string("n/a") : fmt::format("{:.2f}", f.ours_new.get<double>()));
  os << fmt::format("  one control step (mean, in-process)          {:>10.2f} us   (target <= 2 us)\n", m.control_us);
  os << fmt::format("sanity\n");
  os << fmt::format("  free sets, stock vs pipeline, same frame: fast replay {} mismatches / {} frames, paced {} / {}\n",
                    f.check_fast.mismatches, f.check_fast.compared, f.check_paced.mismatches, f.check_paced.compared);
  os << fmt::format("  stock counts vs our kernels on the stock gray image: {} mismatches / {} frames{}\n",
                    m.stock.kernel_mismatches, m.stock.frames.size(),
                    m.stock.first_mismatch.empty() ? "" : " (first: " + m.stock.first_mismatch + ")");

}

json bench_json(const BenchSettings& s, const Measured& m, const Figures& f) {
  const SceneSpec& spec = s.scene;
  json j;
  j["version"] = 1;
  j["quick"] = s.quick;
  j["scene"] = {{"width_px", spec.width_px}, {"height_px", spec.height_px}, {"fps", spec.fps}, {"frames", spec.frames},
                {"duration_s", s.duration_s}, {"seed", spec.seed}, {"obstacles", spec.obstacles}, {"codec", "h264"}};
  j["machine"] = {{"cores", std::thread::hardware_concurrency()}, {"load_avg_at_start", {m.load0[0], m.load0[1], m.load0[2]}}};
  j["paper_budget_ms"] = {kPaperLowMs, kPaperHighMs};
  j["encode_s"] = m.encode_s;
  json runs = json::object();
  for (const PathReport& r : f.paths) runs[r.key] = path_json(r);
  j["paths"] = runs;
  j["ratios"] = {{"vision_chain_p50_stock_over_ours_same_thread", f.vision_ratio_thread},
                 {"vision_chain_p50_stock_over_ours_paced", f.vision_ratio_pipeline},
                 {"result_p50_stock_vision_over_ours_paced_total", f.e2e_ratio},
                 {"throughput_ours_fast_over_stock", f.fps_ratio},
                 {"cpu_per_frame_stock_over_ours_fast", f.cpu_ratio},
                 {"throughput_ours_fast_over_decoder_alone", f.decoder_share}};
  j["decoder_alone"] = {{"frames", m.decoder.frames}, {"wall_s", m.decoder.wall_s}, {"cpu_s", m.decoder.cpu_s},
                        {"fps", m.decoder.fps()}, {"cpu_ms_per_frame", m.decoder.cpu_ms_per_frame()},
                        {"decoder", m.decoder.decoder},
                        {"max_threads_setting", s.runs.ingest.file_decoder_threads},
                        {"thread_type_setting", std::string(ingest::decoder_thread_type_name(s.runs.ingest.file_decoder_thread_type))},
                        {"max_threads", m.decoder.decoder_max_threads},
                        {"thread_type", m.decoder.decoder_thread_type}};
  j["control_step_us"] = m.control_us;
  {
    const pipeline::VehicleLinkReport& l = m.mavlink.result.control.link;
    j["mavlink"] = {{"arrival_to_setpoint_us", {{"p50", f.setpoint_p50_us}, {"p99", f.setpoint_p99_us},
                                                {"max", f.setpoint_max_us}, {"count", l.arrival_to_setpoint.count()}}},
                    {"frames", m.mavlink.result.frames_planned},
                    {"setpoints_sent", l.setpoints_sent},
                    {"setpoints_received", m.mavlink_setpoints_received},
                    {"link_state", l.final_state},
                    {"autopilot_mode", l.final_autopilot_mode}};
  }
  j["targets"] = json::array({target("vision chain p50 speed-up, same thread and frame", f.vision_ratio_thread, ">=", 4, "x"),
                              target("vision chain p50 speed-up, paced pipeline", f.vision_ratio_pipeline, ">=", 4, "x"),
                              target("live RTP end to end p99 (arrival -> plan)", f.live_p99_us, "<=", 1000, "us"),
                              target("live RTP + MAVLink p99 (arrival -> setpoint on the wire)", f.setpoint_p99_us,
                                     "<=", 2000, "us"),
                              target("fast replay throughput", f.paths[0].fps(), ">=", 1500, "frames/s"),
                              target("fast replay share of the decoder alone, same file", 100.0 * f.decoder_share,
                                     ">=", 90, "%"),
                              target("one control step (mean)", m.control_us, "<=", 2, "us")});
  if (!f.ours_new.is_null()) {
    j["targets"].push_back(target("operator new per frame, steady state", f.ours_new.get<double>(), "<=", 0, "allocs"));
  }
  j["allocations"] = m.allocs.is_null() ? json{{"note", m.alloc_note}} : m.allocs;
  j["sanity"] = {{"free_set_mismatches_fast_replay", f.check_fast.mismatches},
                 {"free_set_frames_compared_fast_replay", f.check_fast.compared},
                 {"free_set_mismatches_paced_replay", f.check_paced.mismatches},
                 {"free_set_frames_compared_paced_replay", f.check_paced.compared},
                 {"stock_vs_our_kernels_mismatches", m.stock.kernel_mismatches},
                 {"first_mismatch", f.check_fast.first.empty() ? m.stock.first_mismatch : f.check_fast.first}};
  j["files"] = {{"video", "bench.mkv"}, {"samples", "bench_samples.json"}, {"plot", "bench.png"},
                {"jsonl", {"frames_fast_replay.jsonl", "frames_paced_replay.jsonl", "frames_live_rtp.jsonl",
                           "frames_live_rtp_mavlink.jsonl"}}};
  return j;
}

void write_json(const std::filesystem::path& path, const json& j, int indent) {
  std::ofstream out(path);
  out << j.dump(indent) << "\n";
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

}  // namespace

bool run_bench(const BenchSettings& s, std::ostream& table) {
  const std::filesystem::path out(s.out_dir);
  const Measured m = measure(s, out);
  const Figures f = figures(m, s.scene);
  print_table(table, s, m, f);
  write_json(out / "bench.json", bench_json(s, m, f), 2);
  json samples = json::object();
  for (const PathReport& r : f.paths) {
    json series = json::object();
    for (const Series& st : r.stages) series[st.key] = st.us;
    samples[r.key] = series;
  }
  write_json(out / "bench_samples.json", samples, -1);
  step(9, "plot -> " + (out / "bench.png").string());
  if (s.plot) s.plot((out / "bench.json").string(), (out / "bench_samples.json").string(), (out / "bench.png").string());
  table.flush();
  const bool sane = f.check_fast.mismatches == 0 && m.stock.kernel_mismatches == 0;
  if (!sane) std::fprintf(stderr, "tgboa bench: sanity check failed: the stock path and ours disagree (see above)\n");
  return sane;
}

}  // namespace tgboa::bench
