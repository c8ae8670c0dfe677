#include "tgboa/ingest/video_source.hpp"

#include <gst/app/gstappsink.h>
#include <gst/rtp/rtp.h>
#include <gst/video/video.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <utility>
#include <vector>

#include "gst_support.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/key_file.hpp"

namespace tgboa::ingest {

using detail::make_element;
using detail::message_text;

namespace {

// Planar or semi-planar 8-bit formats whose first plane is the luma we want:
// the decoders' native outputs, so no conversion happens for them.
constexpr const char* kYPlaneCaps =
    "video/x-raw, format=(string){ I420, YV12, NV12, NV21, Y41B, Y42B, Y444, NV16, NV61, NV24, GRAY8 }";

std::int64_t monotonic_now_ns() noexcept {
  // steady_clock is CLOCK_MONOTONIC with libstdc++ on Linux.
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string codec_name(Codec codec) { return codec == Codec::kH264 ? "h264" : "jpeg"; }

// Whether an H.264 RTP payload (RFC 6184) opens a key frame the decoder can
// start from: an SPS as a single NAL unit, as the first unit of a STAP-A, or
// as the first fragment of an FU-A. Senders configured as pipelines/README.md
// says (config-interval=-1) put one in front of every IDR; the decoder cannot
// start without one anyway, since the receiver's caps carry no
// sprop-parameter-sets.
bool opens_h264_key_frame(const guint8* payload, guint size_bytes) noexcept {
  constexpr guint8 kSps = 7;
  constexpr guint8 kStapA = 24;
  constexpr guint8 kFuA = 28;
  if (size_bytes < 1 || (payload[0] & 0x80) != 0) return false;  // forbidden_zero_bit set: not H.264
  const guint8 type = payload[0] & 0x1f;
  if (type == kSps) return true;
  if (type == kStapA) return size_bytes >= 4 && (payload[3] & 0x1f) == kSps;
  if (type == kFuA) return size_bytes >= 2 && (payload[1] & 0x80) != 0 && (payload[1] & 0x1f) == kSps;
  return false;
}

template <class E, std::size_t N>
const char* choice_name(const std::array<core::Choice<E>, N>& choices, E value) noexcept {
  for (const auto& c : choices) {
    if (c.value == value) return c.name.data();  // the tables' names are literals: NUL-terminated
  }
  return "";
}

// libsrtp's replay database (srtp_rdbx_t) as seen from outside: the highest
// authenticated packet index (ROC << 16 | seq) of one SSRC and a bitmap of
// the window below it. Updated only with packets srtpdec authenticated, in
// its order, so it says what libsrtp's own check would say about the next
// packet: srtp_rdbx_estimate_index, srtp_rdbx_check and srtp_rdbx_add_index
// of libsrtp 2 reimplemented over a slice of a preallocated bit array.
class SrtpReplayView {
 public:
  // libsrtp rounds the window up to whole 32-bit words (bitvector_alloc).
  static int window_bits(int replay_window) noexcept { return (replay_window + 31) / 32 * 32; }

  void attach(std::uint32_t* words, int bits) noexcept {
    words_ = words;
    bits_ = bits;
  }
  void reset(guint32 ssrc) noexcept {
    ssrc_ = ssrc;
    index_ = 0;
    std::fill(words_, words_ + bits_ / 32, 0U);
  }
  [[nodiscard]] guint32 ssrc() const noexcept { return ssrc_; }

  // libsrtp: a packet at or below the window, or one already in it, fails
  // with replay_old / replay_fail before its tag is checked.
  [[nodiscard]] bool is_replay(guint16 seq) const noexcept {
    std::uint64_t guess = 0;
    const std::int64_t delta = estimate(seq, &guess);
    if (delta > 0) return false;
    if (bits_ - 1 + delta < 0) return true;
    return bit(guess);
  }

  void add(guint16 seq) noexcept {
    std::uint64_t guess = 0;
    const std::int64_t delta = estimate(seq, &guess);
    if (delta > 0) {
      if (delta >= bits_) {
        std::fill(words_, words_ + bits_ / 32, 0U);
      } else {
        for (std::int64_t i = 1; i <= delta; ++i) clear(index_ + static_cast<std::uint64_t>(i));
      }
      index_ = guess;
      set(guess);
    } else if (bits_ - 1 + delta >= 0) {
      set(guess);
    }
  }

 private:
  // srtp_rdbx_estimate_index / srtp_index_guess: the packet's index from its
  // 16-bit sequence number and the highest index, and its distance above it.
  std::int64_t estimate(guint16 seq, std::uint64_t* guess) const noexcept {
    constexpr std::int64_t kMedian = 1 << 15;
    constexpr std::int64_t kMax = 1 << 16;
    const auto s = static_cast<std::int64_t>(seq);
    if (index_ <= static_cast<std::uint64_t>(kMedian)) {
      *guess = static_cast<std::uint64_t>(s);
      return s - static_cast<std::int64_t>(index_);
    }
    const std::uint64_t roc = index_ >> 16;
    const auto local = static_cast<std::int64_t>(index_ & 0xffff);
    std::uint64_t guess_roc = roc;
    std::int64_t delta = s - local;
    if (local < kMedian) {
      if (s - local > kMedian) {
        guess_roc = roc - 1;
        delta = s - local - kMax;
      }
    } else if (local - kMedian > s) {
      guess_roc = roc + 1;
      delta = s - local + kMax;
    }
    *guess = (guess_roc << 16) | static_cast<std::uint64_t>(seq);
    return delta;
  }
  [[nodiscard]] bool bit(std::uint64_t index) const noexcept {
    const std::uint64_t i = index % static_cast<std::uint64_t>(bits_);
    return ((words_[i / 32] >> (i % 32)) & 1U) != 0;
  }
  void set(std::uint64_t index) noexcept {
    const std::uint64_t i = index % static_cast<std::uint64_t>(bits_);
    words_[i / 32] |= 1U << (i % 32);
  }
  void clear(std::uint64_t index) noexcept {
    const std::uint64_t i = index % static_cast<std::uint64_t>(bits_);
    words_[i / 32] &= ~(1U << (i % 32));
  }

  std::uint32_t* words_ = nullptr;
  int bits_ = 0;
  guint32 ssrc_ = 0;
  std::uint64_t index_ = 0;
};

}  // namespace

struct VideoSource::Impl {
  enum class Kind { kRtp, kFile, kTestPattern };
  int loops = 1;  // files: plays per run() (seek back at the end)

  Kind kind = Kind::kRtp;
  IngestParams params;
  std::string description;
  GstElement* pipeline = nullptr;      // owned
  GstBus* bus = nullptr;               // owned
  GstCaps* ntp_caps = nullptr;         // owned: timestamp/x-ntp, looked up per frame without allocating
  GstElement* appsink = nullptr;       // owned by pipeline
  GstElement* jitterbuffer = nullptr;  // owned by pipeline; null unless RTP
  GstElement* convert_sink = nullptr;  // file: where decodebin's video pad links (owned by pipeline)

  std::atomic<bool> video_linked{false};  // file: decodebin exposed a video stream we linked
  std::atomic<bool> stop_requested{false};
  std::atomic<bool> running{false};

