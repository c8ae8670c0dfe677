#include "support/udp_fault_relay.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>

namespace tgboa::testing {

namespace {

using Clock = std::chrono::steady_clock;

int udp_socket(int rcvbuf_bytes) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(std::string("relay: socket: ") + std::strerror(errno));
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf_bytes, sizeof rcvbuf_bytes);
  ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &rcvbuf_bytes, sizeof rcvbuf_bytes);
  return fd;
}

sockaddr_in loopback(int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  return a;
}

// Uniform in [0, 1) from 24 bits of the generator: the same sequence on every
// standard library (std::uniform_real_distribution is not specified exactly).
double unit(std::mt19937& rng) { return static_cast<double>(rng() >> 8) * (1.0 / 16777216.0); }

struct Pending {
  Clock::time_point due;
  std::uint64_t order;  // index of the datagram as received
  std::uint64_t tie;    // schedule order: equal due times keep their order
  bool corrupted;
  std::vector<std::uint8_t> data;
};
struct Later {
  bool operator()(const Pending& a, const Pending& b) const {
    return a.due != b.due ? a.due > b.due : a.tie > b.tie;
  }
};

}  // namespace

std::size_t rtp_payload_offset(const std::uint8_t* data, std::size_t size) noexcept {
  if (size < 12 || (data[0] >> 6) != 2) return 0;
  std::size_t off = 12 + 4 * static_cast<std::size_t>(data[0] & 0x0f);
  if ((data[0] & 0x10) != 0) {
    if (off + 4 > size) return 0;
    off += 4 + 4 * ((static_cast<std::size_t>(data[off + 2]) << 8) | data[off + 3]);
  }
  return off <= size ? off : 0;
}

