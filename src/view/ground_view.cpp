#include "tgboa/view/ground_view.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <exception>
#include <optional>
#include <string_view>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/printable.hpp"
#include "tgboa/ingest/ntp_time.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/view/view_overlay.hpp"

namespace tgboa::view {

namespace {
constexpr auto kReadyPollTimeout = std::chrono::milliseconds(20);  // bounds how long stop() waits for the thread to notice
constexpr std::int64_t kNotePeriodNs = 1'000'000'000;             // the link note changes at human pace

auto never_wait() {
  return [] { return false; };
}
}  // namespace

void GroundViewParams::validate() const {
  if (host.empty()) throw core::ConfigError("view.host", "must not be empty");
  if (port < 1 || port > 65535) throw core::ConfigError("view.port", "out of range [1, 65535]");
  if (fps < 1 || fps > 240) throw core::ConfigError("view.fps", "out of range [1, 240]");
  if (bitrate_kbps < 100 || bitrate_kbps > 200000) throw core::ConfigError("view.bitrate_kbps", "out of range [100, 200000]");
  if (key_int_frames < 1 || key_int_frames > 10000) throw core::ConfigError("view.key_int_frames", "out of range [1, 10000]");
  if (buffers < 1 || buffers > 64) throw core::ConfigError("view.buffers", "out of range [1, 64]");
  if (mtu_bytes < 256 || mtu_bytes > 65000) throw core::ConfigError("view.mtu_bytes", "out of range [256, 65000]");
}

void parse_view_url(const std::string& url, GroundViewParams& params) {
  constexpr std::string_view kScheme = "udpout://";
  const auto bad = [&url] {
    return core::ConfigError("", "bad view URL '" + core::printable(url, core::kQuoteMaxBytes) +
                                     "': expected udpout://HOST:PORT (the view only sends; QGroundControl listens on " +
                                     std::to_string(kDefaultViewPort) + ")");
  };
  if (std::string_view(url).substr(0, kScheme.size()) != kScheme) throw bad();
  // The host:port grammar is MAVLink's udpout (one parser for both flags);
  // the port may be left out for QGroundControl's default.
  std::string full = url;
  if (url.find(':', kScheme.size()) == std::string::npos) full += ":" + std::to_string(kDefaultViewPort);
  mavlink::LinkUrl parsed;
  try {
    parsed = mavlink::parse_link_url(full);
  } catch (const core::ConfigError&) {
    throw bad();
  }
  if (parsed.kind != mavlink::LinkUrl::Kind::kUdpOut || parsed.port == 0) throw bad();
  params.host = parsed.host;
  params.port = parsed.port;
}

GroundView::GroundView(const GroundViewParams& params, const vision::VisionParams& vision, int max_width_px,
                       int max_height_px, const pipeline::Vehicle* vehicle, std::unique_ptr<ViewSink> sink)
    : params_(params),
      vision_(vision),
      vehicle_(vehicle),
      sink_(std::move(sink)),
      buffers_(static_cast<std::size_t>(params.buffers > 0 ? params.buffers : 1)),
      free_(buffers_.size(), core::FullPolicy::kDropNewest),
      ready_(buffers_.size(), core::FullPolicy::kDropNewest),
      period_ns_(1'000'000'000LL / (params.fps > 0 ? params.fps : 1)) {
  params_.validate();
  if (!sink_) sink_ = make_rtp_view_sink(params_);
  for (BufferIndex i = 0; i < buffers_.size(); ++i) {
    // Sized (so written: the pages are faulted in) here, not at the plan
    // thread's first copies.
    buffers_[i].image.reshape(max_width_px, max_height_px);
    (void)free_.push(i, never_wait());
  }
}

GroundView::~GroundView() { stop(); }

void GroundView::start() {
  if (encoder_.joinable()) return;
  stopping_.store(false, std::memory_order_relaxed);
  encoder_ = std::thread([this] { encoder_loop(); });
}

void GroundView::stop() {
  if (!encoder_.joinable()) return;
  stopping_.store(true, std::memory_order_release);
  encoder_.join();
}

void GroundView::on_frame_image(const pipeline::FrameRecord& record, const core::GrayView& gray) {
  offered_.fetch_add(1, std::memory_order_relaxed);
  if (failed_.load(std::memory_order_relaxed) || gray.empty()) return;
  // planned_ns is the plan thread's own clock read for this frame: the gate
  // costs no extra clock read, and follows wall time in replay too, so a
  // fast replay is encoded at the view's rate, not the replay's.
  const std::int64_t now_ns = record.t.planned_ns;
  if (now_ns < next_due_ns_) {
    skipped_rate_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  BufferIndex idx = 0;
  if (!free_.try_pop(idx)) {
    // The cadence stays put: the next frame is due too, may find a buffer, and is newer.
    dropped_busy_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  // Keep the cadence while frames come on time; after a gap, restart it.
  next_due_ns_ = now_ns - next_due_ns_ < period_ns_ ? next_due_ns_ + period_ns_ : now_ns + period_ns_;
  Buffer& b = buffers_[idx];
  b.image.reshape(gray.width_px, gray.height_px);  // within the reserve: no allocation
  const auto row_bytes = static_cast<std::size_t>(gray.width_px);
  for (int y = 0; y < gray.height_px; ++y) std::memcpy(b.image.row(y), gray.row(y), row_bytes);
  b.record = record;
  (void)ready_.push(idx, never_wait());  // cannot be full: it holds every buffer
}

GroundViewCounters GroundView::counters() const noexcept {
  GroundViewCounters c;
  c.offered = offered_.load(std::memory_order_relaxed);
  c.skipped_rate = skipped_rate_.load(std::memory_order_relaxed);
  c.dropped_busy = dropped_busy_.load(std::memory_order_relaxed);
  c.sent = sent_.load(std::memory_order_relaxed);
  c.encoder_errors = encoder_errors_.load(std::memory_order_relaxed);
  return c;
}

std::string GroundView::describe() const { return fmt::format("udpout://{}:{}", params_.host, params_.port); }

void GroundView::fail(const char* what) noexcept {
  encoder_errors_.fetch_add(1, std::memory_order_relaxed);
  if (failed_.exchange(true, std::memory_order_relaxed)) return;
  try {
    error_ = what;
  } catch (...) {
    // Out of memory for the message: the counter still says it failed.
  }
}

void GroundView::encoder_loop() noexcept {
  struct State {
    std::optional<vision::RegionGrid> grid;
    bool sink_open = false;
    std::int64_t first_planned_ns = -1;
    std::string note;
    std::int64_t note_due_ns = 0;
  } st;
  const auto encode_one = [&](Buffer& b) {
    const int w = b.image.width_px();
    const int h = b.image.height_px();
    if (!st.grid || st.grid->width_px() != w || st.grid->height_px() != h) {
      // A new frame size: a new grid and a new stream (the encoder's caps are fixed).
      if (st.sink_open) {
        st.sink_open = false;
        const ingest::Status s = sink_->finish();
        if (!s.ok) throw std::runtime_error(s.message);
      }
      st.grid.emplace(w, h, vision_.grid_rows, vision_.grid_cols);
      sink_->open(w, h);
      st.sink_open = true;
    }
    ViewAnnotation a = annotation_of(b.record);
    if (vehicle_ != nullptr) {
      a.has_mode = true;
      a.mode = vehicle_->feedback().latest().mode;
      if (b.record.t.planned_ns >= st.note_due_ns) {
        st.note = vehicle_->progress_note();
        st.note_due_ns = b.record.t.planned_ns + kNotePeriodNs;
      }
      a.note = st.note;
    }
    cv::Mat canvas(h, w, CV_8UC1, b.image.data());
    draw_view_overlay(canvas, *st.grid, a);
    if (st.first_planned_ns < 0) st.first_planned_ns = b.record.t.planned_ns;
    const std::int64_t pts_ns = b.record.t.planned_ns - st.first_planned_ns;
    const std::int64_t capture_ntp_ns = b.record.has_capture_time ? ingest::unix_to_ntp_ns(b.record.capture_unix_ns) : -1;
    if (!sink_->push(b.image.view(), pts_ns, capture_ntp_ns)) throw std::runtime_error("the sink refused a frame");
    sent_.fetch_add(1, std::memory_order_relaxed);
  };

  for (;;) {
    BufferIndex idx = 0;
    // Read the flag before popping: a frame queued before stop() is then
    // still found by this pop or a later one.
    const bool stopping = stopping_.load(std::memory_order_acquire);
    if (!ready_.pop(idx, kReadyPollTimeout)) {
      if (stopping) break;
      continue;
    }
    if (!failed_.load(std::memory_order_relaxed)) {
      try {
        encode_one(buffers_[idx]);
      } catch (const std::exception& e) {
        fail(e.what());
      } catch (...) {
        fail("non-standard exception");
      }
    }
    (void)free_.push(idx, never_wait());  // cannot be full: it holds every buffer
  }
  if (st.sink_open) {
    try {
      const ingest::Status s = sink_->finish();
      if (!s.ok) fail(s.message.c_str());
    } catch (const std::exception& e) {
      fail(e.what());
    } catch (...) {
      fail("non-standard exception");
    }
  }
}

}  // namespace tgboa::view