  // Counters: written by the ingest thread (and the appsink probe in the
  // streaming thread), read by stats() from any thread. Relaxed: each is an
  // independent count, no ordering with the frame data is implied.
  std::atomic<std::uint64_t> frames_pulled{0};
  std::atomic<std::uint64_t> frames_reached_sink{0};
  std::atomic<std::uint64_t> frames_dropped_at_sink{0};
  std::atomic<std::uint64_t> frames_discarded_damaged{0};
  std::atomic<std::uint64_t> caps_changes{0};
  std::atomic<std::uint64_t> bus_errors{0};
  std::atomic<std::uint64_t> warnings{0};
  std::atomic<std::uint64_t> decoder_warnings{0};
  std::atomic<std::uint64_t> qos_events{0};
  std::atomic<std::uint64_t> frames_with_capture_time{0};
  std::atomic<std::uint64_t> rtp_invalid{0};
  std::atomic<std::uint64_t> rtp_foreign{0};
  std::atomic<std::uint64_t> ssrc_changes{0};
  std::atomic<int> width_px{0};
  std::atomic<int> height_px{0};
  // The jitter buffer's counters as of the end of the last run().
  std::atomic<std::uint64_t> rtp_pushed{0};
  std::atomic<std::uint64_t> rtp_lost{0};
  std::atomic<std::uint64_t> rtp_late{0};
  std::atomic<std::uint64_t> rtp_duplicate{0};
  std::atomic<std::uint64_t> rtp_jitter_ns{0};

  // Text is written only when caps change or a warning arrives (rare), so a
  // mutex here never touches the per-frame path.
  mutable std::mutex text_mutex;
  std::string caps_text;
  std::string last_warning;

  // udpsrc's streaming thread only (the RTP gate).
  guint expected_pt = 0;
  bool ssrc_locked = false;
  guint32 ssrc = 0;
  guint32 candidate_ssrc = 0;
  int candidate_packets = 0;
  std::int64_t locked_seen_ns = 0;       // last packet of the locked SSRC
  int locked_since_candidate = 0;        // packets of the locked SSRC since the candidate appeared
  bool passed_unlocked = false;          // JPEG: packets passed before the first lock
  bool mixed_unlocked = false;           // JPEG: ... and they came from more than one SSRC

  // Damaged-frame filter (drop_damaged_frames). Written by the jitter
  // buffer's streaming thread, which also runs the depayloader, decoder and
  // appsink probe; flushes reach it from udpsrc's thread while that task is
  // stopped, a handoff through GLib that TSan cannot see, hence the atomics.
  std::atomic<std::uint64_t> loss_marks{0};  // lost-packet events and sequence gaps seen
  std::atomic<int> last_seq{-1};             // last sequence number out of the jitter buffer; -1 after a flush
  std::uint64_t loss_marks_seen = 0;         // decoder-input probe only
  bool waiting_for_intact_key = false;       // decoder-input probe only

  // SRTP (srtp_key_file set): srtpdec between udpsrc and the RTP gate.
  // srtpdec says nothing about what it drops, so three callbacks in udpsrc's
  // streaming thread account for every packet (docs/ingest.md, SRTP):
  // srtp_arrived on its rtp_sink pad marks a packet pending, srtp_passed on
  // its rtp_src pad (synchronously inside srtpdec's chain) marks it
  // authenticated, and a packet still pending when the next one arrives (or
  // after the pipeline stopped) was dropped.
  GstElement* srtpdec = nullptr;      // owned by pipeline; null without SRTP
  GstCaps* srtp_key_caps = nullptr;   // owned: what request-key answers, built once at open
  std::atomic<std::uint64_t> srtp_packets{0};
  std::atomic<std::uint64_t> srtp_auth_failures{0};
  std::atomic<std::uint64_t> srtp_replays{0};
  std::atomic<std::uint64_t> srtp_streams_refused{0};
  // What the pending packet counts as if srtpdec drops it. Atomic because
  // run()'s teardown settles the last one after the streaming thread stopped.
  enum Pending : int { kNothingPending = 0, kPendingAuthFailure, kPendingReplay };
  std::atomic<int> srtp_pending{kNothingPending};
  std::atomic<bool> srtp_pending_refused{false};  // request-key refused the pending packet's SSRC
  // Streaming thread only (and run() between runs). Sized at open: nothing
  // is allocated per packet.
  std::vector<std::uint32_t> srtp_window_words;
  std::vector<SrtpReplayView> srtp_windows;  // SSRCs with authenticated packets, at most srtp_max_streams
  std::size_t srtp_windows_used = 0;
  int srtp_live_streams = 0;               // crypto contexts srtpdec holds (granted, not evicted)
  bool srtp_pending_granted = false;       // request-key made a context for the pending packet
  guint32 srtp_granted_ssrc = 0;
  bool srtp_pending_has_seq = false;       // the pending packet parses as RTP (not RTCP-typed, not junk)
  guint32 srtp_pending_ssrc = 0;
  guint16 srtp_pending_seq = 0;

  // Ingest thread only.
  GstCaps* current_caps = nullptr;  // owned ref
  GstVideoInfo info{};
  bool info_valid = false;

  Impl() {
    detail::ensure_gst_init();
    ntp_caps = gst_caps_new_empty_simple("timestamp/x-ntp");
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (pipeline != nullptr) {
      gst_element_set_state(pipeline, GST_STATE_NULL);
      gst_object_unref(pipeline);
    }
    if (bus != nullptr) gst_object_unref(bus);
    if (current_caps != nullptr) gst_caps_unref(current_caps);
    if (ntp_caps != nullptr) gst_caps_unref(ntp_caps);
    if (srtp_key_caps != nullptr) gst_caps_unref(srtp_key_caps);
  }

  void create_pipeline() {
    pipeline = gst_pipeline_new("ingest");
    bus = detail::pipeline_bus(pipeline);
  }

  // The pipeline owns the element from here on, so a later throw leaks nothing.
  GstElement* add(const char* factory, const char* name) {
    GstElement* element = make_element(factory, name);
    gst_bin_add(GST_BIN(pipeline), element);
    return element;
  }

  // Links each element to the next; a null element links nothing to its successor.
  void link_chain(std::initializer_list<GstElement*> chain) const {
    GstElement* previous = nullptr;
    for (GstElement* e : chain) {
      if (previous != nullptr && !gst_element_link(previous, e)) {
        throw core::ConfigError("ingest", description + ": cannot link " + GST_OBJECT_NAME(previous) + " to " +
                                              GST_OBJECT_NAME(e) + " (incompatible formats)");
      }
      previous = e;
    }
  }

  GstElement* add_appsink(bool live, bool sync) {
    appsink = add("appsink", "sink");
    GstCaps* caps = gst_caps_from_string(kYPlaneCaps);
    // Live: a slow consumer loses the oldest frame, never builds a backlog.
    // Replay: the decoder blocks, so every frame is processed.
    g_object_set(appsink, "caps", caps, "max-buffers", static_cast<guint>(params.appsink_max_buffers), "drop",
                 live ? TRUE : FALSE, "sync", sync ? TRUE : FALSE, "emit-signals", FALSE, "enable-last-sample", FALSE,
                 "qos", FALSE, nullptr);
    gst_caps_unref(caps);
    GstPad* pad = gst_element_get_static_pad(appsink, "sink");
    gst_pad_add_probe(pad, GST_PAD_PROBE_TYPE_BUFFER, &Impl::count_arrival, this, nullptr);
    gst_object_unref(pad);
    return appsink;
  }

