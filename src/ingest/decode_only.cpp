#include "tgboa/ingest/decode_only.hpp"

#include <atomic>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string_view>

#include "gst_support.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/core/config_error.hpp"

namespace tgboa::ingest {

namespace {

struct Counts {
  std::atomic<std::uint64_t> frames{0};
  std::mutex mutex;
  std::string decoder;  // guarded by mutex
  GstElement* decoder_element = nullptr;  // our reference, guarded by mutex
  GstElement* sink_element = nullptr;  // where decodebin's video pad links (owned by the pipeline)
  Counts() = default;
  Counts(const Counts&) = delete;
  Counts& operator=(const Counts&) = delete;
  ~Counts() {
    if (decoder_element != nullptr) gst_object_unref(decoder_element);
  }
};

// fakesink's streaming thread.
GstPadProbeReturn count_buffer(GstPad*, GstPadProbeInfo*, gpointer user) noexcept {
  static_cast<Counts*>(user)->frames.fetch_add(1, std::memory_order_relaxed);
  return GST_PAD_PROBE_OK;
}

// decodebin's streaming thread: links the first raw video pad to the sink.
void on_pad_added(GstElement*, GstPad* pad, gpointer user) noexcept {
  auto* counts = static_cast<Counts*>(user);
  GstPad* sink_pad = gst_element_get_static_pad(counts->sink_element, "sink");
  if (sink_pad == nullptr) return;
  if (!gst_pad_is_linked(sink_pad)) {
    GstCaps* caps = gst_pad_get_current_caps(pad);
    if (caps == nullptr) caps = gst_pad_query_caps(pad, nullptr);
    const GstStructure* st = caps != nullptr ? gst_caps_get_structure(caps, 0) : nullptr;
    if (st != nullptr && gst_structure_has_name(st, "video/x-raw")) gst_pad_link(pad, sink_pad);
    if (caps != nullptr) gst_caps_unref(caps);
  }
  gst_object_unref(sink_pad);
}

// Autoplugging thread: remembers which decoder decodebin chose.
void on_element_added(GstBin*, GstBin*, GstElement* element, gpointer user) noexcept {
  GstElementFactory* factory = gst_element_get_factory(element);
  if (factory == nullptr) return;
  const char* klass = gst_element_factory_get_metadata(factory, GST_ELEMENT_METADATA_KLASS);
  if (klass == nullptr || std::string_view(klass).find("Decoder") == std::string_view::npos) return;
  auto* counts = static_cast<Counts*>(user);
  std::lock_guard lock(counts->mutex);
  if (counts->decoder.empty()) {
    counts->decoder = gst_plugin_feature_get_name(GST_PLUGIN_FEATURE(factory));
    counts->decoder_element = GST_ELEMENT(gst_object_ref(element));
  }
}

// The threading the decoder ran with, read back from the element itself, so
// that the figures say what decoded rather than what was asked for.
void read_threading(GstElement* decoder, DecodeOnlyResult& r) {
  if (decoder == nullptr) return;
  GObjectClass* klass = G_OBJECT_GET_CLASS(decoder);
  if (g_object_class_find_property(klass, "max-threads") != nullptr) {
    gint threads = 0;
    g_object_get(decoder, "max-threads", &threads, nullptr);
    r.decoder_max_threads = threads;
  }
  GParamSpec* type = g_object_class_find_property(klass, "thread-type");
  if (type != nullptr && G_IS_PARAM_SPEC_FLAGS(type)) {
    GValue value = G_VALUE_INIT;
    g_value_init(&value, type->value_type);
    g_object_get_property(G_OBJECT(decoder), "thread-type", &value);
    const guint flags = g_value_get_flags(&value);
    GFlagsClass* fc = G_PARAM_SPEC_FLAGS(type)->flags_class;
    if (flags == 0) {
      r.decoder_thread_type = "auto";
    } else {
      const GFlagsValue* v = g_flags_get_first_value(fc, flags);
      r.decoder_thread_type = v != nullptr ? v->value_nick : "?";
    }
    g_value_unset(&value);
  }
}

// Owns the pipeline and the bus; stops the pipeline on every way out.
struct Pipeline {
  GstElement* pipeline = nullptr;
  GstBus* bus = nullptr;
  Pipeline() = default;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;
  ~Pipeline() {
    if (pipeline != nullptr) {
      gst_element_set_state(pipeline, GST_STATE_NULL);
      gst_object_unref(pipeline);
    }
    if (bus != nullptr) gst_object_unref(bus);
  }
  GstElement* add(const char* factory, const char* name) const {
    GstElement* element = detail::make_element(factory, name);
    gst_bin_add(GST_BIN(pipeline), element);
    return element;
  }
};

}  // namespace

DecodeOnlyResult decode_only(const std::string& path, const IngestParams& params, double timeout_s) {
  std::error_code ec;
  if (path.empty() || !std::filesystem::is_regular_file(path, ec)) {
    throw core::ConfigError("ingest.file", path + ": no such file");
  }
  detail::ensure_gst_init();
  // Declared before the pipeline, so destroyed after it: the streaming
  // threads that write counts are gone by then.
  Counts counts;
  Pipeline p;
  p.pipeline = gst_pipeline_new("decode-only");
  p.bus = detail::pipeline_bus(p.pipeline);
  GstElement* src = p.add("filesrc", "filesrc");
  g_object_set(src, "location", path.c_str(), nullptr);
  GstElement* decode = p.add("decodebin", "decodebin");
  GstCaps* stop_caps = gst_caps_from_string("video/x-raw");
  g_object_set(decode, "caps", stop_caps, nullptr);
  gst_caps_unref(stop_caps);
  GstElement* sink = p.add("fakesink", "sink");
  g_object_set(sink, "sync", FALSE, "async", TRUE, nullptr);
  counts.sink_element = sink;
  if (!gst_element_link(src, decode)) throw std::runtime_error("decode-only: cannot link filesrc to decodebin");
  detail::configure_file_decoder(p.pipeline, params);
  g_signal_connect(p.pipeline, "deep-element-added", G_CALLBACK(&on_element_added), &counts);
  g_signal_connect(decode, "pad-added", G_CALLBACK(&on_pad_added), &counts);
  GstPad* sink_pad = gst_element_get_static_pad(sink, "sink");
  gst_pad_add_probe(sink_pad, GST_PAD_PROBE_TYPE_BUFFER, &count_buffer, &counts, nullptr);
  gst_object_unref(sink_pad);

  const std::int64_t t0 = core::monotonic_ns();
  const double cpu0 = core::process_cpu_s();
  if (gst_element_set_state(p.pipeline, GST_STATE_PLAYING) == GST_STATE_CHANGE_FAILURE) {
    std::string why = detail::pending_error(p.bus);
    throw core::ConfigError("ingest.file", path + ": not a decodable video file: " + (why.empty() ? "cannot play" : why));
  }
  const auto deadline_ns = t0 + static_cast<std::int64_t>(timeout_s * 1e9);
  for (;;) {
    GstMessage* msg = detail::pop_message(p.bus, 100 * GST_MSECOND,
                                          static_cast<GstMessageType>(GST_MESSAGE_EOS | GST_MESSAGE_ERROR));
    if (msg != nullptr) {
      const bool eos = GST_MESSAGE_TYPE(msg) == GST_MESSAGE_EOS;
      const std::string why = eos ? std::string() : detail::message_text(msg);
      gst_message_unref(msg);
      if (eos) break;
      if (counts.frames.load() == 0) throw core::ConfigError("ingest.file", path + ": not a decodable video file: " + why);
      throw std::runtime_error("decode-only: " + path + ": " + why);
    }
    if (core::monotonic_ns() > deadline_ns) {
      throw std::runtime_error("decode-only: " + path + ": no end of stream within " + std::to_string(timeout_s) + " s");
    }
  }
  DecodeOnlyResult r;
  r.wall_s = static_cast<double>(core::monotonic_ns() - t0) / 1e9;
  r.cpu_s = core::process_cpu_s() - cpu0;
  gst_element_set_state(p.pipeline, GST_STATE_NULL);  // the streaming threads are gone: counts are final
  r.frames = counts.frames.load();
  {
    std::lock_guard lock(counts.mutex);
    r.decoder = counts.decoder;
    read_threading(counts.decoder_element, r);
  }
  return r;
}

}  // namespace tgboa::ingest
