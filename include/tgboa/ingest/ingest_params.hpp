#pragma once
// Settings of the ingest layer (GStreamer: RTP/UDP or file -> decoded Y plane).
// Every value here decides latency or robustness of the live path; docs/ingest.md
// explains each one. Defaults suit a drone streaming 640x480 H.264 at 90 fps
// over a local link: a 5 ms jitter buffer (GStreamer's 200 ms default would
// exceed the whole 26-30 ms budget), slice threading in the decoder (frame
// threading holds frames back), a 2-deep appsink that drops the oldest frame.
// Read once at start-up; the hot path never looks a setting up by name.

#include <array>
#include <string>
#include <string_view>

#include "tgboa/core/params.hpp"
#include "tgboa/ingest/srtp_params.hpp"

namespace tgboa::ingest {

enum class Codec { kH264, kJpeg };

// avdec_h264's thread-type for files (replay). Frame threading decodes one
// frame per thread in parallel and so holds that many frames back: the one
// way to spread a single-slice recording over the cores, never the live
// path's choice. Slice threading holds nothing back but needs a sliced
// stream (docs/ingest.md, "Decoder threading").
enum class DecoderThreadType { kAuto, kFrame, kSlice };

inline constexpr std::array<core::Choice<DecoderThreadType>, 3> kDecoderThreadTypeChoices{{
    {"auto", DecoderThreadType::kAuto},
    {"frame", DecoderThreadType::kFrame},
    {"slice", DecoderThreadType::kSlice},
}};

// The setting's name for a thread type, which is also avdec_h264's nick for
// its thread-type flag (GstLibAVVidDecThreadType), so one table serves both.
[[nodiscard]] constexpr std::string_view decoder_thread_type_name(DecoderThreadType type) noexcept {
  for (const auto& c : kDecoderThreadTypeChoices) {
    if (c.value == type) return c.name;
  }
  return "auto";
}

inline constexpr std::array<core::Choice<Codec>, 2> kCodecChoices{{
    {"h264", Codec::kH264},
    {"jpeg", Codec::kJpeg},
}};

// The RFC 6051 64-bit NTP timestamp header extension (sender capture time).
inline constexpr const char* kNtp64ExtensionUri = "urn:ietf:params:rtp-hdrext:ntp-64";

struct IngestParams {
  Codec codec = Codec::kH264;
  std::string bind_address = "0.0.0.0";
  int h264_payload_type = 96;
  int jpeg_payload_type = 26;
  int udp_buffer_bytes = 4 * 1024 * 1024;
  bool udp_reuse_address = false;
  bool rtp_gate = true;
  int jitter_latency_ms = 5;
  bool jitter_drop_on_latency = false;
  bool jitter_do_lost = true;
  bool wait_for_keyframe = true;
  bool drop_damaged_frames = true;
  int decoder_threads = 1;
  int decoder_max_errors = -1;
  int file_decoder_threads = 0;
  DecoderThreadType file_decoder_thread_type = DecoderThreadType::kAuto;
  bool output_corrupt = false;
  bool ntp_capture_time = true;
  int ntp_extension_id = 1;
  int appsink_max_buffers = 2;
  int pull_timeout_ms = 20;
  bool convert_fallback = true;
  std::string srtp_key_file;
  SrtpCipher srtp_cipher = SrtpCipher::kAes128Icm;
  SrtpAuth srtp_auth = SrtpAuth::kHmacSha1_80;
  int srtp_replay_window = 1024;
  int srtp_max_streams = 16;

