#pragma once
// Encodes gray frames into an H.264 Matroska file: appsrc ! x264enc
// (zerolatency, ultrafast, like RtpSender) ! h264parse ! matroskamux !
// filesink. The file counterpart of RtpSender, with the same push()/finish()
// API: used by `tgboa bench` to make its seeded recording, and by tools.
// This header does not include GStreamer (pimpl).
//
// Threads: open(), push(), finish() and the destructor from one thread (the
// owner's). GStreamer encodes on its own streaming threads.
// Errors: open() throws core::ConfigError (one line naming the key:
// writer.path, writer, or the missing element); push()/finish() report
// failures (false / an error Status), never throw.

#include <cstdint>
#include <memory>
#include <string>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/ingest/status.hpp"

namespace tgboa::ingest {

class VideoFileWriter {
 public:
  // What the file holds. Defaults match RtpSenderParams, so a recording and
  // a live stream of the same frames are encoded alike.
  struct Settings {
    int width_px = 640;
    int height_px = 480;
    int fps = 90;
    int bitrate_kbps = 8000;
    int key_int_frames = 30;
  };

  // Creates (truncates) the file and starts the encoder. The directory must exist.
  [[nodiscard]] static VideoFileWriter open(const std::string& path, const Settings& settings);

  VideoFileWriter(VideoFileWriter&& other) noexcept;
  VideoFileWriter& operator=(VideoFileWriter&& other) noexcept;
  VideoFileWriter(const VideoFileWriter&) = delete;
  VideoFileWriter& operator=(const VideoFileWriter&) = delete;
  // Without finish() the file is abandoned unfinalised (no EOS, no index).
  ~VideoFileWriter();

  // Encodes one frame (its Y plane; chroma is neutral grey) with this PTS.
  // The frame must have the configured size. Blocks while the encoder's
  // input queue is full (a few frames), so memory stays bounded. Returns
  // false once the pipeline has failed (see finish()).
  bool push(const core::GrayView& y, std::int64_t pts_ns);

  // Sends end-of-stream, waits (bounded) until the muxer has written and
  // finalised the file, and stops the pipeline.
  Status finish();

  // Frames accepted by push().
  [[nodiscard]] std::uint64_t frames() const noexcept;

  struct Impl;

 private:
  explicit VideoFileWriter(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tgboa::ingest
