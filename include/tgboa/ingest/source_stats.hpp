#pragma once
// Counters of one VideoSource, copied out by VideoSource::stats() from any
// thread (atomics plus a live read of the jitter buffer). Every drop and error
// the ingest layer can see is here.

#include <cstdint>
#include <string>

namespace tgboa::ingest {

struct SourceStats {
  std::uint64_t frames_pulled = 0;        // handed to the callback
  std::uint64_t frames_reached_sink = 0;  // decoded frames that arrived at the appsink
  std::uint64_t frames_dropped_at_sink = 0;  // reached the sink but never pulled (live drop=true, or left at stop)
  std::uint64_t frames_discarded_damaged = 0;  // decoded after a packet loss, before an intact key frame
  std::uint64_t caps_changes = 0;         // size or format changed mid-stream
  std::uint64_t bus_errors = 0;
  std::uint64_t warnings = 0;             // every bus warning (includes decoder and jitter buffer ones)
  std::uint64_t decoder_warnings = 0;     // warnings posted by the decoder: frames it could not decode
  std::uint64_t qos_events = 0;
  std::uint64_t frames_with_capture_time = 0;
  int width_px = 0;
  int height_px = 0;
  std::string caps;                       // last negotiated caps of the appsink
  std::string last_warning;               // one line
  // From rtpjitterbuffer's "stats" (zero for files and test patterns).
  std::uint64_t rtp_packets_pushed = 0;
  std::uint64_t rtp_packets_lost = 0;
  std::uint64_t rtp_packets_late = 0;
  std::uint64_t rtp_packets_duplicate = 0;
  std::uint64_t rtp_avg_jitter_ns = 0;
  // From the RTP gate in front of the jitter buffer (rtp_gate).
  std::uint64_t rtp_invalid_packets = 0;  // datagrams that are not RTP
  std::uint64_t rtp_foreign_packets = 0;  // RTP of another payload type or SSRC
  std::uint64_t rtp_ssrc_changes = 0;     // the sender restarted with a new SSRC
  // From srtpdec's pads (srtp_key_file set; all zero and srtp false otherwise).
  // Every datagram into srtpdec is srtp_packets; each one it drops is exactly
  // one of the three others. docs/ingest.md (SRTP) says how they are told apart.
  bool srtp = false;
  std::uint64_t srtp_packets = 0;          // datagrams into srtpdec
  std::uint64_t srtp_auth_failures = 0;    // tag did not verify (wrong key, forged, corrupted, not SRTP at all)
  std::uint64_t srtp_replays = 0;          // index already authenticated in the replay window, or below it
  std::uint64_t srtp_streams_refused = 0;  // a new SSRC while srtp_max_streams contexts existed
};

}  // namespace tgboa::ingest
