#pragma once
// A bounded, seeded generator of bad traffic for an RTP port: random
// datagrams, truncated RTP headers, RTP with a wrong payload type, RTP from a
// second sender (another SSRC, the right payload type, its own sequence),
// and copies of real packets (tapped from a UdpFaultRelay) whose H.264
// payload bytes are corrupted. Sent from its own thread at a set rate.
//
// Bounded: at most max_datagrams, at most max_duration; stop() returns
// within a millisecond or two (the pacing wait is interruptible).
//
// Threads: construct, stop(), the destructor from one thread; counters()
// from any thread.

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

namespace tgboa::testing {

class UdpFaultRelay;

enum class GarbageKind : int { kRandom = 0, kTruncatedRtp, kWrongPayloadType, kSecondSsrc, kCorruptedCopy };
inline constexpr int kGarbageKinds = 5;

struct GarbageMix {
  // Relative weights of the kinds, in GarbageKind order.
  std::array<double, kGarbageKinds> weights{1, 1, 1, 1, 1};
  double rate_hz = 500;
  std::uint32_t seed = 7;
  std::uint8_t payload_type = 96;        // the stream's, for second-SSRC packets and copies
  std::uint8_t wrong_payload_type = 33;  // MP2T: what a misconfigured camera might send
  std::uint32_t second_ssrc = 0x5ec0d55c;
  std::uint64_t max_datagrams = 200'000;
  std::chrono::milliseconds max_duration{std::chrono::seconds(30)};
  std::chrono::milliseconds start_delay{0};  // e.g. until the real stream is locked
};

class RtpGarbage {
 public:
  // Starts sending to 127.0.0.1:target_port. `tap` (may be null) provides the
  // real packets for kCorruptedCopy; without one (or before it has any) such
  // a slot sends a random datagram instead. Throws std::runtime_error.
  RtpGarbage(int target_port, const GarbageMix& mix, const UdpFaultRelay* tap = nullptr);
  ~RtpGarbage();
  RtpGarbage(const RtpGarbage&) = delete;
  RtpGarbage& operator=(const RtpGarbage&) = delete;

  void stop() noexcept;  // idempotent
  // Datagrams sent of each kind (a kCorruptedCopy slot without a tapped packet counts as kRandom).
  [[nodiscard]] std::array<std::uint64_t, kGarbageKinds> sent() const noexcept;
  [[nodiscard]] std::uint64_t total_sent() const noexcept;

 private:
  void run();

  GarbageMix mix_;
  int target_port_;
  const UdpFaultRelay* tap_;
  int fd_ = -1;
  std::array<std::atomic<std::uint64_t>, kGarbageKinds> sent_{};
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace tgboa::testing
