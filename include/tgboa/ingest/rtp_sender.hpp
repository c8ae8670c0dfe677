#pragma once
// Encodes gray frames and sends them as RTP over UDP: appsrc ! x264enc
// (zerolatency) | jpegenc ! rtph264pay config-interval=-1 | rtpjpegpay !
// [srtpenc] ! udpsink. With ntp_extension each frame carries its capture time
// in the RFC 6051 NTP-64 header extension, which VideoSource reports per
// frame. With srtp_key_file every packet is SRTP (RFC 3711) under that key.
// Used by loopback tests, benchmarks and tools: the counterpart of a drone.
//
// Threads: open(), push(), finish() and the destructor from one thread.
// Errors: open() throws core::ConfigError (a bad key file too, naming
// sender.srtp_key_file); push()/finish() report failures.

#include <cstdint>
#include <memory>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/ingest/rtp_sender_params.hpp"
#include "tgboa/ingest/status.hpp"

namespace tgboa::ingest {

class RtpSender {
 public:
  [[nodiscard]] static RtpSender open(const RtpSenderParams& params);

  RtpSender(RtpSender&& other) noexcept;
  RtpSender& operator=(RtpSender&& other) noexcept;
  RtpSender(const RtpSender&) = delete;
  RtpSender& operator=(const RtpSender&) = delete;
  ~RtpSender();

  // Sends one frame (its Y plane; chroma is neutral grey). The frame must
  // have the configured size. capture_ntp_ns < 0 means "now" (realtime_ntp_ns).
  // Does not pace: the caller decides the rate. Returns false once the
  // pipeline has failed (see finish()).
  bool push(const core::GrayView& y, std::int64_t pts_ns, std::int64_t capture_ntp_ns = -1);

  // Sends end-of-stream, waits (bounded) until everything left the socket and
  // stops the pipeline.
  Status finish();

  struct Impl;

 private:
  explicit RtpSender(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tgboa::ingest
