#include "tgboa/ingest/bgr_file_decoder.hpp"

#include <gst/app/gstappsink.h>
#include <gst/video/video.h>

#include <atomic>
#include <filesystem>
#include <utility>

#include "gst_support.hpp"
#include "tgboa/core/config_error.hpp"

namespace tgboa::ingest {

struct BgrFileDecoder::Impl {
  std::string path;
  GstElement* pipeline = nullptr;  // owned
  GstBus* bus = nullptr;           // owned
  GstElement* parse = nullptr;     // owned by pipeline: where the demuxer's video pad links
  GstElement* appsink = nullptr;   // owned by pipeline
  std::atomic<bool> video_linked{false};

  // Caller's thread only: the frame handed out by the last next().
  GstSample* sample = nullptr;  // owned ref
  GstVideoFrame frame{};
  bool mapped = false;
  GstCaps* caps = nullptr;  // owned ref: the caps `info` was built from
  GstVideoInfo info{};
  std::uint64_t seq = 0;
  bool ended = false;

  Impl() { detail::ensure_gst_init(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    release();
    if (caps != nullptr) gst_caps_unref(caps);
    if (pipeline != nullptr) {
      gst_element_set_state(pipeline, GST_STATE_NULL);
      gst_object_unref(pipeline);
    }
    if (bus != nullptr) gst_object_unref(bus);
  }

  void release() {
    if (mapped) gst_video_frame_unmap(&frame);
    mapped = false;
    if (sample != nullptr) gst_sample_unref(sample);
    sample = nullptr;
  }

  GstElement* add(const char* factory, const char* name) {
    GstElement* element = detail::make_element(factory, name);
    gst_bin_add(GST_BIN(pipeline), element);
    return element;
  }

  // Demuxer's streaming thread: links the first H.264 pad. Never throws.
  static void on_pad_added(GstElement*, GstPad* pad, gpointer user) noexcept {
    auto* self = static_cast<Impl*>(user);
    GstPad* sink_pad = gst_element_get_static_pad(self->parse, "sink");
    if (!gst_pad_is_linked(sink_pad)) {
      GstCaps* pad_caps = gst_pad_get_current_caps(pad);
      if (pad_caps == nullptr) pad_caps = gst_pad_query_caps(pad, nullptr);
      const GstStructure* st = gst_caps_get_size(pad_caps) > 0 ? gst_caps_get_structure(pad_caps, 0) : nullptr;
      if (st != nullptr && gst_structure_has_name(st, "video/x-h264") && gst_pad_link(pad, sink_pad) == GST_PAD_LINK_OK) {
        self->video_linked.store(true);
      }
      gst_caps_unref(pad_caps);
    }
    gst_object_unref(sink_pad);
  }
};

BgrFileDecoder::BgrFileDecoder(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
BgrFileDecoder::BgrFileDecoder(BgrFileDecoder&& other) noexcept = default;
BgrFileDecoder& BgrFileDecoder::operator=(BgrFileDecoder&& other) noexcept = default;
BgrFileDecoder::~BgrFileDecoder() = default;

BgrFileDecoder BgrFileDecoder::open(const std::string& path, int appsink_max_buffers) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) {
    throw core::ConfigError("decoder.file", path + ": no such file");
  }
  if (appsink_max_buffers < 1) throw core::ConfigError("decoder", "appsink_max_buffers must be at least 1");
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.path = path;
  s.pipeline = gst_pipeline_new("bgr-decoder");
  s.bus = detail::pipeline_bus(s.pipeline);

