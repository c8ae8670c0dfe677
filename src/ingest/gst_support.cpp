#include "gst_support.hpp"

#include <cstdint>
#include <cstring>
#include <mutex>

#include "tgboa/core/config_error.hpp"

#if defined(__SANITIZE_THREAD__)
#include <sanitizer/tsan_interface.h>
#endif

namespace tgboa::ingest::detail {

void ensure_gst_init() {
  static std::once_flag once;
  std::call_once(once, [] { gst_init(nullptr, nullptr); });
}

namespace {
const char* package_of(std::string_view factory) {
  if (factory == "avdec_h264") return "gstreamer1.0-libav";
  if (factory == "x264enc") return "gstreamer1.0-plugins-ugly";
  if (factory == "h264parse" || factory == "jpegparse" || factory == "rtphdrextntp64" ||
      factory == "srtpdec" || factory == "srtpenc")
    return "gstreamer1.0-plugins-bad";
  if (factory == "appsink" || factory == "appsrc" || factory == "videoconvert" || factory == "videotestsrc" ||
      factory == "decodebin")
    return "gstreamer1.0-plugins-base";
  return "gstreamer1.0-plugins-good";
}
}  // namespace

GstElement* make_element(const char* factory, const char* name) {
  GstElement* element = gst_element_factory_make(factory, name);
  if (element == nullptr) {
    throw core::ConfigError("ingest", std::string("GStreamer element '") + factory + "' is not available (install " +
                                          package_of(factory) + ")");
  }
  return element;
}

std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  bool space = false;
  for (const char c : text) {
    if (c == '\n' || c == '\r' || c == '\t' || c == ' ') {
      space = !out.empty();
      continue;
    }
    if (space) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

std::string message_text(GstMessage* message) {
  GError* error = nullptr;
  gchar* debug = nullptr;
  if (GST_MESSAGE_TYPE(message) == GST_MESSAGE_ERROR) {
    gst_message_parse_error(message, &error, &debug);
  } else if (GST_MESSAGE_TYPE(message) == GST_MESSAGE_WARNING) {
    gst_message_parse_warning(message, &error, &debug);
  } else {
    return GST_MESSAGE_TYPE_NAME(message);
  }
  std::string text = GST_MESSAGE_SRC(message) != nullptr ? GST_OBJECT_NAME(GST_MESSAGE_SRC(message)) : "pipeline";
  text += ": ";
  text += error != nullptr ? error->message : "unknown error";
  if (debug != nullptr) {
    // The debug string starts with a source location; its last line is the useful part.
    std::string_view d(debug);
    const auto nl = d.rfind('\n');
    if (nl != std::string_view::npos) d = d.substr(nl + 1);
    if (d.size() > 160) d = d.substr(0, 160);
    text += " (";
    text += d;
    text += ")";
  }
  if (error != nullptr) g_error_free(error);
  g_free(debug);
  return one_line(text);
}

void tsan_release(const void* object) noexcept {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(const_cast<void*>(object));
#else
  (void)object;
#endif
}

void tsan_acquire(const void* object) noexcept {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(const_cast<void*>(object));
#else
  (void)object;
#endif
}

namespace {
#if defined(__SANITIZE_THREAD__)
GstBusSyncReply release_message(GstBus* /*bus*/, GstMessage* message, gpointer /*user_data*/) {
  tsan_release(message);
  return GST_BUS_PASS;
}
#endif
}  // namespace

GstBus* pipeline_bus(GstElement* pipeline) {
  GstBus* bus = gst_element_get_bus(pipeline);
#if defined(__SANITIZE_THREAD__)
  gst_bus_set_sync_handler(bus, &release_message, nullptr, nullptr);
#endif
  return bus;
}

GstMessage* pop_message(GstBus* bus, GstClockTime timeout, GstMessageType types) {
  GstMessage* message = gst_bus_timed_pop_filtered(bus, timeout, types);
  if (message != nullptr) tsan_acquire(message);
  return message;
}

namespace {
// Streaming thread (decodebin's autoplugging). Never throws.
void on_deep_element_added(GstBin*, GstBin*, GstElement* element, gpointer user) noexcept {
  GstElementFactory* factory = gst_element_get_factory(element);
  if (factory == nullptr || std::strcmp(gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(factory)), "avdec_h264") != 0) {
    return;
  }
  const auto packed = reinterpret_cast<std::uintptr_t>(user);
  const auto threads = static_cast<int>(packed >> 2);
  // The nick as a C string for GObject: the choice names are literals.
  const std::string_view type = decoder_thread_type_name(static_cast<DecoderThreadType>(packed & 3u));
  gst_util_set_object_arg(G_OBJECT(element), "thread-type", type.data());
  g_object_set(element, "max-threads", threads, nullptr);
}
}  // namespace

void configure_file_decoder(GstElement* bin, const IngestParams& params) {
  const std::uintptr_t packed = (static_cast<std::uintptr_t>(params.file_decoder_threads) << 2) |
                                static_cast<std::uintptr_t>(params.file_decoder_thread_type);
  g_signal_connect(bin, "deep-element-added", G_CALLBACK(&on_deep_element_added), reinterpret_cast<gpointer>(packed));
}

std::string pending_error(GstBus* bus) {
  GstMessage* message = pop_message(bus, 0, GST_MESSAGE_ERROR);
  if (message == nullptr) return {};
  std::string text = message_text(message);
  gst_message_unref(message);
  return text;
}

GstBuffer* gray_frame_buffer(const GstVideoInfo& info, const core::GrayView& y, std::int64_t pts_ns,
                             std::int64_t duration_ns) {
  GstBuffer* buffer = gst_buffer_new_allocate(nullptr, info.size, nullptr);
  GstVideoFrame frame;
  if (!gst_video_frame_map(&frame, &info, buffer, GST_MAP_WRITE)) {
    gst_buffer_unref(buffer);
    return nullptr;
  }
  auto* dst = static_cast<std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&frame, 0));
  const int dst_stride = GST_VIDEO_FRAME_PLANE_STRIDE(&frame, 0);
  for (int row = 0; row < y.height_px; ++row) {
    std::memcpy(dst + static_cast<std::ptrdiff_t>(row) * dst_stride, y.row(row), static_cast<std::size_t>(y.width_px));
  }
  for (guint plane = 1; plane < GST_VIDEO_FRAME_N_PLANES(&frame); ++plane) {
    auto* chroma = static_cast<std::uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(&frame, plane));
    const int stride = GST_VIDEO_FRAME_PLANE_STRIDE(&frame, plane);
    const int rows = GST_VIDEO_FRAME_COMP_HEIGHT(&frame, plane);
    std::memset(chroma, 128, static_cast<std::size_t>(stride) * static_cast<std::size_t>(rows));
  }
  gst_video_frame_unmap(&frame);
  GST_BUFFER_PTS(buffer) = static_cast<GstClockTime>(pts_ns);
  GST_BUFFER_DURATION(buffer) = static_cast<GstClockTime>(duration_ns);
  return buffer;
}

}  // namespace tgboa::ingest::detail