  // Streaming thread: counts decoded frames arriving at the appsink, so drops
  // inside the appsink (not a property in 1.22) can be derived.
  static GstPadProbeReturn count_arrival(GstPad*, GstPadProbeInfo* info, gpointer user) noexcept {
    detail::tsan_release(GST_PAD_PROBE_INFO_BUFFER(info));
    static_cast<Impl*>(user)->frames_reached_sink.fetch_add(1, std::memory_order_relaxed);
    return GST_PAD_PROBE_OK;
  }

  // The jitter buffer's streaming thread, on the decoder's input (whole
  // access units, flagged delta or key by the parser): with
  // drop_damaged_frames, withholds what a packet loss may have damaged.
  // libav conceals a missing slice without flagging the frame, and a
  // concealed frame can show an obstacle where there is none or hide one
  // (docs/ingest.md, drop_damaged_frames, gives the measured rate). An
  // access unit is suspect when a loss was marked since the previous one,
  // and so is every one after it until a key frame with no new mark: the
  // decoder restarts from an intact key frame and nothing decoded from damaged
  // references reaches the detector. Marks are taken on the way out of the
  // jitter buffer, ahead of the parser, so a loss early in the next access
  // unit can condemn this one too: it errs towards discarding.
  static GstPadProbeReturn hold_back_damaged(GstPad*, GstPadProbeInfo* info, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
    if (buffer == nullptr) return GST_PAD_PROBE_OK;
    const std::uint64_t marks = self->loss_marks.load(std::memory_order_relaxed);
    const bool fresh_loss = marks != self->loss_marks_seen;
    self->loss_marks_seen = marks;
    if (fresh_loss) self->waiting_for_intact_key = true;
    if (!self->waiting_for_intact_key) return GST_PAD_PROBE_OK;
    const bool key = !GST_BUFFER_FLAG_IS_SET(buffer, GST_BUFFER_FLAG_DELTA_UNIT);
    if (key && !fresh_loss) {
      self->waiting_for_intact_key = false;
      return GST_PAD_PROBE_OK;
    }
    self->frames_discarded_damaged.fetch_add(1, std::memory_order_relaxed);
    return GST_PAD_PROBE_DROP;
  }

  // The jitter buffer's streaming thread: marks every loss on the way out of
  // the jitter buffer, in stream order, before the frames it damaged are
  // decoded: its lost-packet events (jitter_do_lost) and any gap in the
  // sequence numbers (a packet dropped as too late, or do-lost off). A flush
  // (the RTP gate switching SSRC) restarts the numbering. Never allocates.
  static GstPadProbeReturn mark_losses(GstPad*, GstPadProbeInfo* info, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    if ((GST_PAD_PROBE_INFO_TYPE(info) & GST_PAD_PROBE_TYPE_BUFFER) != 0) {
      GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
      GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
      if (buffer == nullptr || !gst_rtp_buffer_map(buffer, GST_MAP_READ, &rtp)) return GST_PAD_PROBE_OK;
      const int seq = gst_rtp_buffer_get_seq(&rtp);
      gst_rtp_buffer_unmap(&rtp);
      const int last = self->last_seq.exchange(seq, std::memory_order_relaxed);
      if (last >= 0 && seq != ((last + 1) & 0xffff)) self->loss_marks.fetch_add(1, std::memory_order_relaxed);
      return GST_PAD_PROBE_OK;
    }
    GstEvent* event = GST_PAD_PROBE_INFO_EVENT(info);
    if (event == nullptr) return GST_PAD_PROBE_OK;
    if (GST_EVENT_TYPE(event) == GST_EVENT_FLUSH_STOP) {
      self->last_seq.store(-1, std::memory_order_relaxed);
    } else if (GST_EVENT_TYPE(event) == GST_EVENT_CUSTOM_DOWNSTREAM &&
               gst_event_has_name(event, "GstRTPPacketLost")) {
      self->loss_marks.fetch_add(1, std::memory_order_relaxed);
    }
    return GST_PAD_PROBE_OK;
  }

  // udpsrc's streaming thread: drops datagrams that are not RTP of our
  // payload type and packets of any SSRC but the stream's, so stray or
  // forged traffic on the port cannot reset the jitter buffer's sequence
  // state. Which SSRC is the stream's:
  // - H.264: the first SSRC whose packet opens a key frame (an SPS, see
  //   opens_h264_key_frame); packets before it are dropped, as the decoder
  //   could not use them. A stray sender that starts first without key
  //   frames therefore never holds the stream, and the lock starts exactly
  //   at a decodable frame.
  // - JPEG (every frame decodable): the first SSRC with kSsrcLockPackets
  //   consecutive packets; until then every valid packet passes.
  // Another SSRC takes over (a sender restarted with a new one) once the
  // locked one has been silent for kSsrcSwitchSilenceNs or is outnumbered
  // four to one over 64 packets, so a second, sparser sender cannot take the
  // stream over; for H.264 the switch then waits for the newcomer's next
  // key frame and happens on it. Never allocates, never throws.
  static GstPadProbeReturn gate_rtp(GstPad* pad, GstPadProbeInfo* info, gpointer user) noexcept {
    constexpr int kSsrcLockPackets = 3;
    constexpr std::int64_t kSsrcSwitchSilenceNs = 200'000'000;
    auto* self = static_cast<Impl*>(user);
    GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
    GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
    if (buffer == nullptr || !gst_rtp_buffer_map(buffer, GST_MAP_READ, &rtp)) {
      self->rtp_invalid.fetch_add(1, std::memory_order_relaxed);
      return GST_PAD_PROBE_DROP;
    }
    const guint pt = gst_rtp_buffer_get_payload_type(&rtp);
    const guint32 packet_ssrc = gst_rtp_buffer_get_ssrc(&rtp);
    const bool h264 = self->params.codec == Codec::kH264;
    const auto* payload = static_cast<const guint8*>(gst_rtp_buffer_get_payload(&rtp));
    const bool key_frame_start = h264 && opens_h264_key_frame(payload, gst_rtp_buffer_get_payload_len(&rtp));
    gst_rtp_buffer_unmap(&rtp);
    if (pt != self->expected_pt) {
      self->rtp_foreign.fetch_add(1, std::memory_order_relaxed);
      return GST_PAD_PROBE_DROP;
    }
    const std::int64_t now_ns = monotonic_now_ns();
    if (self->ssrc_locked && packet_ssrc == self->ssrc) {
      self->locked_seen_ns = now_ns;
      ++self->locked_since_candidate;
      return GST_PAD_PROBE_OK;
    }
    if (packet_ssrc == self->candidate_ssrc && self->candidate_packets > 0) {
      ++self->candidate_packets;
    } else {
      self->candidate_ssrc = packet_ssrc;
      self->candidate_packets = 1;
      self->locked_since_candidate = 0;
    }
    const bool locked_silent = now_ns - self->locked_seen_ns >= kSsrcSwitchSilenceNs;
    const bool outnumbers =
        self->candidate_packets >= 64 && self->candidate_packets > 4 * self->locked_since_candidate;
    const bool may_take = !self->ssrc_locked || locked_silent || outnumbers;
    const bool take = may_take && (h264 ? key_frame_start : self->candidate_packets >= kSsrcLockPackets);
    if (take) {
      if (self->ssrc_locked || self->mixed_unlocked) {
        // A restarted sender has new random sequence numbers and timestamps:
        // the jitter buffer would take them for a huge gap or for late
        // packets. Flushing downstream resets it (and the depayloader and
        // decoder) so the new stream starts cleanly.
        if (self->ssrc_locked) self->ssrc_changes.fetch_add(1, std::memory_order_relaxed);
        GstEvent* segment = gst_pad_get_sticky_event(pad, GST_EVENT_SEGMENT, 0);
        gst_pad_push_event(pad, gst_event_new_flush_start());
        gst_pad_push_event(pad, gst_event_new_flush_stop(FALSE));
        if (segment != nullptr) gst_pad_push_event(pad, segment);
      }
      self->ssrc_locked = true;
      self->ssrc = packet_ssrc;
      self->locked_seen_ns = now_ns;
      self->candidate_packets = 0;
      self->locked_since_candidate = 0;
      return GST_PAD_PROBE_OK;
    }
    if (!self->ssrc_locked && !h264) {
      // JPEG before the first lock: the start of the stream is never dropped.
      // Another SSRC's packets may get in too; locking flushes them out.
      if (self->candidate_packets == 1 && self->passed_unlocked) self->mixed_unlocked = true;
      self->passed_unlocked = true;
      return GST_PAD_PROBE_OK;
    }
    self->rtp_foreign.fetch_add(1, std::memory_order_relaxed);
    return GST_PAD_PROBE_DROP;
  }

