#include "tgboa/mavlink/link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/printable.hpp"

namespace tgboa::mavlink {
namespace {

constexpr std::string_view kExpectedForms = "expected udpin://ADDR:PORT, udpout://HOST:PORT or serial:///dev/ttyX:BAUD";
// Long enough for a /dev/serial/by-id/... path, short enough for one line.
constexpr std::size_t kUrlQuoteBytes = 160;

struct BaudRate {
  int rate;
  speed_t constant;
};
constexpr std::array<BaudRate, 14> kBaudRates{{{9600, B9600},
                                               {19200, B19200},
                                               {38400, B38400},
                                               {57600, B57600},
                                               {115200, B115200},
                                               {230400, B230400},
                                               {460800, B460800},
                                               {500000, B500000},
                                               {921600, B921600},
                                               {1000000, B1000000},
                                               {1500000, B1500000},
                                               {2000000, B2000000},
                                               {3000000, B3000000},
                                               {4000000, B4000000}}};

bool baud_constant(int rate, speed_t& out) {
  for (const BaudRate& b : kBaudRates) {
    if (b.rate == rate) {
      out = b.constant;
      return true;
    }
  }
  return false;
}

std::string supported_bauds() {
  std::string s;
  for (const BaudRate& b : kBaudRates) {
    if (!s.empty()) s += ", ";
    s += std::to_string(b.rate);
  }
  return s;
}

[[noreturn]] void bad_url(std::string_view url, const std::string& why) {
  throw core::ConfigError("", "bad link URL '" + core::printable(url, kUrlQuoteBytes) + "': " + why + "; " +
                                  std::string(kExpectedForms));
}

bool all_digits(std::string_view s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// Digits only and at most 7 of them, so the value cannot overflow an int;
// -1 when it is not a plain decimal number.
int small_number(std::string_view s) {
  if (!all_digits(s) || s.size() > 7) return -1;
  int v = 0;
  for (const char c : s) v = v * 10 + (c - '0');
  return v;
}

bool host_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' ||
         c == '_';
}

void parse_host_port(std::string_view url, std::string_view rest, LinkUrl& out) {
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos) bad_url(url, "missing :PORT");
  const std::string_view host = rest.substr(0, colon);
  const std::string_view port = rest.substr(colon + 1);
  if (host.empty()) bad_url(url, "empty host");
  for (const char c : host) {
    // A second ':' is an IPv6 literal, which the links do not speak.
    if (!host_char(c)) bad_url(url, "the host must be an IPv4 address or a host name");
  }
  if (port.empty()) bad_url(url, "missing port after ':'");
  const int p = small_number(port);
  if (p < 0) bad_url(url, "the port '" + core::printable(port, core::kQuoteMaxBytes) + "' is not a number");
  if (p < 1 || p > 65535) bad_url(url, "the port " + std::to_string(p) + " is outside 1..65535");
  out.host = std::string(host);
  out.port = static_cast<std::uint16_t>(p);
}

void parse_serial(std::string_view url, std::string_view rest, LinkUrl& out) {
  if (rest.empty() || rest.front() != '/') bad_url(url, "the serial device must be an absolute path (serial:///dev/ttyX:BAUD)");
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string_view::npos) bad_url(url, "missing :BAUD after the device (serial:///dev/ttyX:BAUD)");
  const std::string_view device = rest.substr(0, colon);
  const std::string_view baud = rest.substr(colon + 1);
  if (device.size() < 2 || device.back() == '/') bad_url(url, "no device path");
  const int b = small_number(baud);
  if (b < 0) bad_url(url, "the baud '" + core::printable(baud, core::kQuoteMaxBytes) + "' is not a number");
  speed_t unused{};
  if (!baud_constant(b, unused)) {
    bad_url(url, "unsupported baud " + std::to_string(b) + " (supported: " + supported_bauds() + ")");
  }
  out.device = std::string(device);
  out.baud = b;
}

std::string url_text(const LinkUrl& u) {
  switch (u.kind) {
    case LinkUrl::Kind::kUdpIn:
      return "udpin://" + u.host + ":" + std::to_string(u.port);
    case LinkUrl::Kind::kUdpOut:
      return "udpout://" + u.host + ":" + std::to_string(u.port);
    case LinkUrl::Kind::kSerial:
      return "serial://" + u.device + ":" + std::to_string(u.baud);
  }
  return "?";
}

