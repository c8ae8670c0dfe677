#pragma once
// One decoded frame as VideoSource::run() hands it to its callback. The Y view
// points into GStreamer's buffer and is valid only during the callback: a
// stage that keeps the frame copies it into its own (pooled) buffer.
// Thread safety: a plain value, seen only by the ingest thread.

#include <cstdint>

#include "tgboa/core/gray_view.hpp"

namespace tgboa::ingest {

struct DecodedFrame {
  core::GrayView y;                 // the decoder's luma plane, 8 bit (stride may exceed width)
  std::int64_t pts_ns = -1;         // buffer PTS (stream time of the frame), -1 if unknown
  std::int64_t arrival_ns = 0;      // CLOCK_MONOTONIC right after the appsink handed the frame over
  std::uint64_t seq = 0;            // 0, 1, 2, ... per run(); gaps never appear here, drops are in the stats
  bool has_capture_time = false;    // the sender stamped an RFC 6051 NTP-64 capture time
  std::int64_t capture_ntp_ns = 0;  // sender capture time, ns since the NTP epoch 1900-01-01 (see ntp_time.hpp)
};

}  // namespace tgboa::ingest