  // The authenticated packets' replay view of `ssrc`, or null before its first.
  SrtpReplayView* srtp_window_of(guint32 packet_ssrc) noexcept {
    for (std::size_t i = 0; i < srtp_windows_used; ++i) {
      if (srtp_windows[i].ssrc() == packet_ssrc) return &srtp_windows[i];
    }
    return nullptr;
  }

  // Counts a packet srtpdec dropped (still pending when the next one arrives,
  // or after the pipeline stopped). In the streaming thread (`evict`) a
  // context request-key granted to a packet that failed, for an SSRC that
  // never authenticated one, is removed again: forged SSRCs then hold no
  // context, so a flood of them cannot use up srtp_max_streams and lock out
  // a keyed sender that restarts with a new SSRC. This runs outside
  // srtpdec's chain (before the next packet enters it), under srtpdec's
  // object lock as its own callers of the stream table hold it.
  void settle_srtp_pending(bool evict) noexcept {
    const int pending = srtp_pending.exchange(kNothingPending, std::memory_order_relaxed);
    if (pending == kNothingPending) return;
    if (srtp_pending_refused.load(std::memory_order_relaxed)) {
      srtp_streams_refused.fetch_add(1, std::memory_order_relaxed);
    } else if (pending == kPendingReplay) {
      srtp_replays.fetch_add(1, std::memory_order_relaxed);
    } else {
      srtp_auth_failures.fetch_add(1, std::memory_order_relaxed);
    }
    if (evict && srtp_pending_granted && srtp_window_of(srtp_granted_ssrc) == nullptr) {
      GST_OBJECT_LOCK(srtpdec);
      g_signal_emit_by_name(srtpdec, "remove-key", srtp_granted_ssrc);
      GST_OBJECT_UNLOCK(srtpdec);
      --srtp_live_streams;
    }
    srtp_pending_granted = false;
  }

  // udpsrc's streaming thread, srtpdec's rtp_sink pad: settles the previous
  // packet and records this one as pending, with what it will count as if
  // dropped. libsrtp checks the replay window before the tag, so a packet
  // of an SSRC with authenticated packets whose index the window already
  // holds or has passed is a replay whatever its tag; anything else dropped
  // failed authentication (non-RTP junk and RTCP-typed packets included).
  // Never allocates, never throws.
  static GstPadProbeReturn srtp_arrived(GstPad*, GstPadProbeInfo* info, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    detail::tsan_acquire(&self->srtp_windows);
    self->settle_srtp_pending(/*evict=*/true);
    self->srtp_packets.fetch_add(1, std::memory_order_relaxed);
    GstBuffer* buffer = GST_PAD_PROBE_INFO_BUFFER(info);
    GstRTPBuffer rtp = GST_RTP_BUFFER_INIT;
    Pending kind = kPendingAuthFailure;
    self->srtp_pending_has_seq = false;
    // As srtpdec parses it: padding skipped (it is encrypted), payload types
    // 64-80 taken as RTCP.
    const auto flags = static_cast<GstMapFlags>(static_cast<unsigned>(GST_MAP_READ) |
                                                static_cast<unsigned>(GST_RTP_BUFFER_MAP_FLAG_SKIP_PADDING));
    if (buffer != nullptr && gst_rtp_buffer_map(buffer, flags, &rtp)) {
      const guint pt = gst_rtp_buffer_get_payload_type(&rtp);
      if (pt < 64 || pt > 80) {
        self->srtp_pending_has_seq = true;
        self->srtp_pending_ssrc = gst_rtp_buffer_get_ssrc(&rtp);
        self->srtp_pending_seq = gst_rtp_buffer_get_seq(&rtp);
        const SrtpReplayView* window = self->srtp_window_of(self->srtp_pending_ssrc);
        if (window != nullptr && window->is_replay(self->srtp_pending_seq)) kind = kPendingReplay;
      }
      gst_rtp_buffer_unmap(&rtp);
    }
    self->srtp_pending_refused.store(false, std::memory_order_relaxed);
    self->srtp_pending_granted = false;
    self->srtp_pending.store(kind, std::memory_order_relaxed);
    detail::tsan_release(&self->srtp_windows);
    return GST_PAD_PROBE_OK;
  }

  // udpsrc's streaming thread, srtpdec's rtp_src pad (inside its chain): the
  // pending packet authenticated; its index enters the SSRC's replay view.
  // Then the RTP gate, which can only judge decrypted payloads. Never
  // allocates, never throws.
  static GstPadProbeReturn srtp_passed(GstPad* pad, GstPadProbeInfo* info, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    detail::tsan_acquire(&self->srtp_windows);
    if (self->srtp_pending.exchange(kNothingPending, std::memory_order_relaxed) != kNothingPending &&
        self->srtp_pending_has_seq) {
      SrtpReplayView* window = self->srtp_window_of(self->srtp_pending_ssrc);
      // At most srtp_max_streams SSRCs can authenticate (one context each),
      // so the table never overflows; the bound is kept anyway.
      if (window == nullptr && self->srtp_windows_used < self->srtp_windows.size()) {
        window = &self->srtp_windows[self->srtp_windows_used++];
        window->reset(self->srtp_pending_ssrc);
      }
      if (window != nullptr) window->add(self->srtp_pending_seq);
    }
    self->srtp_pending_granted = false;
    detail::tsan_release(&self->srtp_windows);
    return self->params.rtp_gate ? gate_rtp(pad, info, user) : GST_PAD_PROBE_OK;
  }