  GstElement* src = s.add("filesrc", "filesrc");
  g_object_set(src, "location", path.c_str(), nullptr);
  GstElement* demux = s.add("matroskademux", "demux");
  s.parse = s.add("h264parse", "parse");
  // libav's defaults, as a user's pipeline has them (frame threading).
  GstElement* decoder = s.add("avdec_h264", "decoder");
  GstElement* convert = s.add("videoconvert", "convert");
  s.appsink = s.add("appsink", "sink");
  GstCaps* bgr = gst_caps_from_string("video/x-raw, format=(string)BGR");
  // Every frame (drop=false: the decoder blocks while the appsink is full), no clock.
  g_object_set(s.appsink, "caps", bgr, "max-buffers", static_cast<guint>(appsink_max_buffers), "drop", FALSE, "sync",
               FALSE, "emit-signals", FALSE, "enable-last-sample", FALSE, nullptr);
  gst_caps_unref(bgr);
  if (!gst_element_link(src, demux) || !gst_element_link_many(s.parse, decoder, convert, s.appsink, nullptr)) {
    throw core::ConfigError("decoder", "cannot link the BGR decoder pipeline");
  }
  g_signal_connect(demux, "pad-added", G_CALLBACK(&Impl::on_pad_added), &s);

  constexpr GstClockTime kPrerollTimeout = 10 * GST_SECOND;
  GstStateChangeReturn r = gst_element_set_state(s.pipeline, GST_STATE_PAUSED);
  if (r == GST_STATE_CHANGE_ASYNC) r = gst_element_get_state(s.pipeline, nullptr, nullptr, kPrerollTimeout);
  if (r == GST_STATE_CHANGE_FAILURE || r == GST_STATE_CHANGE_ASYNC) {
    std::string why = detail::pending_error(s.bus);
    if (why.empty()) why = r == GST_STATE_CHANGE_ASYNC ? "timed out reading the first frame" : "cannot play";
    if (!s.video_linked.load()) why = "no H.264 video in Matroska (" + why + ")";
    throw core::ConfigError("decoder.file", path + ": " + why);
  }
  if (gst_element_set_state(s.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    const std::string why = detail::pending_error(s.bus);
    throw core::ConfigError("decoder.file", path + ": cannot start: " + why);
  }
  return BgrFileDecoder(std::move(impl));
}

bool BgrFileDecoder::next(Frame& out, Status& status) {
  Impl& s = *impl_;
  s.release();
  status = Status::stopped();
  if (s.ended) {
    status = Status::end_of_stream();
    return false;
  }
  auto* sink = GST_APP_SINK(s.appsink);
  constexpr GstClockTime kPullSlice = 50 * GST_MSECOND;
  for (;;) {
    if (GstMessage* m = detail::pop_message(s.bus, 0, GST_MESSAGE_ERROR)) {
      status = Status::error("decoder " + s.path + ": " + detail::message_text(m));
      gst_message_unref(m);
      s.ended = true;
      return false;
    }
    GstSample* sample = gst_app_sink_try_pull_sample(sink, kPullSlice);
    if (sample == nullptr) {
      if (gst_app_sink_is_eos(sink)) {
        s.ended = true;
        status = Status::end_of_stream();
        return false;
      }
      continue;
    }
    s.sample = sample;
    GstCaps* caps = gst_sample_get_caps(sample);
    if (caps != nullptr && caps != s.caps) {
      if (!gst_video_info_from_caps(&s.info, caps)) {
        status = Status::error("decoder " + s.path + ": unreadable caps");
        return false;
      }
      gst_caps_replace(&s.caps, caps);
    }
    GstBuffer* buffer = gst_sample_get_buffer(sample);
    if (buffer == nullptr || s.caps == nullptr || !gst_video_frame_map(&s.frame, &s.info, buffer, GST_MAP_READ)) {
      status = Status::error("decoder " + s.path + ": cannot map a frame");
      return false;
    }
    s.mapped = true;
    out.data = static_cast<const std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&s.frame, 0));
    out.width_px = GST_VIDEO_FRAME_WIDTH(&s.frame);
    out.height_px = GST_VIDEO_FRAME_HEIGHT(&s.frame);
    out.stride_bytes = GST_VIDEO_FRAME_PLANE_STRIDE(&s.frame, 0);
    out.pts_ns = GST_BUFFER_PTS_IS_VALID(buffer) ? static_cast<std::int64_t>(GST_BUFFER_PTS(buffer)) : -1;
    out.seq = s.seq++;
    return true;
  }
}

}  // namespace tgboa::ingest