std::string errno_text(int err) { return std::error_code(err, std::system_category()).message(); }

[[noreturn]] void os_failure(const LinkUrl& u, const std::string& what, int err) {
  throw std::runtime_error(core::printable(url_text(u), kUrlQuoteBytes) + ": " + what + ": " + errno_text(err));
}

// Owns one file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      reset();
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  void reset() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  [[nodiscard]] int get() const noexcept { return fd_; }

 private:
  int fd_ = -1;
};

// IPv4 address and port packed in one word, so the udpin receiver can publish
// the last speaker and the sender read it without a lock and without ever
// seeing an address from one datagram with the port of another.
// Bit 48 marks "a peer has spoken"; 0 means none yet.
using PackedPeer = std::uint64_t;
constexpr PackedPeer kPeerValid = PackedPeer{1} << 48;
static_assert(std::atomic<PackedPeer>::is_always_lock_free, "the udpin peer must be a lock-free atomic");

PackedPeer pack(const sockaddr_in& a) {
  return kPeerValid | (PackedPeer{ntohl(a.sin_addr.s_addr)} << 16) | PackedPeer{ntohs(a.sin_port)};
}
sockaddr_in unpack(PackedPeer p) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(static_cast<std::uint32_t>(p >> 16));
  a.sin_port = htons(static_cast<std::uint16_t>(p & 0xffffU));
  return a;
}

std::string endpoint_text(const sockaddr_in& a) {
  std::array<char, INET_ADDRSTRLEN> buf{};
  ::inet_ntop(AF_INET, &a.sin_addr, buf.data(), buf.size());
  return std::string(buf.data()) + ":" + std::to_string(ntohs(a.sin_port));
}

sockaddr_in resolve(const LinkUrl& u) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  hints.ai_protocol = IPPROTO_UDP;
  if (u.kind == LinkUrl::Kind::kUdpIn) hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(u.host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || res == nullptr) {
    const std::string why = rc == EAI_SYSTEM ? errno_text(errno) : std::string(::gai_strerror(rc));
    if (res != nullptr) ::freeaddrinfo(res);
    throw std::runtime_error(core::printable(url_text(u), kUrlQuoteBytes) + ": cannot resolve '" +
                             core::printable(u.host, core::kQuoteMaxBytes) + "' as IPv4: " + why);
  }
  sockaddr_in a{};
  std::memcpy(&a, res->ai_addr, sizeof a);
  ::freeaddrinfo(res);
  a.sin_port = htons(u.port);
  return a;
}

// The waiting every link shares: poll() on its own descriptor and on an
// eventfd that interrupt() bumps.
class PollingLink : public Link {
 public:
  void interrupt() noexcept override {
    const std::uint64_t one = 1;
    // Fails only when the counter would overflow, i.e. a wake-up is pending anyway.
    [[maybe_unused]] const ssize_t n = ::write(wake_.get(), &one, sizeof one);
  }

 protected:
  enum class Wait { kReady, kTimeout, kInterrupted };

