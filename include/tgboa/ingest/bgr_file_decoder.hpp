#pragma once
// The stock decode path a user would write to get OpenCV frames from a
// recording: filesrc ! matroskademux ! h264parse ! avdec_h264 (libav's
// default threading) ! videoconvert ! video/x-raw,format=BGR ! appsink.
// Exists for `tgboa bench`, which times it beside our Y-plane path; the
// real-time pipeline never converts to BGR (docs/design.md, Data flow). This
// header does not include GStreamer (pimpl).
//
// Threads: open(), next(), the destructor and moves from one thread (the
// caller's). GStreamer demuxes and decodes on its own streaming threads, at
// most appsink_max_buffers frames ahead of next().
// Errors: open() throws core::ConfigError (decoder.file: missing file, not
// H.264 in Matroska, a missing element); next() reports a stream error in
// its Status.

#include <cstdint>
#include <memory>
#include <string>

#include "tgboa/ingest/status.hpp"

namespace tgboa::ingest {

class BgrFileDecoder {
 public:
  // One decoded, converted frame. Pixels are valid until the next call to
  // next() or the decoder's destruction.
  struct Frame {
    const std::uint8_t* data = nullptr;  // packed B, G, R
    int width_px = 0;
    int height_px = 0;
    std::ptrdiff_t stride_bytes = 0;
    std::int64_t pts_ns = -1;
    std::uint64_t seq = 0;  // 0, 1, ... in decode order
  };

  // Prerolls (decodes the first frame), so a bad file fails here.
  [[nodiscard]] static BgrFileDecoder open(const std::string& path, int appsink_max_buffers = 2);

  BgrFileDecoder(BgrFileDecoder&& other) noexcept;
  BgrFileDecoder& operator=(BgrFileDecoder&& other) noexcept;
  BgrFileDecoder(const BgrFileDecoder&) = delete;
  BgrFileDecoder& operator=(const BgrFileDecoder&) = delete;
  ~BgrFileDecoder();

  // Blocks until the next frame. true: `out` holds it. false: end of stream
  // (status ok and eos) or an error (status says which, one line).
  bool next(Frame& out, Status& status);

  struct Impl;

 private:
  explicit BgrFileDecoder(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tgboa::ingest
