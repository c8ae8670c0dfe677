#include "tgboa/ingest/video_file_writer.hpp"

#include <gst/app/gstappsrc.h>
#include <gst/video/video.h>

#include <cstring>
#include <filesystem>
#include <utility>

#include "gst_support.hpp"
#include "tgboa/core/config_error.hpp"

namespace tgboa::ingest {

struct VideoFileWriter::Impl {
  Settings settings;
  std::string path;
  GstElement* pipeline = nullptr;  // owned
  GstBus* bus = nullptr;           // owned
  GstElement* appsrc = nullptr;    // owned by pipeline
  GstVideoInfo info{};
  std::uint64_t frames = 0;
  bool failed = false;
  bool finished = false;

  Impl() { detail::ensure_gst_init(); }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (pipeline != nullptr) {
      gst_element_set_state(pipeline, GST_STATE_NULL);
      gst_object_unref(pipeline);
    }
    if (bus != nullptr) gst_object_unref(bus);
  }

  GstElement* add(const char* factory, const char* name) {
    GstElement* element = detail::make_element(factory, name);
    gst_bin_add(GST_BIN(pipeline), element);
    return element;
  }
};

VideoFileWriter::VideoFileWriter(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
VideoFileWriter::VideoFileWriter(VideoFileWriter&& other) noexcept = default;
VideoFileWriter& VideoFileWriter::operator=(VideoFileWriter&& other) noexcept = default;
VideoFileWriter::~VideoFileWriter() = default;

VideoFileWriter VideoFileWriter::open(const std::string& path, const Settings& settings) {
  if (settings.width_px < 16 || settings.height_px < 16 || settings.width_px > 8192 || settings.height_px > 8192 ||
      settings.width_px % 2 != 0 || settings.height_px % 2 != 0) {
    throw core::ConfigError("writer", "frame size must be even and in [16, 8192]");
  }
  if (settings.fps < 1 || settings.fps > 1000) throw core::ConfigError("writer", "fps must be in [1, 1000]");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (path.empty() || (!dir.empty() && !std::filesystem::is_directory(dir, ec))) {
    throw core::ConfigError("writer.path", path + ": directory does not exist");
  }
  auto impl = std::make_unique<Impl>();
  Impl& s = *impl;
  s.settings = settings;
  s.path = path;
  s.pipeline = gst_pipeline_new("file-writer");
  s.bus = detail::pipeline_bus(s.pipeline);

  gst_video_info_set_format(&s.info, GST_VIDEO_FORMAT_I420, static_cast<guint>(settings.width_px),
                            static_cast<guint>(settings.height_px));
  s.info.fps_n = settings.fps;
  s.info.fps_d = 1;
  GstCaps* caps = gst_video_info_to_caps(&s.info);
  s.appsrc = s.add("appsrc", "src");
  // Not live (a file has no clock to keep up with); a bounded queue that
  // blocks push(), so the encoder sets the pace and memory stays bounded.
  g_object_set(s.appsrc, "caps", caps, "format", GST_FORMAT_TIME, "is-live", FALSE, "block", TRUE, "max-bytes",
               static_cast<guint64>(4 * s.info.size), nullptr);
  gst_caps_unref(caps);

  GstElement* encoder = s.add("x264enc", "encoder");
  // The live sender's settings (RtpSender): the recording decodes like the stream.
  gst_util_set_object_arg(G_OBJECT(encoder), "tune", "zerolatency");
  gst_util_set_object_arg(G_OBJECT(encoder), "speed-preset", "ultrafast");
  g_object_set(encoder, "bitrate", static_cast<guint>(settings.bitrate_kbps), "key-int-max", settings.key_int_frames,
               nullptr);
  GstElement* parse = s.add("h264parse", "parse");
  GstElement* mux = s.add("matroskamux", "mux");
  GstElement* sink = s.add("filesink", "filesink");
  g_object_set(sink, "location", path.c_str(), "sync", FALSE, "async", FALSE, nullptr);
  if (!gst_element_link_many(s.appsrc, encoder, parse, mux, sink, nullptr)) {
    throw core::ConfigError("writer", "cannot link the file writer pipeline");
  }
  if (gst_element_set_state(s.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    const std::string why = detail::pending_error(s.bus);
    throw core::ConfigError("writer.path",
                            path + ": cannot start: " + (why.empty() ? std::string("state change failed") : why));
  }
  return VideoFileWriter(std::move(impl));
}

bool VideoFileWriter::push(const core::GrayView& y, std::int64_t pts_ns) {
  Impl& s = *impl_;
  if (s.failed || s.finished) return false;
  if (y.width_px != s.settings.width_px || y.height_px != s.settings.height_px || y.data == nullptr) {
    s.failed = true;
    return false;
  }
  GstBuffer* buffer = detail::gray_frame_buffer(s.info, y, pts_ns, 1'000'000'000LL / s.settings.fps);
  if (buffer == nullptr) {
    s.failed = true;
    return false;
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
  ++s.frames;
  return true;
}

Status VideoFileWriter::finish() {
  Impl& s = *impl_;
  if (s.finished) return Status::error("writer: already finished");
  s.finished = true;
  gst_app_src_end_of_stream(GST_APP_SRC(s.appsrc));
  // The queue in front of the encoder holds a few frames, so draining is quick;
  // the bound only matters if the encoder hung.
  constexpr GstClockTime kDrainTimeout = 30 * GST_SECOND;
  GstMessage* m = detail::pop_message(s.bus, kDrainTimeout,
                                             static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
  Status result = Status::end_of_stream();
  if (m == nullptr) {
    result = Status::error("writer " + s.path + ": timed out finalising the file");
  } else if (GST_MESSAGE_TYPE(m) == GST_MESSAGE_ERROR) {
    result = Status::error("writer " + s.path + ": " + detail::message_text(m));
  }
  if (m != nullptr) gst_message_unref(m);
  gst_element_set_state(s.pipeline, GST_STATE_NULL);
  return result;
}

std::uint64_t VideoFileWriter::frames() const noexcept { return impl_->frames; }

}  // namespace tgboa::ingest
