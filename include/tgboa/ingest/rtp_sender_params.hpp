#pragma once
// Settings of RtpSender: what the drone's camera side does, for loopback
// tests, benchmarks and tools. Defaults mirror pipelines/send-loopback.sh.

#include <string>

#include "tgboa/core/params.hpp"
#include "tgboa/ingest/ingest_params.hpp"

namespace tgboa::ingest {

struct RtpSenderParams {
  Codec codec = Codec::kH264;
  std::string host = "127.0.0.1";
  int port = 5000;
  int width_px = 640;
  int height_px = 480;
  int fps = 90;
  int bitrate_kbps = 8000;
  int key_int_frames = 30;
  int jpeg_quality = 85;
  int mtu_bytes = 1400;
  bool ntp_extension = true;
  int ntp_extension_id = 1;
  std::string srtp_key_file;
  SrtpCipher srtp_cipher = SrtpCipher::kAes128Icm;
  SrtpAuth srtp_auth = SrtpAuth::kHmacSha1_80;

  template <class V>
  void visit(V& v) {
    v.choice("codec", codec, kCodecChoices, "Encoder and RTP payload: h264 (x264, zerolatency) or jpeg");
    v.text("host", host, "Destination address");
    v.integer("port", port, {1, 65535}, "", "Destination UDP port");
    v.integer("width_px", width_px, {16, 8192}, "px", "Frame width");
    v.integer("height_px", height_px, {16, 8192}, "px", "Frame height");
    v.integer("fps", fps, {1, 1000}, "Hz", "Nominal frame rate (caps and PTS)");
    v.integer("bitrate_kbps", bitrate_kbps, {100, 200000}, "kbit/s", "x264 bitrate");
    v.integer("key_int_frames", key_int_frames, {1, 10000}, "frames",
              "Maximum distance between key frames: bounds recovery after loss");
    v.integer("jpeg_quality", jpeg_quality, {1, 100}, "", "jpegenc quality");
    v.integer("mtu_bytes", mtu_bytes, {256, 65000}, "B", "Largest RTP packet");
    v.flag("ntp_extension", ntp_extension, "Stamp each frame's capture time in the RFC 6051 NTP-64 extension");
    v.integer("ntp_extension_id", ntp_extension_id, {1, 14}, "", "Header extension id (extmap-N)");
    v.text("srtp_key_file", srtp_key_file, "SRTP master key + salt file (srtpenc); empty: plain RTP");
    v.choice("srtp_cipher", srtp_cipher, kSrtpCipherChoices, "SRTP cipher (must match the receiver)");
    v.choice("srtp_auth", srtp_auth, kSrtpAuthChoices, "SRTP authentication (must match the receiver)");
  }
  void validate() const {
    if (host.empty()) throw core::ConfigError("sender.host", "must not be empty");
    validate_srtp("sender", srtp_cipher, srtp_auth);
  }
};

}  // namespace tgboa::ingest
