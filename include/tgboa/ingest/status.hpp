#pragma once
// How VideoSource::run() (or RtpSender::finish()) ended: stopped on request
// (ok), end of stream (ok, eos), or an error with one line naming the
// GStreamer element and its message. Thread safety: a plain value.

#include <string>
#include <utility>

namespace tgboa::ingest {

struct Status {
  bool ok = true;
  bool eos = false;
  std::string message;  // empty when ok; one line otherwise

  [[nodiscard]] static Status stopped() { return {}; }
  [[nodiscard]] static Status end_of_stream() { return {true, true, {}}; }
  [[nodiscard]] static Status error(std::string message) { return {false, false, std::move(message)}; }
};

}  // namespace tgboa::ingest