  explicit PollingLink(const LinkUrl& url) : url_(url) {
    wake_ = Fd(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
    if (wake_.get() < 0) os_failure(url_, "cannot create an eventfd", errno);
  }

  // Waits until fd has something (revents says what), the timeout passes
  // (measured from the first call of this receive) or interrupt() was called.
  // An interrupt that comes while no receive() waits is kept: the next
  // receive() returns 0 at once, so a stop flag set before interrupt() is
  // never missed.
  Wait wait(int fd, std::chrono::steady_clock::time_point deadline, short& revents) {
    for (;;) {
      const auto now = std::chrono::steady_clock::now();
      const auto left = deadline > now ? std::chrono::ceil<std::chrono::milliseconds>(deadline - now)
                                       : std::chrono::milliseconds(0);
      std::array<pollfd, 2> fds{{{fd, POLLIN, 0}, {wake_.get(), POLLIN, 0}}};
      const int rc = ::poll(fds.data(), fds.size(), static_cast<int>(std::min<long long>(left.count(), 1 << 30)));
      if (rc < 0) {
        if (errno == EINTR) continue;
        fail("poll failed", errno);
      }
      if (fds[1].revents != 0) {
        std::uint64_t count = 0;
        [[maybe_unused]] const ssize_t n = ::read(wake_.get(), &count, sizeof count);
        return Wait::kInterrupted;
      }
      if (rc == 0) return Wait::kTimeout;
      revents = fds[0].revents;
      if ((revents & POLLNVAL) != 0) fail("the descriptor is not open", EBADF);
      return Wait::kReady;
    }
  }

  [[noreturn]] void fail(const std::string& what, int err) const { os_failure(url_, what, err); }

  LinkUrl url_;

 private:
  Fd wake_;
};

std::chrono::steady_clock::time_point deadline_after(std::chrono::milliseconds timeout) {
  // "Wait for ever" is often spelt milliseconds::max(), which would overflow
  // the clock's nanoseconds; a year is for ever enough.
  constexpr std::chrono::milliseconds kLongest = std::chrono::hours(24 * 365);
  return std::chrono::steady_clock::now() + std::clamp(timeout, std::chrono::milliseconds(0), kLongest);
}

// Socket errors that say something about the network or a peer (often an
// ICMP answer to an earlier datagram), not about this socket: the link goes on.
bool transient_socket_error(int err) {
  switch (err) {
    case EAGAIN:
    case EINTR:
    case ECONNREFUSED:
    case EHOSTUNREACH:
    case ENETUNREACH:
    case EHOSTDOWN:
    case ENETDOWN:
    case ENOBUFS:
    case ENOMEM:
    case EPERM:  // a firewall rule
      return true;
    default:
      return false;
  }
}

class UdpLink : public PollingLink {
 public:
  std::size_t receive(std::uint8_t* buf, std::size_t capacity, std::chrono::milliseconds timeout) override {
    if (capacity == 0) throw std::invalid_argument("Link::receive: capacity 0");
    const auto deadline = deadline_after(timeout);
    for (;;) {
      short revents = 0;
      if (wait(fd_.get(), deadline, revents) != Wait::kReady) return 0;
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd_.get(), buf, capacity, MSG_DONTWAIT | MSG_TRUNC,
                                   reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) {
        const int err = errno;
        if (!transient_socket_error(err)) fail("receive failed", err);
        // An ICMP error belongs to an earlier send: count it there.
        if (err != EAGAIN && err != EINTR) stats_.send_errors.fetch_add(1, std::memory_order_relaxed);
        continue;
      }
      std::size_t got = static_cast<std::size_t>(n);
      if (got > capacity) {
        // MSG_TRUNC returned the datagram's real length; its tail is gone.
        stats_.datagrams_truncated.fetch_add(1, std::memory_order_relaxed);
        got = capacity;
      }
      if (from_len >= sizeof from && from.sin_family == AF_INET) on_datagram_from(from);
      // An empty datagram still names its sender, but 0 must keep meaning
      // "timeout or interrupt" to the caller: wait on.
      if (got == 0) continue;
      stats_.bytes_received.fetch_add(got, std::memory_order_relaxed);
      return got;
    }
  }

 protected:
  UdpLink(const LinkUrl& url, sockaddr_in local) : PollingLink(url) {
    fd_ = Fd(::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, IPPROTO_UDP));
    if (fd_.get() < 0) fail("cannot create a UDP socket", errno);
    // No SO_REUSEADDR: on UDP it would let two links share a port silently.
    if (::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0) {
      fail("cannot bind " + endpoint_text(local), errno);
    }
    socklen_t len = sizeof local_;
    ::getsockname(fd_.get(), reinterpret_cast<sockaddr*>(&local_), &len);
  }

  virtual void on_datagram_from(const sockaddr_in& from) noexcept = 0;

  bool send_to(const std::uint8_t* data, std::size_t n, const sockaddr_in& to) noexcept {
    for (;;) {
      const ssize_t sent = ::sendto(fd_.get(), data, n, MSG_DONTWAIT | MSG_NOSIGNAL,
                                    reinterpret_cast<const sockaddr*>(&to), sizeof to);
      if (sent < 0 && errno == EINTR) continue;
      if (sent < 0 || static_cast<std::size_t>(sent) != n) {
        stats_.send_errors.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
      stats_.bytes_sent.fetch_add(n, std::memory_order_relaxed);
      return true;
    }
  }

  Fd fd_;
  sockaddr_in local_{};
};

