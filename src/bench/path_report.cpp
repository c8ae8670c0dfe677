#include "tgboa/bench/path_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "tgboa/pipeline/run_summary.hpp"

namespace tgboa::bench {

using nlohmann::json;

void Series::add(double v) {
  us.push_back(v);
  hist.record_ns(static_cast<std::int64_t>(std::llround(v * 1e3)));
}

const Series& PathReport::stage(const std::string& k) const {
  for (const Series& s : stages) {
    if (s.key == k) return s;
  }
  throw std::logic_error("no stage " + k);
}

PathReport ours_report(const std::string& key, const std::string& title, const PipelineRun& run,
                       std::uint64_t expected) {
  PathReport r;
  r.key = key;
  r.title = title;
  r.stages = {{"ingest", "ingest (copy Y plane into a slot)", {}, {}},
              {"binarize", "binarize (histogram, Otsu)", {}, {}},
              {"label", "label (threshold+runs, union-find, stats)", {}, {}},
              {"correlate", "correlate (13 regions)", {}, {}},
              {"plan", "plan (select, trajectory, mailbox)", {}, {}},
              {"vision", "vision chain (binarize..correlate)", {}, {}},
              {"total", "end to end (arrival -> plan)", {}, {}}};
  Series capture{"capture_to_plan", "capture -> plan (sender stamp; incl. x264 encode)", {}, {}};
  for (const PipelineFrame& f : run.frames) {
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

PathReport stock_report(const StockRun& run, std::uint64_t expected) {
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
  for (const StockFrame& f : run.frames) {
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

FreeSetCheck compare_free_sets(const StockRun& stock, const PipelineRun& ours) {
  FreeSetCheck c;
  for (const PipelineFrame& f : ours.frames) {
    if (f.seq >= stock.frames.size()) continue;
    ++c.compared;
    if (stock.frames[f.seq].free != f.free) {
      if (c.mismatches++ == 0) c.first = fmt::format("frame {}", f.seq);
    }
  }
  return c;
}

std::string fmt_us(double us) {
  if (us >= 10000) return fmt::format("{:.1f}ms", us / 1e3);
  if (us >= 100) return fmt::format("{:.0f}", us);
  return fmt::format("{:.1f}", us);
}

void print_latency_block(std::ostream& os, const PathReport& r) {
  os << fmt::format("{}\n", r.title);
  for (const Series& s : r.stages) {
    os << fmt::format("  {:<48}{:>9}{:>9}{:>9}{:>9}\n", s.label, fmt_us(s.p(0.50)), fmt_us(s.p(0.99)),
                      fmt_us(s.p(0.999)), fmt_us(s.hist.max_us()));
  }
}

json path_json(const PathReport& r) {
  json stages = json::object();
  for (const Series& s : r.stages) {
    json j = pipeline::histogram_json(s.hist);
    j["label"] = s.label;
    stages[s.key] = j;
  }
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

}  // namespace tgboa::bench
