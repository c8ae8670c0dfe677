#include "tgboa/pipeline/telemetry_writer.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "tgboa/core/clock.hpp"
#include "tgboa/flight/control_csv.hpp"

namespace tgboa::pipeline {

const char* to_string(FlightMode mode) noexcept {
  switch (mode) {
    case FlightMode::kWaiting: return "waiting";
    case FlightMode::kFlying: return "flying";
    case FlightMode::kHolding: return "holding";
    case FlightMode::kStale: return "stale";
    case FlightMode::kEscaping: return "escaping";
    case FlightMode::kFailsafe: return "failsafe";
  }
  return "unknown";
}

const char* to_string(EventRecord::Kind kind) noexcept {
  switch (kind) {
    case EventRecord::Kind::kReplan: return "replan";
    case EventRecord::Kind::kHold: return "hold";
    case EventRecord::Kind::kStale: return "stale";
    case EventRecord::Kind::kResumed: return "resumed";
    case EventRecord::Kind::kDiverged: return "diverged";
    case EventRecord::Kind::kEscape: return "escape";
    case EventRecord::Kind::kFailsafe: return "failsafe";
    case EventRecord::Kind::kLinkLost: return "vehicle_link_lost";
    case EventRecord::Kind::kLinkOk: return "vehicle_link_ok";
    case EventRecord::Kind::kEngaged: return "engaged";
    case EventRecord::Kind::kDisengaged: return "disengaged";
  }
  return "unknown";
}

bool TelemetryWriter::Producer::emit(const TelemetryRecord& record) noexcept {
  if (queue_->try_enqueue(token_, record)) return true;
  ++dropped_;
  dropped_total_->fetch_add(1, std::memory_order_relaxed);
  return false;
}

namespace {
std::FILE* open_output(const std::string& path) {
  if (path.empty()) return nullptr;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error(path + ": cannot open for writing (" + std::strerror(errno) + ")");
  return f;
}
}  // namespace

TelemetryWriter::TelemetryWriter(const TelemetryOutputs& outputs, std::size_t capacity)
    : outputs_(outputs), queue_(capacity) {
  jsonl_ = open_output(outputs_.jsonl_path);
  try {
    csv_ = open_output(outputs_.control_csv_path);
  } catch (...) {
    if (jsonl_) std::fclose(jsonl_);
    throw;
  }
  if (csv_) write(csv_, flight::kControlCsvHeader.data(), flight::kControlCsvHeader.size());
  line_.reserve(4096);
  agg_.events.reserve(TelemetryAggregates::kMaxEvents);  // the writer must not allocate per event either
}

TelemetryWriter::~TelemetryWriter() {
  if (thread_.joinable()) finish();
  if (jsonl_) std::fclose(jsonl_);
  if (csv_) std::fclose(csv_);
}

std::unique_ptr<TelemetryWriter::Producer> TelemetryWriter::make_producer() {
  return std::unique_ptr<Producer>(new Producer(queue_, dropped_));
}

void TelemetryWriter::start(std::function<std::string()> progress_extra) {
  progress_extra_ = std::move(progress_extra);
  last_progress_ns_ = core::monotonic_ns();
  thread_ = std::thread([this] { run(); });
}

void TelemetryWriter::finish() {
  finishing_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  agg_.records_dropped = dropped_.load(std::memory_order_relaxed);
  for (std::FILE** f : {&jsonl_, &csv_}) {
    if (*f == nullptr) continue;
    if (std::fflush(*f) != 0 || std::ferror(*f)) {
      ++agg_.write_errors;
      if (agg_.write_error_message.empty()) agg_.write_error_message = std::strerror(errno);
    }
    if (std::fclose(*f) != 0) ++agg_.write_errors;
    *f = nullptr;
  }
}

void TelemetryWriter::run() {
  constexpr std::size_t kBatch = 64;
  std::vector<TelemetryRecord> batch(kBatch);
  const auto period_ns = static_cast<std::int64_t>(outputs_.progress_period_s * 1e9);
  for (;;) {
    const bool finishing = finishing_.load(std::memory_order_acquire);
    const std::size_t n = queue_.wait_dequeue_bulk_timed(batch.begin(), kBatch, std::chrono::milliseconds(50));
    for (std::size_t i = 0; i < n; ++i) std::visit([this](const auto& r) { handle(r); }, batch[i]);
    if (outputs_.progress && core::monotonic_ns() - last_progress_ns_ >= period_ns) progress_line();
    // finishing was read before the dequeue: every record enqueued before
    // finish() was called has been seen once a dequeue after it comes back empty.
    if (finishing && n == 0) break;
  }
}

void TelemetryWriter::write(std::FILE* f, const char* data, std::size_t size) {
  if (f == nullptr || size == 0) return;
  if (std::fwrite(data, 1, size, f) != size) {
    ++agg_.write_errors;
    if (agg_.write_error_message.empty()) agg_.write_error_message = std::strerror(errno);
    std::clearerr(f);
  }
}

void TelemetryWriter::handle(const FrameRecord& r) {
  const FrameTimes& t = r.t;
  agg_.ingest.record_ns(t.ingested_ns - t.arrival_ns);
  agg_.binarize.record_ns(t.binarized_ns - t.ingested_ns);
  agg_.label.record_ns(t.labelled_ns - t.binarized_ns);
  agg_.correlate.record_ns(t.correlated_ns - t.labelled_ns);
  agg_.plan.record_ns(t.planned_ns - t.correlated_ns);
  agg_.total.record_ns(t.planned_ns - t.arrival_ns);
  window_total_.record_ns(t.planned_ns - t.arrival_ns);
  if (r.has_capture_time) agg_.capture_to_plan.record_ns(r.capture_to_plan_ns);
  if (agg_.frames == 0) agg_.first_arrival_ns = t.arrival_ns;
  agg_.last_arrival_ns = t.arrival_ns;
  ++agg_.frames;
  if (jsonl_ == nullptr) return;

  auto us = [](std::int64_t ns) { return static_cast<double>(ns) / 1e3; };
  line_.clear();
  auto out = std::back_inserter(line_);
  fmt::format_to(out, R"({{"seq":{},"pts_ns":{},"width":{},"height":{},"threshold":{},"objects":{},"free":[)", r.seq,
                 r.pts_ns, r.width_px, r.height_px, r.threshold, r.objects);
  bool first = true;
  for (int i = 0; i < r.region_count; ++i) {
    if ((r.free_bits[static_cast<std::size_t>(i / 64)] >> (i % 64)) & 1u) {
      fmt::format_to(out, "{}{}", first ? "" : ",", i + 1);
      first = false;
    }
  }
  fmt::format_to(out, R"(],"selected":)");
  if (r.selected > 0) {
    fmt::format_to(out, "{}", r.selected);
  } else {
    fmt::format_to(out, "null");
  }
  fmt::format_to(out, R"(,"flown":)");
  if (r.flown > 0) {
    fmt::format_to(out, "{}", r.flown);
  } else {
    fmt::format_to(out, "null");
  }
  fmt::format_to(out,
                 R"(,"switched":{},"latency_us":{{"ingest":{:.1f},"binarize":{:.1f},"label":{:.1f},"correlate":{:.1f},"plan":{:.1f},"total":{:.1f}}})",
                 r.switched, us(t.ingested_ns - t.arrival_ns), us(t.binarized_ns - t.ingested_ns),
                 us(t.labelled_ns - t.binarized_ns), us(t.correlated_ns - t.labelled_ns),
                 us(t.planned_ns - t.correlated_ns), us(t.planned_ns - t.arrival_ns));
  if (r.has_capture_time) {
    fmt::format_to(out, R"(,"capture_unix_ns":{},"capture_to_plan_us":{:.1f})", r.capture_unix_ns,
                   us(r.capture_to_plan_ns));
  }
  line_ += "}\n";
  write(jsonl_, line_.data(), line_.size());
}

void TelemetryWriter::handle(const ControlRecord& r) {
  ++agg_.control_records;
  if (csv_ == nullptr) return;
  line_.clear();
  flight::append_control_csv_row(line_, r);
  write(csv_, line_.data(), line_.size());
}

void TelemetryWriter::handle(const EventRecord& r) {
  if (r.kind == EventRecord::Kind::kReplan) ++agg_.replans;
  if (r.kind == EventRecord::Kind::kStale) ++agg_.stale_events;
  if (r.kind == EventRecord::Kind::kFailsafe) ++agg_.failsafe_events;
  if (r.kind == EventRecord::Kind::kEscape) ++agg_.escape_events;
  if (agg_.events.size() < TelemetryAggregates::kMaxEvents) agg_.events.push_back(r);
  // The link-health and safety events also go into the JSONL, between the
  // frames they separate (no frame records exist while the link is stale).
  // Replans and holds are already visible per frame (`flown`, `switched`).
  const bool link_event = r.kind == EventRecord::Kind::kStale || r.kind == EventRecord::Kind::kResumed ||
                          r.kind == EventRecord::Kind::kFailsafe || r.kind == EventRecord::Kind::kEscape ||
                          r.kind == EventRecord::Kind::kDiverged || r.kind == EventRecord::Kind::kLinkLost ||
                          r.kind == EventRecord::Kind::kLinkOk || r.kind == EventRecord::Kind::kEngaged ||
                          r.kind == EventRecord::Kind::kDisengaged;
  if (jsonl_ == nullptr || !link_event) return;
  line_.clear();
  fmt::format_to(std::back_inserter(line_), R"({{"event":"{}","t_s":{:.3f},"seq":{},"region":{},"p_m":[{:.4f},{:.4f},{:.4f}]}})"
                 "\n", to_string(r.kind), r.t_s, r.seq, r.region, r.p_m[0], r.p_m[1], r.p_m[2]);
  write(jsonl_, line_.data(), line_.size());
}

void TelemetryWriter::handle(const SetpointRecord& r) {
  ++agg_.setpoint_records;
  if (jsonl_ == nullptr) return;
  line_.clear();
  auto out = std::back_inserter(line_);
  fmt::format_to(out, R"({{"setpoint":{{"t_s":{:.4f},"plan_seq":)", r.t_s);
  if (r.has_plan) {
    fmt::format_to(out, "{}", r.plan_seq);
  } else {
    fmt::format_to(out, "null");
  }
  fmt::format_to(out,
                 R"(,"fresh":{},"hold":{},"type_mask":{},"p_ned_m":[{:.3f},{:.3f},{:.3f}],"v_ned_m_s":[{:.3f},{:.3f},{:.3f}],"yaw_rad":{:.4f},"region":{},"mode":"{}"}}}})"
                 "\n",
                 r.fresh_plan, r.hold, r.type_mask, r.p_ned_m[0], r.p_ned_m[1], r.p_ned_m[2], r.v_ned_m_s[0],
                 r.v_ned_m_s[1], r.v_ned_m_s[2], r.yaw_rad, r.region, to_string(r.mode));
  write(jsonl_, line_.data(), line_.size());
}

void TelemetryWriter::progress_line() {
  const std::int64_t now = core::monotonic_ns();
  const double dt_s = static_cast<double>(now - last_progress_ns_) / 1e9;
  const double fps = dt_s > 0 ? static_cast<double>(agg_.frames - last_progress_frames_) / dt_s : 0.0;
  std::string extra = progress_extra_ ? progress_extra_() : std::string();
  std::fprintf(stderr, "tgboa: frames %llu (%.1f fps)  total p50 %.0f us p99 %.0f us max %.0f us%s%s\n",
               static_cast<unsigned long long>(agg_.frames), fps, window_total_.percentile_us(0.5),
               window_total_.percentile_us(0.99), window_total_.max_us(), extra.empty() ? "" : "  ", extra.c_str());
  window_total_.reset();
  last_progress_ns_ = now;
  last_progress_frames_ = agg_.frames;
}

}  // namespace tgboa::pipeline