class UdpInLink final : public UdpLink {
 public:
  UdpInLink(const LinkUrl& url, sockaddr_in local) : UdpLink(url, local) {}

  bool send(const std::uint8_t* data, std::size_t n) noexcept override {
    const PackedPeer p = peer_.load(std::memory_order_acquire);
    if (p == 0) {
      stats_.sends_without_peer.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    return send_to(data, n, unpack(p));
  }

  [[nodiscard]] std::string describe() const override {
    const PackedPeer p = peer_.load(std::memory_order_acquire);
    return "udpin " + endpoint_text(local_) + (p == 0 ? " (no peer yet)" : " (peer " + endpoint_text(unpack(p)) + ")");
  }

 private:
  void on_datagram_from(const sockaddr_in& from) noexcept override {
    const PackedPeer now = pack(from);
    // Only this (the receiving) thread writes peer_, so a plain load and a
    // store are enough; the sender only reads it.
    const PackedPeer before = peer_.load(std::memory_order_relaxed);
    if (now == before) return;
    if (before != 0) stats_.peer_changes.fetch_add(1, std::memory_order_relaxed);
    peer_.store(now, std::memory_order_release);
  }

  std::atomic<PackedPeer> peer_{0};
};

// Sends to one fixed address from an ephemeral port and, like MAVSDK's and
// mavlink-router's UDP client, takes what arrives at that port from any
// address: an autopilot may answer from another address than the one it was
// sent to (a broadcast destination, a multi-homed host). The socket is
// therefore not connect()ed, and Linux reports no ICMP "port unreachable"
// to it: sends to a port nobody listens on succeed and are simply lost.
class UdpOutLink final : public UdpLink {
 public:
  UdpOutLink(const LinkUrl& url, sockaddr_in remote) : UdpLink(url, any_port()), remote_(remote) {
    // A ground station is often reached at a subnet broadcast address
    // (udpout://192.168.1.255:14550); without this every send is EACCES.
    const int on = 1;
    if (::setsockopt(fd_.get(), SOL_SOCKET, SO_BROADCAST, &on, sizeof on) != 0) fail("cannot allow broadcast", errno);
  }

  bool send(const std::uint8_t* data, std::size_t n) noexcept override { return send_to(data, n, remote_); }

  [[nodiscard]] std::string describe() const override { return "udpout " + endpoint_text(remote_); }

 private:
  static sockaddr_in any_port() {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_ANY);
    a.sin_port = 0;
    return a;
  }
  void on_datagram_from(const sockaddr_in&) noexcept override {}

  sockaddr_in remote_;
};