  // srtpdec's "request-key", in udpsrc's streaming thread with srtpdec's
  // object lock held (so nothing here calls back into srtpdec): the one
  // suite for every SSRC, while fewer than srtp_max_streams contexts exist.
  // Beyond that NULL, and srtpdec drops the packet: memory stays bounded
  // under a flood of forged SSRCs. Never allocates (a new reference to the
  // caps built at open), never throws.
  static GstCaps* srtp_request_key(GstElement*, guint ssrc, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    detail::tsan_acquire(&self->srtp_windows);
    GstCaps* answer = nullptr;
    if (self->srtp_live_streams >= self->params.srtp_max_streams) {
      self->srtp_pending_refused.store(true, std::memory_order_relaxed);
    } else {
      ++self->srtp_live_streams;
      self->srtp_pending_granted = true;
      self->srtp_granted_ssrc = ssrc;
      answer = gst_caps_ref(self->srtp_key_caps);
    }
    detail::tsan_release(&self->srtp_windows);
    return answer;
  }

  // rtcp_src of srtpdec is not linked (no sender of ours sends SRTCP): an
  // authenticated SRTCP packet is dropped here instead of failing the stream
  // with not-linked.
  static GstPadProbeReturn drop_all(GstPad*, GstPadProbeInfo*, gpointer) noexcept { return GST_PAD_PROBE_DROP; }

  // Between runs (owner's thread, streaming thread stopped): the last packet
  // is settled and srtpdec has dropped its contexts (PAUSED -> READY), so
  // the next run starts with none.
  void reset_srtp_after_run() noexcept {
    if (srtpdec == nullptr) return;
    detail::tsan_acquire(&srtp_windows);
    settle_srtp_pending(/*evict=*/false);
    srtp_windows_used = 0;
    srtp_live_streams = 0;
    srtp_pending_granted = false;
    detail::tsan_release(&srtp_windows);
  }

  // Streaming thread (decodebin): links the first raw video pad. Never throws.
  static void on_pad_added(GstElement*, GstPad* pad, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    GstPad* sink_pad = gst_element_get_static_pad(self->convert_sink, "sink");
    if (!gst_pad_is_linked(sink_pad)) {
      GstCaps* caps = gst_pad_get_current_caps(pad);
      if (caps == nullptr) caps = gst_pad_query_caps(pad, nullptr);
      const GstStructure* st = gst_caps_get_size(caps) > 0 ? gst_caps_get_structure(caps, 0) : nullptr;
      if (st != nullptr && gst_structure_has_name(st, "video/x-raw")) {
        // A failure shows up as not-linked on the bus, which run()/open report.
        if (gst_pad_link(pad, sink_pad) == GST_PAD_LINK_OK) self->video_linked.store(true);
      }
      gst_caps_unref(caps);
    }
    gst_object_unref(sink_pad);
  }

  void set_decoder_properties(GstElement* decoder) const {
    if (params.codec == Codec::kH264) {
      // Frame threading queues one frame per thread before output: never live.
      gst_util_set_object_arg(G_OBJECT(decoder), "thread-type", "slice");
      g_object_set(decoder, "max-threads", params.decoder_threads, "max-errors", params.decoder_max_errors,
                   "output-corrupt", params.output_corrupt ? TRUE : FALSE, nullptr);
    } else {
      g_object_set(decoder, "max-errors", params.decoder_max_errors, nullptr);
    }
    g_object_set(decoder, "discard-corrupted-frames", params.output_corrupt ? FALSE : TRUE, nullptr);
  }

  void snapshot_jitter_stats() {
    if (jitterbuffer == nullptr) return;
    GstStructure* st = nullptr;
    g_object_get(jitterbuffer, "stats", &st, nullptr);
    if (st == nullptr) return;
    guint64 v = 0;
    if (gst_structure_get_uint64(st, "num-pushed", &v)) rtp_pushed.store(v, std::memory_order_relaxed);
    if (gst_structure_get_uint64(st, "num-lost", &v)) rtp_lost.store(v, std::memory_order_relaxed);
    if (gst_structure_get_uint64(st, "num-late", &v)) rtp_late.store(v, std::memory_order_relaxed);
    if (gst_structure_get_uint64(st, "num-duplicates", &v)) rtp_duplicate.store(v, std::memory_order_relaxed);
    if (gst_structure_get_uint64(st, "avg-jitter", &v)) rtp_jitter_ns.store(v, std::memory_order_relaxed);
    gst_structure_free(st);
  }

  // Ingest thread: a new caps object on a sample. Rare; may allocate.
  void update_format(GstCaps* caps) {
    GstVideoInfo next;
    const bool valid = gst_video_info_from_caps(&next, caps) != FALSE;
    if (valid && info_valid &&
        (next.width != info.width || next.height != info.height || next.finfo->format != info.finfo->format)) {
      caps_changes.fetch_add(1, std::memory_order_relaxed);
    }
    info_valid = valid;
    if (valid) {
      info = next;
      width_px.store(next.width, std::memory_order_relaxed);
      height_px.store(next.height, std::memory_order_relaxed);
    }
    gchar* text = gst_caps_to_string(caps);
    {
      std::lock_guard lock(text_mutex);
      caps_text = text;
    }
    g_free(text);
  }