  template <class V>
  void visit(V& v) {
    v.choice("codec", codec, kCodecChoices, "RTP payload of the live stream: h264 (RFC 6184) or jpeg (RFC 2435)");
    v.text("bind_address", bind_address,
           "Local address udpsrc binds to; 0.0.0.0 receives on every interface (a drone), 127.0.0.1 loopback only");
    v.integer("h264_payload_type", h264_payload_type, {0, 127}, "",
              "RTP payload type of H.264 packets (dynamic, as the sender's rtph264pay pt)");
    v.integer("jpeg_payload_type", jpeg_payload_type, {0, 127}, "", "RTP payload type of JPEG packets (26 is static)");
    v.integer("udp_buffer_bytes", udp_buffer_bytes, {0, 256 * 1024 * 1024}, "B",
              "Kernel receive buffer (SO_RCVBUF) of the socket; 0 keeps the system default. Capped by "
              "net.core.rmem_max: a small buffer loses packets of a key frame burst");
    v.flag("udp_reuse_address", udp_reuse_address,
           "SO_REUSEADDR on the socket; off, so a second receiver on the same port fails instead of silently "
           "sharing it");
    v.flag("rtp_gate", rtp_gate,
           "Drop datagrams that are not RTP of the configured payload type and packets of SSRCs other than "
           "the stream's, before they reach the jitter buffer. H.264: the stream is the first SSRC whose packet "
           "opens a key frame (an SPS); JPEG: the first with 3 consecutive packets. Another SSRC takes over once "
           "the locked one is silent for 200 ms or outnumbered 4:1");
    v.integer("jitter_latency_ms", jitter_latency_ms, {0, 2000}, "ms",
              "rtpjitterbuffer latency: how long a gap may wait for a late or reordered packet. GStreamer's default "
              "200 ms is far beyond the frame budget");
    v.flag("jitter_drop_on_latency", jitter_drop_on_latency,
           "Drop the oldest packet whenever the jitter buffer holds more than its latency. Off: a decoder stall of "
           "one frame (its start-up) would otherwise drop a packet and, with wait_for_keyframe, a whole GOP; "
           "freshness is enforced at the appsink instead");
    v.flag("jitter_do_lost", jitter_do_lost,
           "The jitter buffer tells the depayloader about lost packets, so it discards a broken frame at once");
    v.flag("wait_for_keyframe", wait_for_keyframe,
           "After packet loss the H.264 depayloader waits for the next key frame instead of passing a damaged "
           "stream to the decoder");
    v.flag("drop_damaged_frames", drop_damaged_frames,
           "RTP: after a lost packet, withhold frames from the decoder until a key frame that followed no further "
           "loss (the decoder conceals a missing slice silently, and a concealed frame can show a wrong free set); "
           "counted as discarded_damaged");
    v.integer("decoder_threads", decoder_threads, {0, 64}, "threads",
              "avdec_h264 max-threads with thread-type=slice (live); 0 = one per core. Frame threading is never "
              "used live: it delays every frame by one frame per thread");
    v.integer("file_decoder_threads", file_decoder_threads, {0, 64}, "threads",
              "Replay: avdec_h264 max-threads for a recorded file; 0 = libav's choice (one per core)");
    v.choice("file_decoder_thread_type", file_decoder_thread_type, kDecoderThreadTypeChoices,
             "Replay: avdec_h264 thread-type for a recorded file. auto and frame decode a frame per thread in "
             "parallel (the only way a single-slice stream parallelises); slice "
             "parallelises within a frame and holds none back");
    v.integer("decoder_max_errors", decoder_max_errors, {-1, 1 << 30}, "errors",
              "Consecutive decode errors before the stream fails (avdec_h264/jpegdec max-errors); -1 never fails, "
              "errors are counted and the stream recovers at the next key frame");
    v.flag("output_corrupt", output_corrupt,
           "Pass frames the decoder marks as corrupt (concealed); off, a damaged frame is dropped rather than "
           "showing phantom obstacles to the detector");
    v.flag("ntp_capture_time", ntp_capture_time,
           "Accept the RFC 6051 NTP-64 header extension (sender capture time) and report it per frame; harmless "
           "when the sender does not send it");
    v.integer("ntp_extension_id", ntp_extension_id, {1, 14}, "",
              "Header extension id of NTP-64 (extmap-N); must match the sender");
    v.integer("appsink_max_buffers", appsink_max_buffers, {1, 64}, "frames",
              "Decoded frames queued at the appsink. Live: the oldest is dropped when full (freshness over "
              "completeness). Replay: the decoder blocks (every frame processed)");
    v.integer("pull_timeout_ms", pull_timeout_ms, {1, 1000}, "ms",
              "How long one pull waits for a frame; bounds how fast run() notices stop()");
    v.flag("convert_fallback", convert_fallback,
           "Allow a videoconvert (passthrough for planar YUV/GRAY8, converting only other formats to planar YUV) "
           "so an unusual decoder output still yields a Y plane");
    v.text("srtp_key_file", srtp_key_file,
           "SRTP master key + salt (RFC 3711) for live RTP, in a file readable only by its owner (hex or raw; "
           "`tgboa keygen srtp FILE`). Empty: plain RTP. Set: every packet is authenticated by srtpdec before the "
           "RTP gate and the jitter buffer; failures and replays are dropped and counted");
    v.choice("srtp_cipher", srtp_cipher, kSrtpCipherChoices,
             "SRTP cipher; the key file holds 30 (aes-128-icm), 46 (aes-256-icm), 28 (aes-128-gcm) or 44 "
             "(aes-256-gcm) bytes. Must match the sender");
    v.choice("srtp_auth", srtp_auth, kSrtpAuthChoices,
             "SRTP authentication tag: hmac-sha1-80 (RFC 3711 default), hmac-sha1-32; null only with GCM");
    v.integer("srtp_replay_window", srtp_replay_window, {64, 32768}, "packets",
              "srtpdec's replay window: a packet older than the newest authenticated one by more than this, or "
              "one already seen within it, is a replay");
    v.integer("srtp_max_streams", srtp_max_streams, {1, 1024}, "SSRCs",
              "Most SSRCs srtpdec keeps a crypto context for in one run; packets of further SSRCs are dropped "
              "unauthenticated (srtp_streams_refused), so a flood of forged SSRCs cannot grow memory");
  }

  void validate() const {
    if (bind_address.empty()) throw core::ConfigError("ingest.bind_address", "must not be empty (use 0.0.0.0 for any)");
    if (codec == Codec::kH264 && h264_payload_type < 96) {
      throw core::ConfigError("ingest.h264_payload_type", "H.264 uses a dynamic payload type (96..127)");
    }
    validate_srtp("ingest", srtp_cipher, srtp_auth);
  }
};

}  // namespace tgboa::ingest