class SerialLink final : public PollingLink {
 public:
  explicit SerialLink(const LinkUrl& url) : PollingLink(url) {
    speed_t speed{};
    baud_constant(url.baud, speed);  // validate() has rejected every other rate
    // O_NONBLOCK stays set: reads and writes never wait, poll() does the waiting.
    fd_ = Fd(::open(url.device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
    if (fd_.get() < 0) fail("cannot open " + core::printable(url.device, kUrlQuoteBytes), errno);
    termios tio{};
    if (::tcgetattr(fd_.get(), &tio) != 0) {
      const int err = errno;
      fail(err == ENOTTY ? "not a serial device" : "cannot read the terminal settings", err);
    }
    ::cfmakeraw(&tio);
    tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
    tio.c_cflag |= CS8 | CLOCAL | CREAD;
    tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0) fail("cannot set the baud", errno);
    if (::tcsetattr(fd_.get(), TCSANOW, &tio) != 0) fail("cannot apply the terminal settings", errno);
    // tcsetattr() succeeds when any one setting took; a driver that refused
    // the rate would otherwise talk at the wrong speed without a word.
    termios applied{};
    if (::tcgetattr(fd_.get(), &applied) != 0) fail("cannot read the terminal settings", errno);
    if (::cfgetospeed(&applied) != speed) fail("the device refused " + std::to_string(url.baud) + " baud", EINVAL);
    // Bytes queued before we opened belong to nobody's conversation.
    ::tcflush(fd_.get(), TCIOFLUSH);
  }

  // Writes what the output queue takes; when it is full the rest of this
  // call's bytes are dropped (a MAVLink parser resyncs on the next frame) and
  // the send counts as an error. Waiting would stall the sender behind a slow
  // radio; buffering would need memory after open.
  bool send(const std::uint8_t* data, std::size_t n) noexcept override {
    std::size_t done = 0;
    while (done < n) {
      const ssize_t w = ::write(fd_.get(), data + done, n - done);
      if (w > 0) {
        done += static_cast<std::size_t>(w);
        continue;
      }
      if (w < 0 && errno == EINTR) continue;
      break;
    }
    stats_.bytes_sent.fetch_add(done, std::memory_order_relaxed);
    if (done == n) return true;
    stats_.send_errors.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  std::size_t receive(std::uint8_t* buf, std::size_t capacity, std::chrono::milliseconds timeout) override {
    if (capacity == 0) throw std::invalid_argument("Link::receive: capacity 0");
    const auto deadline = deadline_after(timeout);
    for (;;) {
      short revents = 0;
      if (wait(fd_.get(), deadline, revents) != Wait::kReady) return 0;
      // Read even on POLLHUP/POLLERR: bytes that arrived before the hang-up
      // are still delivered, and read() tells why the device is gone.
      const ssize_t n = ::read(fd_.get(), buf, capacity);
      if (n > 0) {
        stats_.bytes_received.fetch_add(static_cast<std::size_t>(n), std::memory_order_relaxed);
        return static_cast<std::size_t>(n);
      }
      // A hung-up tty reads 0 (a pty whose master closed, a modem that
      // dropped carrier) or fails (EIO: a USB adapter unplugged).
      const bool hung_up = (revents & (POLLHUP | POLLERR)) != 0;
      if (n == 0) fail("the device hung up", EIO);
      const int err = errno;
      if (err == EAGAIN || err == EINTR) {
        // Without this a hung-up tty that reads EAGAIN would spin the receiver.
        if (hung_up) fail("the device hung up", EIO);
        continue;
      }
      fail(hung_up ? "the device hung up" : "the device failed", err);
    }
  }

  [[nodiscard]] std::string describe() const override {
    return "serial " + url_.device + " " + std::to_string(url_.baud);
  }

 private:
  Fd fd_;
};

void validate(const LinkUrl& u) {
  const std::string text = url_text(u);
  switch (u.kind) {
    case LinkUrl::Kind::kUdpIn:
    case LinkUrl::Kind::kUdpOut: {
      LinkUrl check;
      parse_host_port(text, text.substr(text.find("//") + 2), check);
      return;
    }
    case LinkUrl::Kind::kSerial: {
      LinkUrl check;
      parse_serial(text, text.substr(std::string_view("serial://").size()), check);
      return;
    }
  }
  bad_url(text, "unknown kind");
}

}  // namespace

LinkUrl parse_link_url(const std::string& url) {
  const std::string_view u(url);
  const std::size_t sep = u.find("://");
  if (sep == std::string_view::npos) bad_url(u, "no scheme");
  const std::string_view scheme = u.substr(0, sep);
  const std::string_view rest = u.substr(sep + 3);
  LinkUrl out;
  if (scheme == "udpin") {
    out.kind = LinkUrl::Kind::kUdpIn;
    parse_host_port(u, rest, out);
  } else if (scheme == "udpout") {
    out.kind = LinkUrl::Kind::kUdpOut;
    parse_host_port(u, rest, out);
  } else if (scheme == "serial") {
    out.kind = LinkUrl::Kind::kSerial;
    parse_serial(u, rest, out);
  } else {
    bad_url(u, "unknown scheme '" + core::printable(scheme, core::kQuoteMaxBytes) + "'");
  }
  return out;
}

std::unique_ptr<Link> open_link(const std::string& url) { return open_link(parse_link_url(url)); }

std::unique_ptr<Link> open_link(const LinkUrl& url) {
  // A hand-built LinkUrl gets the same checks as a parsed one.
  validate(url);
  switch (url.kind) {
    case LinkUrl::Kind::kUdpIn:
      return std::make_unique<UdpInLink>(url, resolve(url));
    case LinkUrl::Kind::kUdpOut:
      return std::make_unique<UdpOutLink>(url, resolve(url));
    case LinkUrl::Kind::kSerial:
      return std::make_unique<SerialLink>(url);
  }
  throw core::ConfigError("", "bad link URL: unknown kind");
}

}  // namespace tgboa::mavlink
