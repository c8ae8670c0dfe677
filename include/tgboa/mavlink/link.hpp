#pragma once
// Byte transports for MAVLink, named the way MAVSDK names them:
//   udpin://ADDR:PORT     bind ADDR:PORT and listen; replies go to the peer
//                         that spoke last (nothing is sent before one has)
//   udpout://HOST:PORT    send to HOST:PORT from an ephemeral port; receives
//                         what comes back to that port from any address (as
//                         MAVSDK and mavlink-router do: an autopilot may
//                         answer from another address than the one it was
//                         sent to)
//   serial:///dev/ttyX:BAUD   a serial port, raw (termios), 8N1, no flow control
//                         (BAUD one of 9600 .. 4000000, required)
// HOST/ADDR is an IPv4 address or a name resolved once, at open.
// A datagram or a read carries any number of MAVLink bytes; framing is the
// parser's (codec.hpp).
//
// Threading: send() from one thread and receive() from one thread (they may
// be different threads, at the same time); interrupt(), describe() and
// stats() from any thread. Destroy the link only after both have returned
// (interrupt() the receiver, join it). send(), receive() and interrupt() do
// not allocate after open_link() (describe() builds its string; a receive()
// that throws builds its message).
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace tgboa::mavlink {

struct LinkUrl {
  enum class Kind { kUdpIn, kUdpOut, kSerial };
  Kind kind = Kind::kUdpIn;
  std::string host;        // udp: numeric IPv4 address or a name resolved once at open
  std::uint16_t port = 0;  // udp
  std::string device;      // serial: /dev/ttyX
  int baud = 0;            // serial: a termios rate (9600 .. 4000000)
};

// Throws core::ConfigError with a one-line message naming the URL on a bad one.
[[nodiscard]] LinkUrl parse_link_url(const std::string& url);

struct LinkStats {
  std::atomic<std::uint64_t> bytes_sent{0};
  std::atomic<std::uint64_t> bytes_received{0};
  std::atomic<std::uint64_t> send_errors{0};   // the OS refused a datagram/write (counted, not thrown)
  std::atomic<std::uint64_t> sends_without_peer{0};  // udpin before any peer spoke: dropped
  std::atomic<std::uint64_t> peer_changes{0};  // udpin: the last speaker changed address or port
  std::atomic<std::uint64_t> datagrams_truncated{0};  // udp: a datagram larger than receive()'s capacity lost its tail
};

class Link {
 public:
  virtual ~Link() = default;
  Link(const Link&) = delete;
  Link& operator=(const Link&) = delete;

  // Sends n bytes (one datagram for udp); false (counted) when it could not.
  // Never blocks: a full socket buffer drops the datagram; a full serial
  // queue drops the bytes that did not fit (the parser resyncs). The sender
  // thread only.
  virtual bool send(const std::uint8_t* data, std::size_t n) noexcept = 0;
  // Waits up to timeout for bytes; returns how many were written to buf
  // (0 on timeout or interrupt). One udp datagram per call: give it room for
  // the largest (65507 bytes; MAVLink senders keep them far smaller). ICMP
  // errors about earlier sends are counted as send_errors, not thrown.
  // Errors that end the link (a serial device hung up or gone, a closed
  // descriptor) throw std::runtime_error with one line naming the URL. The
  // receiver thread only; capacity 0 is std::invalid_argument.
  virtual std::size_t receive(std::uint8_t* buf, std::size_t capacity, std::chrono::milliseconds timeout) = 0;
  // Wakes a blocked receive() (it returns 0 at once); any thread. If no
  // receive() is waiting, the next one returns 0 at once: set a stop flag,
  // then interrupt(), and the receiver cannot miss it.
  virtual void interrupt() noexcept = 0;

  [[nodiscard]] virtual std::string describe() const = 0;  // e.g. "udpin 0.0.0.0:14540 (peer 127.0.0.1:50123)"
  [[nodiscard]] const LinkStats& stats() const noexcept { return stats_; }

 protected:
  Link() = default;
  LinkStats stats_;
};

// Opens the link a URL names. Throws core::ConfigError (bad URL) or
// std::runtime_error (cannot bind/open: the OS's reason in one line).
[[nodiscard]] std::unique_ptr<Link> open_link(const std::string& url);
[[nodiscard]] std::unique_ptr<Link> open_link(const LinkUrl& url);

}  // namespace tgboa::mavlink
