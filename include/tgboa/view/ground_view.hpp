#pragma once
// tgboa --view udpout://HOST:PORT: the ground station sees what tgboa sees.
// The camera frames the pipeline decided, annotated (view_overlay.hpp), go
// out as H.264 over RTP the way QGroundControl's video widget takes it: UDP
// (5600 by default), payload type 96, SPS/PPS in band before every key frame
// (rtph264pay config-interval=-1) and a key frame every key_int_frames, so a
// ground station that joins late shows the picture within one key interval.
//
//   plan thread ── on_frame_image: rate gate, copy into a free buffer ──┐
//        ▲ (free buffer indices, SPSC)        (ready indices, SPSC)     ▼
//        └──────────────── encoder thread: overlay, x264, RTP ◄─────────┘
//
// Off the hot path: the plan thread only copies the pixels into one of a few
// preallocated buffers, and only for frames due at the view's rate; a frame
// that finds every buffer busy (the encoder behind) is dropped and counted,
// never waited for. Drawing and encoding happen on the view's own thread.
//
// Threading: construct, start(), stop(), counters() after stop() and the
// destructor on one thread (the CLI's main thread), start() before
// run_pipeline() and stop() after it returned; on_frame_image() and
// on_frame() on the plan thread only (FrameObserver); counters() may be
// read from any thread at any time (relaxed, may be mid-frame).

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tgboa/core/image_buffer.hpp"
#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/ingest/status.hpp"
#include "tgboa/pipeline/frame_observer.hpp"
#include "tgboa/pipeline/vehicle.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::view {

constexpr int kDefaultViewPort = 5600;  // QGroundControl's default UDP video port

struct GroundViewParams {
  std::string host = "127.0.0.1";
  int port = kDefaultViewPort;
  int fps = 30;              // encode at most this often (wall clock); frames between are skipped
  int bitrate_kbps = 2000;   // x264 target: a telemetry radio's video link, not the camera's
  int key_int_frames = 30;   // at 30 fps a late joiner waits at most 1 s for a picture
  int buffers = 3;           // frames that may wait for the encoder; more are dropped
  int mtu_bytes = 1400;

  // Throws core::ConfigError naming the field.
  void validate() const;
};

// "udpout://HOST:PORT" (or "udpout://HOST" for port 5600) into params.host
// and params.port. The view is a video sink, so udpin and serial are
// refused. Throws core::ConfigError with a one-line message quoting the URL.
void parse_view_url(const std::string& url, GroundViewParams& params);

// Where the encoder thread puts the annotated frames; the default sends RTP
// (ingest::RtpSender). The encoder thread only, in this order: open() (again
// when the frame size changes, after finish()), push()..., finish().
class ViewSink {
 public:
  virtual ~ViewSink() = default;
  // Throws (any std::exception) when the sink cannot start.
  virtual void open(int width_px, int height_px) = 0;
  // pts_ns increasing; capture_ntp_ns < 0: no capture time. False once failed.
  virtual bool push(const core::GrayView& frame, std::int64_t pts_ns, std::int64_t capture_ntp_ns) = 0;
  virtual ingest::Status finish() = 0;
};

// x264enc (zerolatency) ! rtph264pay (pt 96, config-interval -1) ! udpsink.
[[nodiscard]] std::unique_ptr<ViewSink> make_rtp_view_sink(const GroundViewParams& params);

struct GroundViewCounters {
  std::uint64_t offered = 0;         // frames the plan thread showed the view
  std::uint64_t skipped_rate = 0;    // not due yet at the view's fps
  std::uint64_t dropped_busy = 0;    // due, but every buffer was waiting for the encoder
  std::uint64_t sent = 0;            // annotated and accepted by the sink
  std::uint64_t encoder_errors = 0;  // sink open/push/finish failures (the view stops sending after one)
};

class GroundView final : public pipeline::FrameObserver {
 public:
  // Buffers are reserved for max_width_px x max_height_px frames (the
  // pipeline's reserve), so copying a frame allocates nothing. vehicle may
  // be null (no mode, no link note); it must outlive the view. sink null:
  // make_rtp_view_sink(params). Throws core::ConfigError on bad params.
  GroundView(const GroundViewParams& params, const vision::VisionParams& vision, int max_width_px,
             int max_height_px, const pipeline::Vehicle* vehicle, std::unique_ptr<ViewSink> sink = nullptr);
  ~GroundView() override;
  GroundView(const GroundView&) = delete;
  GroundView& operator=(const GroundView&) = delete;

  // Starts the encoder thread.
  void start();
  // Encodes what is already queued, finishes the sink (bounded: RtpSender
  // drains for at most 5 s), joins the thread. Idempotent.
  void stop();

  void on_frame_image(const pipeline::FrameRecord& record, const core::GrayView& gray) override;
  void on_frame(const pipeline::FrameRecord& record) override { (void)record; }

  [[nodiscard]] GroundViewCounters counters() const noexcept;
  // The first sink failure ("" if none); read after stop().
  [[nodiscard]] const std::string& last_error() const noexcept { return error_; }
  // "udpout://HOST:PORT"
  [[nodiscard]] std::string describe() const;
  [[nodiscard]] const GroundViewParams& params() const noexcept { return params_; }

 private:
  struct Buffer {
    core::ImageBuffer image;
    pipeline::FrameRecord record;
  };
  using BufferIndex = std::uint32_t;

  void encoder_loop() noexcept;
  void encode(Buffer& buffer);
  // Keeps the first message; a const char* so that reporting cannot throw.
  void fail(const char* what) noexcept;

  GroundViewParams params_;
  vision::VisionParams vision_;
  const pipeline::Vehicle* vehicle_;
  std::unique_ptr<ViewSink> sink_;
  std::vector<Buffer> buffers_;
  core::SpscRing<BufferIndex> free_;   // encoder -> plan thread
  core::SpscRing<BufferIndex> ready_;  // plan thread -> encoder
  std::thread encoder_;
  std::atomic<bool> stopping_{false};  // main thread -> encoder: drain what is queued and finish

  // Plan thread only.
  std::int64_t period_ns_;
  std::int64_t next_due_ns_ = 0;

  // Encoder thread only (error_ read by the main thread after the join).
  std::atomic<bool> failed_{false};
  std::string error_;

  std::atomic<std::uint64_t> offered_{0}, skipped_rate_{0}, dropped_busy_{0}, sent_{0}, encoder_errors_{0};
};

}  // namespace tgboa::view
