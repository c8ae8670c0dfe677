#pragma once
// Private helpers shared by the GStreamer users in src/ingest: one-time
// initialisation, element creation with a clear error, and bus message text.

#include <gst/gst.h>
#include <gst/video/video.h>

#include <string>
#include <string_view>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/ingest/ingest_params.hpp"

namespace tgboa::ingest::detail {

// gst_init() exactly once per process (std::call_once); any thread.
void ensure_gst_init();

// Creates an element; throws core::ConfigError("ingest", ...) naming the
// missing element and the Debian package that provides it.
[[nodiscard]] GstElement* make_element(const char* factory, const char* name);

// Collapses whitespace runs (newlines included) into single spaces.
[[nodiscard]] std::string one_line(std::string_view text);

// "<element>: <message> (<debug detail>)" for ERROR and WARNING messages.
[[nodiscard]] std::string message_text(GstMessage* message);

// GStreamer hands buffers and bus messages between threads through GMutex
// queues. GLib's mutexes are futexes ThreadSanitizer cannot see, so under
// TSan each handoff is declared: release where the object is handed over
// (in the producing thread), acquire where it is taken. No-ops otherwise.
void tsan_release(const void* object) noexcept;
void tsan_acquire(const void* object) noexcept;

// The pipeline's bus (a new reference). Under TSan a sync handler declares
// every message posted to it as released by the posting thread.
[[nodiscard]] GstBus* pipeline_bus(GstElement* pipeline);

// gst_bus_timed_pop_filtered (timeout 0: do not wait) followed by the TSan
// acquire matching pipeline_bus's release. Every message our code reads must
// come from here, never from gst_bus_pop directly. Any thread.
[[nodiscard]] GstMessage* pop_message(GstBus* bus, GstClockTime timeout, GstMessageType types);

// Pops messages until an error is found or the bus is empty; returns its text or "".
[[nodiscard]] std::string pending_error(GstBus* bus);

// Sets the file settings' threading (file_decoder_threads,
// file_decoder_thread_type) on every avdec_h264 that decodebin creates
// inside `bin` (deep-element-added), before it starts decoding. Call before
// the pipeline leaves NULL. The settings travel in the signal's user data,
// so nothing has to outlive the call.
void configure_file_decoder(GstElement* bin, const IngestParams& params);

// A new raw frame of `info`'s format (planar YUV, e.g. I420) holding y as its
// luma plane and neutral grey (128) chroma, with PTS and duration set; the
// encoders of RtpSender and VideoFileWriter take it. nullptr if the buffer
// cannot be mapped. y must have info's size.
[[nodiscard]] GstBuffer* gray_frame_buffer(const GstVideoInfo& info, const core::GrayView& y, std::int64_t pts_ns,
                                           std::int64_t duration_ns);

}  // namespace tgboa::ingest::detail
