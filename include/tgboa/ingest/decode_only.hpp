#pragma once
// The decoder alone on a recorded file: the physical limit that fast replay
// (`tgboa replay --fast`) is measured against. The same elements as
// VideoSource::open_file (filesrc ! decodebin, with the same
// file_decoder_threads / file_decoder_thread_type), ending in a fakesink
// that does nothing with the frames (sync=false): every cycle left over is
// the decoder's. `tgboa bench` runs it beside fast replay on the same file.
//
// Threading: decode_only() blocks the caller's thread until end of stream
// (GStreamer's streaming threads do the work) and may be called from any
// thread; concurrent calls are independent.

#include <cstdint>
#include <string>

#include "tgboa/ingest/ingest_params.hpp"

namespace tgboa::ingest {

struct DecodeOnlyResult {
  std::uint64_t frames = 0;  // decoded frames that reached the sink
  double wall_s = 0.0;       // PLAYING -> end of stream
  double cpu_s = 0.0;        // this process, all threads, over the same span
  std::string decoder;       // the decoder decodebin chose, e.g. "avdec_h264"
  // Its threading at end of stream, read from the element (-1 / "": it has
  // no such property): what file_decoder_threads and _thread_type became.
  int decoder_max_threads = -1;
  std::string decoder_thread_type;
  [[nodiscard]] double fps() const noexcept { return wall_s > 0.0 ? static_cast<double>(frames) / wall_s : 0.0; }
  [[nodiscard]] double cpu_ms_per_frame() const noexcept {
    return frames > 0 ? 1e3 * cpu_s / static_cast<double>(frames) : 0.0;
  }
};

// Decodes all of `path`. Throws core::ConfigError("ingest.file", ...) for a
// missing or undecodable file and std::runtime_error when the stream fails
// or takes longer than timeout_s.
[[nodiscard]] DecodeOnlyResult decode_only(const std::string& path, const IngestParams& params,
                                           double timeout_s = 600.0);

}  // namespace tgboa::ingest
