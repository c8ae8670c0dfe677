#pragma once
// A seeded UDP relay on 127.0.0.1 that misbehaves like a bad link: it drops,
// delays (uniform 0..jitter_ms per copy, which reorders), duplicates and
// corrupts datagrams on their way to a target port. These machines' kernels
// have no netem, so the fault tests put this between RtpSender and the
// receiver. It keeps the last few datagrams it forwarded undamaged for
// RtpGarbage to make corrupted copies of.
//
// Bounded: it lives at most max_lifetime, relays at most max_datagrams, and
// holds at most kMaxInFlight delayed datagrams (beyond that a datagram is
// dropped and counted as overflow). Its thread polls with a timeout of at
// most 5 ms, so stop() returns within a few milliseconds; datagrams still
// delayed at stop() are discarded (counted).
//
// Threads: construct, stop(), the destructor from one thread (the test's);
// counters() and recent() from any thread. The relay runs its own thread.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace tgboa::testing {

struct FaultProfile {
  double loss = 0.0;       // probability that a datagram is dropped
  int jitter_ms = 0;       // each copy forwarded after a uniform extra delay in [0, jitter_ms]
  double duplicate = 0.0;  // probability that a (not dropped) datagram is forwarded twice
  double corrupt = 0.0;    // probability that an RTP datagram's payload bytes are damaged (header kept)
  std::uint32_t seed = 1;
};

struct RelayCounters {
  std::uint64_t received = 0;    // datagrams read from the listening socket
  std::uint64_t forwarded = 0;   // datagrams sent on (duplicates included)
  std::uint64_t dropped = 0;     // lost on purpose (loss)
  std::uint64_t duplicated = 0;  // extra copies scheduled
  std::uint64_t corrupted = 0;   // payloads damaged
  std::uint64_t reordered = 0;   // sent after a datagram that was received later than it
  std::uint64_t overflow = 0;    // dropped because kMaxInFlight were already delayed
  std::uint64_t discarded_at_stop = 0;
  std::uint64_t send_errors = 0;
};

class UdpFaultRelay {
 public:
  static constexpr std::size_t kMaxInFlight = 8192;
  static constexpr std::size_t kRecentKept = 64;

  // Binds 127.0.0.1:<free port> and starts relaying to 127.0.0.1:target_port.
  // Throws std::runtime_error when a socket cannot be made.
  UdpFaultRelay(int target_port, const FaultProfile& faults,
                std::chrono::milliseconds max_lifetime = std::chrono::seconds(60),
                std::uint64_t max_datagrams = 2'000'000);
  ~UdpFaultRelay();
  UdpFaultRelay(const UdpFaultRelay&) = delete;
  UdpFaultRelay& operator=(const UdpFaultRelay&) = delete;

  // The port senders should send to.
  [[nodiscard]] int port() const noexcept { return port_; }
  // Stops relaying; idempotent.
  void stop() noexcept;
  [[nodiscard]] RelayCounters counters() const noexcept;
  // Copies of up to n of the most recent datagrams forwarded undamaged, oldest first.
  [[nodiscard]] std::vector<std::vector<std::uint8_t>> recent(std::size_t n) const;

 private:
  void run();

  struct Counter {
    std::atomic<std::uint64_t> received{0}, forwarded{0}, dropped{0}, duplicated{0}, corrupted{0}, reordered{0},
        overflow{0}, discarded_at_stop{0}, send_errors{0};
  };

  FaultProfile faults_;
  std::chrono::milliseconds max_lifetime_;
  std::uint64_t max_datagrams_;
  int in_fd_ = -1;
  int out_fd_ = -1;
  int port_ = 0;
  int target_port_ = 0;
  Counter c_;
  std::atomic<bool> stop_{false};
  mutable std::mutex recent_mutex_;
  std::vector<std::vector<std::uint8_t>> recent_;  // ring of kRecentKept
  std::size_t recent_next_ = 0;
  std::thread thread_;
};

// Offset of the RTP payload in a datagram (fixed header, CSRCs, header
// extension), or 0 when it is not a plausible RTP packet.
[[nodiscard]] std::size_t rtp_payload_offset(const std::uint8_t* data, std::size_t size) noexcept;

}  // namespace tgboa::testing
