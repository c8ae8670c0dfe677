#include "tgboa/ingest/rtp_sender.hpp"

#include <gst/app/gstappsrc.h>
#include <gst/rtp/rtp.h>
#include <gst/video/video.h>

#include <algorithm>
#include <cstring>
#include <utility>
#include <vector>

#include "gst_support.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/ingest/ntp_time.hpp"

namespace tgboa::ingest {

struct RtpSender::Impl {
  RtpSenderParams params;
  GstElement* pipeline = nullptr;  // owned
  GstBus* bus = nullptr;           // owned
  GstElement* appsrc = nullptr;    // owned by pipeline
  GstCaps* ntp_caps = nullptr;     // owned
  GstVideoInfo info{};
  bool failed = false;
  bool finished = false;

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
    if (ntp_caps != nullptr) gst_caps_unref(ntp_caps);
  }

  GstElement* add(const char* factory, const char* name) {
    GstElement* element = detail::make_element(factory, name);
    gst_bin_add(GST_BIN(pipeline), element);
    return element;
  }
};

RtpSender::RtpSender(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
RtpSender::RtpSender(RtpSender&& other) noexcept = default;
RtpSender& RtpSender::operator=(RtpSender&& other) noexcept = default;
RtpSender::~RtpSender() = default;

RtpSender RtpSender::open(const RtpSenderParams& params) {
  params.validate();
  if (params.port < 1 || params.port > 65535) throw core::ConfigError("sender.port", "out of range [1, 65535]");
  // Read first, so a bad key file fails before any element exists.
  std::vector<std::uint8_t> key;
  if (!params.srtp_key_file.empty()) {
    key = core::read_key_file(params.srtp_key_file, srtp_master_length_bytes(params.srtp_cipher),
                              "sender.srtp_key_file");
  }
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.params = params;
  s.pipeline = gst_pipeline_new("sender");
  s.bus = detail::pipeline_bus(s.pipeline);

  gst_video_info_set_format(&s.info, GST_VIDEO_FORMAT_I420, static_cast<guint>(params.width_px),
                            static_cast<guint>(params.height_px));
  s.info.fps_n = params.fps;
  s.info.fps_d = 1;
  GstCaps* caps = gst_video_info_to_caps(&s.info);

  s.appsrc = s.add("appsrc", "src");
  // Bounded queue that blocks push(): the encoder sets the pace, nothing piles up.
  g_object_set(s.appsrc, "caps", caps, "format", GST_FORMAT_TIME, "is-live", TRUE, "block", TRUE, "max-bytes",
               static_cast<guint64>(4 * s.info.size), nullptr);
  gst_caps_unref(caps);

  const bool h264 = params.codec == Codec::kH264;
  GstElement* encoder = s.add(h264 ? "x264enc" : "jpegenc", "encoder");
  if (h264) {
    gst_util_set_object_arg(G_OBJECT(encoder), "tune", "zerolatency");
    gst_util_set_object_arg(G_OBJECT(encoder), "speed-preset", "ultrafast");
    g_object_set(encoder, "bitrate", static_cast<guint>(params.bitrate_kbps), "key-int-max", params.key_int_frames,
                 nullptr);
  } else {
    g_object_set(encoder, "quality", params.jpeg_quality, nullptr);
  }
  GstElement* pay = s.add(h264 ? "rtph264pay" : "rtpjpegpay", "pay");
  g_object_set(pay, "mtu", static_cast<guint>(params.mtu_bytes), "pt", static_cast<guint>(h264 ? 96 : 26), nullptr);
  if (h264) g_object_set(pay, "config-interval", -1, nullptr);
  if (params.ntp_extension) {
    GstRTPHeaderExtension* ext = gst_rtp_header_extension_create_from_uri(kNtp64ExtensionUri);
    if (ext == nullptr) throw core::ConfigError("sender.ntp_extension", "rtphdrextntp64 is not available");
    gst_rtp_header_extension_set_id(ext, static_cast<guint>(params.ntp_extension_id));
    // On every packet, so the time survives the loss of a frame's first packet
    // (the depayloader reads it from the packets that complete the frame).
    g_object_set(ext, "every-packet", TRUE, nullptr);
    g_signal_emit_by_name(pay, "add-extension", ext);
    gst_object_unref(ext);
  }
  GstElement* sink = s.add("udpsink", "udpsink");
  g_object_set(sink, "host", params.host.c_str(), "port", params.port, "sync", FALSE, "async", FALSE, nullptr);

  bool linked = gst_element_link_many(s.appsrc, encoder, pay, nullptr) != FALSE;
  if (key.empty()) {
    linked = linked && gst_element_link(pay, sink) != FALSE;
  } else {
    GstElement* srtpenc = s.add("srtpenc", "srtpenc");
    GstBuffer* key_buffer = gst_buffer_new_memdup(key.data(), key.size());
    std::fill(key.begin(), key.end(), std::uint8_t{0});  // srtpenc keeps its own copy
    g_object_set(srtpenc, "key", key_buffer, nullptr);
    gst_buffer_unref(key_buffer);
    // One suite for RTP and RTCP, as the receiver's request-key answers.
    for (const auto& c : kSrtpCipherChoices) {
      if (c.value != params.srtp_cipher) continue;
      gst_util_set_object_arg(G_OBJECT(srtpenc), "rtp-cipher", c.name.data());
      gst_util_set_object_arg(G_OBJECT(srtpenc), "rtcp-cipher", c.name.data());
    }
    for (const auto& a : kSrtpAuthChoices) {
      if (a.value != params.srtp_auth) continue;
      gst_util_set_object_arg(G_OBJECT(srtpenc), "rtp-auth", a.name.data());
      gst_util_set_object_arg(G_OBJECT(srtpenc), "rtcp-auth", a.name.data());
    }
    // By pad name: requesting rtp_sink_0 creates rtp_src_0, and the RTCP pads stay unused.
    linked = linked && gst_element_link_pads(pay, "src", srtpenc, "rtp_sink_0") != FALSE &&
             gst_element_link_pads(srtpenc, "rtp_src_0", sink, "sink") != FALSE;
  }
  if (!linked) throw core::ConfigError("sender", "cannot link the sender pipeline");
  if (gst_element_set_state(s.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    const std::string why = detail::pending_error(s.bus);
    throw core::ConfigError("sender", "cannot start: " + (why.empty() ? std::string("state change failed") : why));
  }
  return RtpSender(std::move(impl));
}

bool RtpSender::push(const core::GrayView& y, std::int64_t pts_ns, std::int64_t capture_ntp_ns) {
  Impl& s = *impl_;
  if (s.failed) return false;
  if (y.width_px != s.params.width_px || y.height_px != s.params.height_px || y.data == nullptr) {
    s.failed = true;
    return false;
  }
  GstBuffer* buffer = detail::gray_frame_buffer(s.info, y, pts_ns, 1'000'000'000LL / s.params.fps);
  if (buffer == nullptr) {
    s.failed = true;
    return false;
  }
  if (s.params.ntp_extension) {
    // rtphdrextntp64 writes the time it finds in this meta; the encoder copies
    // the meta from raw frame to encoded frame.
    const std::int64_t ntp_ns = capture_ntp_ns >= 0 ? capture_ntp_ns : realtime_ntp_ns();
    gst_buffer_add_reference_timestamp_meta(buffer, s.ntp_caps, static_cast<GstClockTime>(ntp_ns),
                                            GST_CLOCK_TIME_NONE);
  }
  if (gst_app_src_push_buffer(GST_APP_SRC(s.appsrc), buffer) != GST_FLOW_OK) {
    s.failed = true;
    return false;
  }
  if (GstMessage* m = detail::pop_message(s.bus, 0, GST_MESSAGE_ERROR)) {
    gst_bus_post(s.bus, m);  // keep it for finish() to report
    s.failed = true;
    return false;
  }
  return true;
}

Status RtpSender::finish() {
  Impl& s = *impl_;
  if (s.finished) return Status::error("sender: already finished");
  s.finished = true;
  gst_app_src_end_of_stream(GST_APP_SRC(s.appsrc));
  constexpr GstClockTime kDrainTimeout = 5 * GST_SECOND;
  GstMessage* m = detail::pop_message(s.bus, kDrainTimeout,
                                             static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  Status result = Status::end_of_stream();
  if (m == nullptr) {
    result = Status::error("sender: timed out draining");
  } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    result = Status::error("sender: " + detail::message_text(m));
  }
  if (m != nullptr) gst_message_unref(m);
  gst_element_set_state(s.pipeline, GST_STATE_NULL);
  return result;
}

}  // namespace tgboa::ingest