UdpFaultRelay::UdpFaultRelay(int target_port, const FaultProfile& faults, std::chrono::milliseconds max_lifetime,
                             std::uint64_t max_datagrams)
    : faults_(faults), max_lifetime_(max_lifetime), max_datagrams_(max_datagrams), target_port_(target_port) {
  constexpr int kBufferBytes = 4 << 20;
  in_fd_ = udp_socket(kBufferBytes);
  sockaddr_in addr = loopback(0);
  if (::bind(in_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(in_fd_);
    throw std::runtime_error(std::string("relay: bind: ") + std::strerror(errno));
  }
  socklen_t len = sizeof addr;
  ::getsockname(in_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  try {
    out_fd_ = udp_socket(kBufferBytes);
  } catch (...) {
    ::close(in_fd_);
    throw;
  }
  recent_.resize(kRecentKept);
  thread_ = std::thread([this] { run(); });
}

UdpFaultRelay::~UdpFaultRelay() {
  stop();
  ::close(in_fd_);
  ::close(out_fd_);
}

void UdpFaultRelay::stop() noexcept {
  stop_.store(true, std::memory_order_relaxed);
  if (thread_.joinable()) thread_.join();
}

RelayCounters UdpFaultRelay::counters() const noexcept {
  constexpr auto r = std::memory_order_relaxed;
  return {c_.received.load(r),   c_.forwarded.load(r), c_.dropped.load(r),
          c_.duplicated.load(r), c_.corrupted.load(r), c_.reordered.load(r),
          c_.overflow.load(r),   c_.discarded_at_stop.load(r), c_.send_errors.load(r)};
}

std::vector<std::vector<std::uint8_t>> UdpFaultRelay::recent(std::size_t n) const {
  std::lock_guard lock(recent_mutex_);
  std::vector<std::vector<std::uint8_t>> out;
  n = std::min(n, recent_.size());
  for (std::size_t i = 0; i < recent_.size() && out.size() < n; ++i) {
    const auto& d = recent_[(recent_next_ + recent_.size() - n + i) % recent_.size()];
    if (!d.empty()) out.push_back(d);
  }
  return out;
}

void UdpFaultRelay::run() {
  constexpr auto r = std::memory_order_relaxed;
  std::mt19937 rng(faults_.seed);
  std::priority_queue<Pending, std::vector<Pending>, Later> pending;
  std::vector<std::uint8_t> buf(65536);
  const sockaddr_in target = loopback(target_port_);
  const auto deadline = Clock::now() + max_lifetime_;
  const auto jitter_us = static_cast<std::uint32_t>(std::max(0, faults_.jitter_ms) * 1000);
  std::uint64_t order = 0;
  std::uint64_t tie = 0;
  std::uint64_t max_order_sent = 0;
  bool sent_any = false;

  while (!stop_.load(r)) {
    auto now = Clock::now();
    if (now >= deadline) break;
    // Wait for input or the next due datagram, at most 5 ms.
    auto wait = std::chrono::microseconds(5000);
    if (!pending.empty()) {
      wait = std::min(wait, std::chrono::duration_cast<std::chrono::microseconds>(pending.top().due - now));
    }
    if (wait.count() < 0) wait = std::chrono::microseconds(0);
    pollfd pfd{in_fd_, POLLIN, 0};
    const timespec ts{0, static_cast<long>(wait.count()) * 1000};
    const int ready = ::ppoll(&pfd, 1, &ts, nullptr);
    now = Clock::now();
    if (ready > 0 && (pfd.revents & POLLIN) != 0) {
      for (int i = 0; i < 256; ++i) {  // drain a burst, bounded
        const ssize_t n = ::recv(in_fd_, buf.data(), buf.size(), MSG_DONTWAIT);
        if (n < 0) break;
        const auto size = static_cast<std::size_t>(n);
        const std::uint64_t received = c_.received.fetch_add(1, r) + 1;
        if (received > max_datagrams_) {
          stop_.store(true, r);
          break;
        }
        const std::uint64_t index = order++;
        if (unit(rng) < faults_.loss) {
          c_.dropped.fetch_add(1, r);
          continue;
        }
        std::vector<std::uint8_t> data(buf.begin(), buf.begin() + n);
        bool corrupted = false;
        if (faults_.corrupt > 0 && unit(rng) < faults_.corrupt) {
          const std::size_t off = rtp_payload_offset(data.data(), size);
          // Keep the NAL/FU headers (2 bytes) so the damage reaches the decoder.
          if (off > 0 && size > off + 2) {
            const int flips = 1 + static_cast<int>(rng() % 8);
            for (int f = 0; f < flips; ++f) {
              data[off + 2 + rng() % (size - off - 2)] ^= static_cast<std::uint8_t>(1 + rng() % 255);
            }
            c_.corrupted.fetch_add(1, r);
            corrupted = true;
          }
        }
        const int copies = unit(rng) < faults_.duplicate ? 2 : 1;
        if (copies == 2) c_.duplicated.fetch_add(1, r);
        for (int k = 0; k < copies; ++k) {
          if (pending.size() >= kMaxInFlight) {
            c_.overflow.fetch_add(1, r);
            continue;
          }
          const auto delay = std::chrono::microseconds(jitter_us == 0 ? 0 : rng() % (jitter_us + 1));
          pending.push(Pending{now + delay, index, tie++, corrupted, k + 1 == copies ? std::move(data) : data});
        }
      }
    }
    while (!pending.empty() && pending.top().due <= now) {
      const Pending& p = pending.top();
      const ssize_t sent = ::sendto(out_fd_, p.data.data(), p.data.size(), 0,
                                    reinterpret_cast<const sockaddr*>(&target), sizeof target);
      if (sent < 0) {
        c_.send_errors.fetch_add(1, r);
      } else {
        c_.forwarded.fetch_add(1, r);
        if (!p.corrupted) {
          // Kept only once sent, so a copy made from it always arrives after the original.
          std::lock_guard lock(recent_mutex_);
          recent_[recent_next_] = p.data;
          recent_next_ = (recent_next_ + 1) % recent_.size();
        }
        if (sent_any && p.order < max_order_sent) c_.reordered.fetch_add(1, r);
        max_order_sent = std::max(max_order_sent, p.order);
        sent_any = true;
      }
      pending.pop();
    }
  }
  c_.discarded_at_stop.fetch_add(pending.size(), r);
}

}  // namespace tgboa::testing
