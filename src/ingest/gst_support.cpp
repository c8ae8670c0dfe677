#include "gst_support.hpp"

#include <mutex>

#include "tgboa/core/config_error.hpp"

namespace tgboa::ingest::detail {

void ensure_gst_init() {
  static std::once_flag once;
  std::call_once(once, [] { gst_init(nullptr, nullptr); });
}

namespace {
const char* package_of(std::string_view factory) {
  if (factory == "avdec_h264") return "gstreamer1.0-libav";
  if (factory == "x264enc") return "gstreamer1.0-plugins-ugly";
  if (factory == "h264parse" || factory == "jpegparse" || factory == "rtphdrextntp64") return "gstreamer1.0-plugins-bad";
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

std::string pending_error(GstBus* bus) {
  GstMessage* message = gst_bus_pop_filtered(bus, GST_MESSAGE_ERROR);
  if (message == nullptr) return {};
  std::string text = message_text(message);
  gst_message_unref(message);
  return text;
}

}  // namespace tgboa::ingest::detail