  // Ingest thread: returns an error text, "" to go on, or sets eos.
  std::string handle_bus() {
    while (GstMessage* message = detail::pop_message(bus, 0, GST_MESSAGE_ANY)) {
      std::string error;
      switch (GST_MESSAGE_TYPE(message)) {
        case GST_MESSAGE_ERROR:
          bus_errors.fetch_add(1, std::memory_order_relaxed);
          error = message_text(message);
          break;
        case GST_MESSAGE_WARNING: {
          warnings.fetch_add(1, std::memory_order_relaxed);
          if (GST_IS_VIDEO_DECODER(GST_MESSAGE_SRC(message))) {
            decoder_warnings.fetch_add(1, std::memory_order_relaxed);
          }
          std::string text = message_text(message);
          std::lock_guard lock(text_mutex);
          last_warning = std::move(text);
          break;
        }
        case GST_MESSAGE_QOS:
          qos_events.fetch_add(1, std::memory_order_relaxed);
          break;
        case GST_MESSAGE_LATENCY:
          gst_bin_recalculate_latency(GST_BIN(pipeline));
          break;
        case GST_MESSAGE_CLOCK_LOST:
          // The documented recovery: PAUSED then PLAYING selects a new clock.
          gst_element_set_state(pipeline, GST_STATE_PAUSED);
          gst_element_set_state(pipeline, GST_STATE_PLAYING);
          break;
        default:
          break;
      }
      gst_message_unref(message);
      if (!error.empty()) return error;
    }
    return {};
  }
};

VideoSource::VideoSource(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
VideoSource::VideoSource(VideoSource&& other) noexcept = default;
VideoSource& VideoSource::operator=(VideoSource&& other) noexcept = default;
VideoSource::~VideoSource() = default;

VideoSource VideoSource::open_rtp(int port, const IngestParams& params) {
  params.validate();
  if (port < 1 || port > 65535) {
    throw core::ConfigError("ingest.port", std::to_string(port) + " is out of range [1, 65535]");
  }
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.kind = Impl::Kind::kRtp;
  s.params = params;
  const bool srtp = !params.srtp_key_file.empty();
  s.description = std::string(srtp ? "srtp " : "rtp ") + codec_name(params.codec) + " " + params.bind_address + ":" +
                  std::to_string(port);
  if (srtp) {
    // Read now, so a bad key file is a one-line ConfigError before streaming.
    std::vector<std::uint8_t> key = core::read_key_file(
        params.srtp_key_file, srtp_master_length_bytes(params.srtp_cipher), "ingest.srtp_key_file");
    GstBuffer* key_buffer = gst_buffer_new_memdup(key.data(), key.size());
    std::fill(key.begin(), key.end(), std::uint8_t{0});  // one copy of the secret (srtpdec's) is enough
    const char* cipher = choice_name(kSrtpCipherChoices, params.srtp_cipher);
    const char* auth = choice_name(kSrtpAuthChoices, params.srtp_auth);
    // One suite for RTP and RTCP, as srtpenc uses its rtp-* and rtcp-* properties.
    s.srtp_key_caps = gst_caps_new_simple("application/x-srtp", "srtp-key", GST_TYPE_BUFFER, key_buffer, "srtp-cipher",
                                          G_TYPE_STRING, cipher, "srtp-auth", G_TYPE_STRING, auth, "srtcp-cipher",
                                          G_TYPE_STRING, cipher, "srtcp-auth", G_TYPE_STRING, auth, nullptr);
    gst_buffer_unref(key_buffer);
    const int bits = SrtpReplayView::window_bits(params.srtp_replay_window);
    const auto streams = static_cast<std::size_t>(params.srtp_max_streams);
    s.srtp_window_words.assign(streams * static_cast<std::size_t>(bits / 32), 0U);
    s.srtp_windows.resize(streams);
    for (std::size_t i = 0; i < streams; ++i) {
      s.srtp_windows[i].attach(s.srtp_window_words.data() + i * static_cast<std::size_t>(bits / 32), bits);
    }
  }
  s.create_pipeline();

  const bool h264 = params.codec == Codec::kH264;
  // With SRTP the same fields as application/x-srtp: srtpdec renames them to
  // application/x-rtp on its output, so everything downstream is unchanged.
  std::string rtp_caps = std::string(srtp ? "application/x-srtp" : "application/x-rtp") +
                         ", media=(string)video, clock-rate=(int)90000, encoding-name=(string)";
  rtp_caps += h264 ? "H264" : "JPEG";
  rtp_caps += ", payload=(int)" + std::to_string(h264 ? params.h264_payload_type : params.jpeg_payload_type);
  if (params.ntp_capture_time) {
    // The depayloader instantiates rtphdrextntp64 from this extmap (auto-header-extension)
    // and attaches the capture time to its output as a reference timestamp meta.
    rtp_caps += ", extmap-" + std::to_string(params.ntp_extension_id) + "=(string)" + kNtp64ExtensionUri;
  }
  GstCaps* caps = gst_caps_from_string(rtp_caps.c_str());
  if (caps == nullptr) throw core::ConfigError("ingest", "internal: bad RTP caps " + rtp_caps);

  GstElement* src = s.add("udpsrc", "udpsrc");
  g_object_set(src, "port", port, "address", params.bind_address.c_str(), "buffer-size", params.udp_buffer_bytes,
               "reuse", params.udp_reuse_address ? TRUE : FALSE, "caps", caps,
               // The sender's address is not needed; skipping it saves an allocation per packet.
               "retrieve-sender-address", FALSE, nullptr);
  gst_caps_unref(caps);
  s.expected_pt = static_cast<guint>(h264 ? params.h264_payload_type : params.jpeg_payload_type);
  if (srtp) {
    s.srtpdec = s.add("srtpdec", "srtpdec");
    g_object_set(s.srtpdec, "replay-window-size", static_cast<guint>(params.srtp_replay_window), nullptr);
    g_signal_connect(s.srtpdec, "request-key", G_CALLBACK(&Impl::srtp_request_key), &s);
    GstPad* sink_pad = gst_element_get_static_pad(s.srtpdec, "rtp_sink");
    gst_pad_add_probe(sink_pad, GST_PAD_PROBE_TYPE_BUFFER, &Impl::srtp_arrived, &s, nullptr);
    gst_object_unref(sink_pad);
    // The gate reads payloads (SPS, FU-A headers), which are ciphertext
    // until srtpdec has authenticated and decrypted them.
    GstPad* out_pad = gst_element_get_static_pad(s.srtpdec, "rtp_src");
    gst_pad_add_probe(out_pad, GST_PAD_PROBE_TYPE_BUFFER, &Impl::srtp_passed, &s, nullptr);
    gst_object_unref(out_pad);
    GstPad* rtcp_pad = gst_element_get_static_pad(s.srtpdec, "rtcp_src");
    gst_pad_add_probe(rtcp_pad, GST_PAD_PROBE_TYPE_DATA_DOWNSTREAM, &Impl::drop_all, nullptr, nullptr);
    gst_object_unref(rtcp_pad);
  } else if (params.rtp_gate) {
    GstPad* src_pad = gst_element_get_static_pad(src, "src");
    gst_pad_add_probe(src_pad, GST_PAD_PROBE_TYPE_BUFFER, &Impl::gate_rtp, &s, nullptr);
    gst_object_unref(src_pad);
  }

  s.jitterbuffer = s.add("rtpjitterbuffer", "jitterbuffer");
  g_object_set(s.jitterbuffer, "latency", static_cast<guint>(params.jitter_latency_ms), "drop-on-latency",
               params.jitter_drop_on_latency ? TRUE : FALSE, "do-lost", params.jitter_do_lost ? TRUE : FALSE,
               nullptr);

  GstElement* depay = s.add(h264 ? "rtph264depay" : "rtpjpegdepay", "depay");
  // drop_damaged_frames subsumes the depayloader's own wait: it needs every
  // access unit at the decoder's input to tell which losses fall into which.
  if (h264) {
    g_object_set(depay, "wait-for-keyframe", params.wait_for_keyframe && !params.drop_damaged_frames ? TRUE : FALSE,
                 nullptr);
  }
  // JPEG frames arrive whole from the depayloader; jpegparse would only add work.
  GstElement* parse = h264 ? s.add("h264parse", "parse") : nullptr;
  GstElement* decoder = s.add(h264 ? "avdec_h264" : "jpegdec", "decoder");
  if (params.drop_damaged_frames) {
    GstPad* jitter_src = gst_element_get_static_pad(s.jitterbuffer, "src");
    gst_pad_add_probe(jitter_src,
                      static_cast<GstPadProbeType>(GST_PAD_PROBE_TYPE_BUFFER | GST_PAD_PROBE_TYPE_EVENT_DOWNSTREAM |
                                                   GST_PAD_PROBE_TYPE_EVENT_FLUSH),
                      &Impl::mark_losses, &s, nullptr);
    gst_object_unref(jitter_src);
    GstPad* decoder_sink = gst_element_get_static_pad(decoder, "sink");
    gst_pad_add_probe(decoder_sink, GST_PAD_PROBE_TYPE_BUFFER, &Impl::hold_back_damaged, &s, nullptr);
    gst_object_unref(decoder_sink);
  }
  s.set_decoder_properties(decoder);
  GstElement* convert = params.convert_fallback ? s.add("videoconvert", "convert") : nullptr;
  GstElement* sink = s.add_appsink(/*live=*/true, /*sync=*/false);

  if (s.srtpdec != nullptr) {
    // By pad name: srtpdec also has RTCP pads, which must stay off the video path.
    if (!gst_element_link_pads(src, "src", s.srtpdec, "rtp_sink") ||
        !gst_element_link_pads(s.srtpdec, "rtp_src", s.jitterbuffer, "sink")) {
      throw core::ConfigError("ingest", s.description + ": cannot link srtpdec (incompatible formats)");
    }
  }
  // link_chain skips a null head: with srtpdec the chain starts at the jitter buffer.
  GstElement* head = s.srtpdec != nullptr ? nullptr : src;
  if (h264) {
    if (convert != nullptr) {
      s.link_chain({head, s.jitterbuffer, depay, parse, decoder, convert, sink});
    } else {
      s.link_chain({head, s.jitterbuffer, depay, parse, decoder, sink});
    }
  } else if (convert != nullptr) {
    s.link_chain({head, s.jitterbuffer, depay, decoder, convert, sink});
  } else {
    s.link_chain({head, s.jitterbuffer, depay, decoder, sink});
  }

  // READY opens and binds the socket: a port in use or a bad address fails here.
  if (gst_element_set_state(s.pipeline, GST_STATE_READY) == GST_STATE_CHANGE_FAILURE) {
    const std::string why = detail::pending_error(s.bus);
    throw core::ConfigError("ingest.port", "cannot receive on " + params.bind_address + ":" + std::to_string(port) +
                                               ": " + (why.empty() ? "state change failed" : why));
  }
  return VideoSource(std::move(impl));
}

VideoSource VideoSource::open_file(const std::string& path, bool realtime, const IngestParams& params) {
  params.validate();
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) {
    throw core::ConfigError("ingest.file", path + ": no such file");
  }
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.kind = Impl::Kind::kFile;
  s.params = params;
  s.description = "file " + path;
  s.create_pipeline();

  GstElement* src = s.add("filesrc", "filesrc");
  g_object_set(src, "location", path.c_str(), nullptr);
  GstElement* decode = s.add("decodebin", "decodebin");
  // Stop at raw video: audio streams stay undecoded (and unlinked).
  GstCaps* stop_caps = gst_caps_from_string("video/x-raw");
  g_object_set(decode, "caps", stop_caps, nullptr);
  gst_caps_unref(stop_caps);
  GstElement* convert = params.convert_fallback ? s.add("videoconvert", "convert") : nullptr;
  GstElement* sink = s.add_appsink(/*live=*/false, /*sync=*/realtime);
  detail::configure_file_decoder(s.pipeline, params);
  s.link_chain({src, decode});
  if (convert != nullptr) s.link_chain({convert, sink});
  s.convert_sink = convert != nullptr ? convert : sink;
  g_signal_connect(decode, "pad-added", G_CALLBACK(&Impl::on_pad_added), &s);

  // Preroll: typefinding, demuxing and decoding the first frame happen now,
  // so a file that is not video fails at open with GStreamer's reason.
  constexpr GstClockTime kPrerollTimeout = 10 * GST_SECOND;
  GstStateChangeReturn r = gst_element_set_state(s.pipeline, GST_STATE_PAUSED);
  if (r == GST_STATE_CHANGE_ASYNC) r = gst_element_get_state(s.pipeline, nullptr, nullptr, kPrerollTimeout);
  if (r == GST_STATE_CHANGE_FAILURE || r == GST_STATE_CHANGE_ASYNC) {
    std::string why = detail::pending_error(s.bus);
    if (why.empty()) why = r == GST_STATE_CHANGE_ASYNC ? "timed out reading the first frame" : "cannot play";
    if (!s.video_linked.load()) why = "no decodable video stream (" + why + ")";
    throw core::ConfigError("ingest.file", path + ": not a decodable video file: " + why);
  }
  return VideoSource(std::move(impl));
}

VideoSource VideoSource::open_test_pattern(int width_px, int height_px, int fps, int frames) {
  if (width_px < 16 || width_px > 8192 || height_px < 16 || height_px > 8192) {
    throw core::ConfigError("ingest.test_pattern", "size " + std::to_string(width_px) + "x" +
                                                       std::to_string(height_px) + " outside [16, 8192]");
  }
  if (fps < 1 || fps > 1000) throw core::ConfigError("ingest.test_pattern", "fps must be in [1, 1000]");
  if (frames < 1) throw core::ConfigError("ingest.test_pattern", "frames must be at least 1");
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.kind = Impl::Kind::kTestPattern;
  s.description = "test pattern " + std::to_string(width_px) + "x" + std::to_string(height_px) + "@" +
                  std::to_string(fps);
  s.create_pipeline();
  GstElement* src = s.add("videotestsrc", "testsrc");
  gst_util_set_object_arg(G_OBJECT(src), "pattern", "ball");
  // Live: frames come at fps like a camera's.
  g_object_set(src, "is-live", TRUE, "num-buffers", frames, nullptr);
  GstElement* filter = s.add("capsfilter", "size");
  GstCaps* caps = gst_caps_new_simple("video/x-raw", "format", G_TYPE_STRING, "I420", "width", G_TYPE_INT, width_px,
                                      "height", G_TYPE_INT, height_px, "framerate", GST_TYPE_FRACTION, fps, 1, nullptr);
  g_object_set(filter, "caps", caps, nullptr);
  gst_caps_unref(caps);
  GstElement* sink = s.add_appsink(/*live=*/false, /*sync=*/false);
  s.link_chain({src, filter, sink});
  return VideoSource(std::move(impl));
}

Status VideoSource::run(FrameCallback on_frame) {
  Impl& s = *impl_;
  if (s.stop_requested.exchange(false)) return Status::stopped();

  // Whatever way run() leaves (return or a callback's exception), the
  // pipeline stops and the socket closes.
  struct Teardown {
    Impl& s;
    ~Teardown() {
      s.snapshot_jitter_stats();
      s.running.store(false);
      gst_element_set_state(s.pipeline, GST_STATE_NULL);
      // Counted after NULL, when no streaming thread can still bring a frame
      // to the sink: every frame that reached it is then pulled or dropped.
      const std::uint64_t reached = s.frames_reached_sink.load(std::memory_order_relaxed);
      const std::uint64_t pulled = s.frames_pulled.load(std::memory_order_relaxed);
      s.frames_dropped_at_sink.store(reached > pulled ? reached - pulled : 0, std::memory_order_relaxed);
      s.reset_srtp_after_run();
      gst_bus_set_flushing(s.bus, TRUE);  // drop stale messages of this run
      gst_bus_set_flushing(s.bus, FALSE);
      if (s.current_caps != nullptr) gst_caps_unref(s.current_caps);
      s.current_caps = nullptr;
      s.info_valid = false;
      s.ssrc_locked = false;  // the streaming thread has stopped: a new run learns the SSRC again
      s.candidate_packets = 0;
      s.locked_since_candidate = 0;
      s.passed_unlocked = false;
      s.mixed_unlocked = false;
      s.last_seq.store(-1, std::memory_order_relaxed);
      s.loss_marks_seen = s.loss_marks.load(std::memory_order_relaxed);
      s.waiting_for_intact_key = false;
    }
  } teardown{s};

  s.running.store(true);
  if (gst_element_set_state(s.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    s.bus_errors.fetch_add(1, std::memory_order_relaxed);
    const std::string why = detail::pending_error(s.bus);
    return Status::error("ingest " + s.description + ": cannot start: " + (why.empty() ? "state change failed" : why));
  }

  auto* sink = GST_APP_SINK(s.appsink);
  int loops_done = 0;
  const GstClockTime timeout = static_cast<GstClockTime>(s.params.pull_timeout_ms) * GST_MSECOND;
  const bool want_capture_time = s.kind == Impl::Kind::kRtp && s.params.ntp_capture_time;
  std::uint64_t seq = 0;

  // Unmaps and releases a sample even if the callback throws.
  struct SampleGuard {
    GstSample* sample = nullptr;
    GstVideoFrame frame{};
    bool mapped = false;
    ~SampleGuard() {
      if (mapped) gst_video_frame_unmap(&frame);
      if (sample != nullptr) gst_sample_unref(sample);
    }
  };

  while (true) {
    if (s.stop_requested.exchange(false)) return Status::stopped();
    GstSample* sample = gst_app_sink_try_pull_sample(sink, timeout);
    if (sample != nullptr) {
      SampleGuard guard{sample};
      const std::int64_t arrival_ns = monotonic_now_ns();
      GstCaps* caps = gst_sample_get_caps(sample);
      if (caps != nullptr && caps != s.current_caps) {
        if (s.current_caps == nullptr || !gst_caps_is_equal(caps, s.current_caps)) s.update_format(caps);
        gst_caps_replace(&s.current_caps, caps);
      }
      GstBuffer* buffer = gst_sample_get_buffer(sample);
      detail::tsan_acquire(buffer);
      if (s.info_valid && buffer != nullptr &&
          gst_video_frame_map(&guard.frame, &s.info, buffer, GST_MAP_READ) != FALSE) {
        guard.mapped = true;
        DecodedFrame frame;
        frame.y = core::GrayView{static_cast<const std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&guard.frame, 0)),
                                 GST_VIDEO_FRAME_WIDTH(&guard.frame), GST_VIDEO_FRAME_HEIGHT(&guard.frame),
                                 GST_VIDEO_FRAME_PLANE_STRIDE(&guard.frame, 0)};
        frame.pts_ns = GST_BUFFER_PTS_IS_VALID(buffer) ? static_cast<std::int64_t>(GST_BUFFER_PTS(buffer)) : -1;
        frame.arrival_ns = arrival_ns;
        frame.seq = seq++;
        if (want_capture_time) {
          const GstReferenceTimestampMeta* meta = gst_buffer_get_reference_timestamp_meta(buffer, s.ntp_caps);
          // A sender with the extension but no capture clock writes 0: not a time.
          if (meta != nullptr && meta->timestamp != 0 && GST_CLOCK_TIME_IS_VALID(meta->timestamp)) {
            frame.has_capture_time = true;
            frame.capture_ntp_ns = static_cast<std::int64_t>(meta->timestamp);
            s.frames_with_capture_time.fetch_add(1, std::memory_order_relaxed);
          }
        }
        s.frames_pulled.fetch_add(1, std::memory_order_relaxed);
        on_frame(frame);
      } else {
        s.warnings.fetch_add(1, std::memory_order_relaxed);
      }
    }
    const std::string error = s.handle_bus();
    if (!error.empty()) return Status::error("ingest " + s.description + ": " + error);
    if (sample == nullptr && gst_app_sink_is_eos(sink)) {
      if (s.kind != Impl::Kind::kFile || ++loops_done >= s.loops) return Status::end_of_stream();
      // The next loop: a flushing seek to the start clears the appsink's EOS.
      const auto flags = static_cast<GstSeekFlags>(GST_SEEK_FLAG_FLUSH | GST_SEEK_FLAG_ACCURATE);
      if (gst_element_seek_simple(s.pipeline, GST_FORMAT_TIME, flags, 0) == FALSE) {
        return Status::error("ingest " + s.description + ": cannot seek back to the start for the next loop");
      }
    }
  }
}

void VideoSource::stop() noexcept { impl_->stop_requested.store(true); }

void VideoSource::set_loops(int n) noexcept { impl_->loops = n < 1 ? 1 : n; }

VideoSource::Stats VideoSource::stats() const {
  const Impl& s = *impl_;
  Stats out;
  constexpr auto relaxed = std::memory_order_relaxed;
  out.frames_pulled = s.frames_pulled.load(relaxed);
  out.frames_reached_sink = s.frames_reached_sink.load(relaxed);
  out.frames_dropped_at_sink = s.frames_dropped_at_sink.load(relaxed);
  out.frames_discarded_damaged = s.frames_discarded_damaged.load(relaxed);
  out.caps_changes = s.caps_changes.load(relaxed);
  out.bus_errors = s.bus_errors.load(relaxed);
  out.warnings = s.warnings.load(relaxed);
  out.decoder_warnings = s.decoder_warnings.load(relaxed);
  out.qos_events = s.qos_events.load(relaxed);
  out.frames_with_capture_time = s.frames_with_capture_time.load(relaxed);
  out.rtp_invalid_packets = s.rtp_invalid.load(relaxed);
  out.rtp_foreign_packets = s.rtp_foreign.load(relaxed);
  out.rtp_ssrc_changes = s.ssrc_changes.load(relaxed);
  out.srtp = s.srtpdec != nullptr;
  out.srtp_packets = s.srtp_packets.load(relaxed);
  out.srtp_auth_failures = s.srtp_auth_failures.load(relaxed);
  out.srtp_replays = s.srtp_replays.load(relaxed);
  out.srtp_streams_refused = s.srtp_streams_refused.load(relaxed);
  out.width_px = s.width_px.load(relaxed);
  out.height_px = s.height_px.load(relaxed);
  {
    std::lock_guard lock(s.text_mutex);
    out.caps = s.caps_text;
    out.last_warning = s.last_warning;
  }
  if (s.jitterbuffer != nullptr && s.running.load()) {
    // Live values while streaming: the property is read under the jitter buffer's lock.
    const_cast<Impl&>(s).snapshot_jitter_stats();
  }
  out.rtp_packets_pushed = s.rtp_pushed.load(relaxed);
  out.rtp_packets_lost = s.rtp_lost.load(relaxed);
  out.rtp_packets_late = s.rtp_late.load(relaxed);
  out.rtp_packets_duplicate = s.rtp_duplicate.load(relaxed);
  out.rtp_avg_jitter_ns = s.rtp_jitter_ns.load(relaxed);
  return out;
}

const std::string& VideoSource::description() const noexcept { return impl_->description; }

}  // namespace tgboa::ingest
