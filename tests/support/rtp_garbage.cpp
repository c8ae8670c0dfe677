#include "support/rtp_garbage.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/udp_fault_relay.hpp"

namespace tgboa::testing {

namespace {

void put_rtp_header(std::vector<std::uint8_t>& d, std::uint8_t pt, bool marker, std::uint16_t seq, std::uint32_t ts,
                    std::uint32_t ssrc) {
  d.resize(std::max<std::size_t>(d.size(), 12));
  d[0] = 0x80;
  d[1] = static_cast<std::uint8_t>((marker ? 0x80 : 0) | (pt & 0x7f));
  d[2] = static_cast<std::uint8_t>(seq >> 8);
  d[3] = static_cast<std::uint8_t>(seq);
  for (int i = 0; i < 4; ++i) d[4 + i] = static_cast<std::uint8_t>(ts >> (24 - 8 * i));
  for (int i = 0; i < 4; ++i) d[8 + i] = static_cast<std::uint8_t>(ssrc >> (24 - 8 * i));
}

void fill_random(std::vector<std::uint8_t>& d, std::size_t from, std::mt19937& rng) {
  for (std::size_t i = from; i < d.size(); ++i) d[i] = static_cast<std::uint8_t>(rng());
}

}  // namespace

RtpGarbage::RtpGarbage(int target_port, const GarbageMix& mix, const UdpFaultRelay* tap)
    : mix_(mix), target_port_(target_port), tap_(tap) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("garbage: socket: ") + std::strerror(errno));
  thread_ = std::thread([this] { run(); });
}

RtpGarbage::~RtpGarbage() {
  stop();
  ::close(fd_);
}

void RtpGarbage::stop() noexcept {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

std::array<std::uint64_t, kGarbageKinds> RtpGarbage::sent() const noexcept {
  std::array<std::uint64_t, kGarbageKinds> out{};
  for (int i = 0; i < kGarbageKinds; ++i) out[static_cast<std::size_t>(i)] = sent_[static_cast<std::size_t>(i)].load();
  return out;
}

std::uint64_t RtpGarbage::total_sent() const noexcept {
  const auto s = sent();
  return std::accumulate(s.begin(), s.end(), std::uint64_t{0});
}

void RtpGarbage::run() {
  std::mt19937 rng(mix_.seed);
  std::discrete_distribution<int> pick(mix_.weights.begin(), mix_.weights.end());
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  to.sin_port = htons(static_cast<std::uint16_t>(target_port_));
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / std::max(1.0, mix_.rate_hz)));
  const auto start = std::chrono::steady_clock::now() + mix_.start_delay;
  const auto deadline = start + mix_.max_duration;
  auto next = start;
  std::uint16_t second_seq = static_cast<std::uint16_t>(rng());
  std::uint32_t second_ts = rng();
  std::vector<std::uint8_t> d;
  d.reserve(2048);
  for (std::uint64_t n = 0; n < mix_.max_datagrams; ++n) {
    {
      std::unique_lock lock(mutex_);
      if (cv_.wait_until(lock, next, [this] { return stop_; })) return;
    }
    if (std::chrono::steady_clock::now() >= deadline) return;
    next += period;
    auto kind = static_cast<GarbageKind>(pick(rng));
    d.clear();
    switch (kind) {
      case GarbageKind::kRandom:
        d.resize(1 + rng() % 1400);
        fill_random(d, 0, rng);
        break;
      case GarbageKind::kTruncatedRtp:
        // A valid first byte and payload type, cut inside the fixed header,
        // or a header whose CSRC count / extension runs past the end.
        d.resize(1 + rng() % 11);
        fill_random(d, 0, rng);
        d[0] = 0x80;
        if (d.size() > 1) d[1] = mix_.payload_type;
        if (rng() % 2 == 0) {
          d.resize(12 + rng() % 8);
          put_rtp_header(d, mix_.payload_type, false, static_cast<std::uint16_t>(rng()), rng(), rng());
          d[0] = static_cast<std::uint8_t>(0x80 | 0x10 | 0x0f);  // 15 CSRCs and an extension: far past the end
        }
        break;
      case GarbageKind::kWrongPayloadType:
        d.resize(12 + rng() % 1300);
        fill_random(d, 12, rng);
        put_rtp_header(d, mix_.wrong_payload_type, rng() % 2 == 0, static_cast<std::uint16_t>(rng()), rng(), rng());
        break;
      case GarbageKind::kSecondSsrc:
        // A second camera on the same port: plausible FU-A fragments of its own stream.
        d.resize(14 + rng() % 1300);
        fill_random(d, 12, rng);
        d[12] = 0x7c;  // FU-A indicator, NRI 3
        d[13] = static_cast<std::uint8_t>(rng() % 2 == 0 ? 0x85 : 0x01);  // start of an IDR, or a slice fragment
        put_rtp_header(d, mix_.payload_type, rng() % 8 == 0, second_seq++, second_ts, mix_.second_ssrc);
        if (rng() % 8 == 0) second_ts += 1000;
        break;
      case GarbageKind::kCorruptedCopy: {
        bool have = false;
        if (tap_ != nullptr) {
          auto recent = tap_->recent(UdpFaultRelay::kRecentKept);
          if (!recent.empty()) {
            d = std::move(recent[rng() % recent.size()]);
            const std::size_t off = rtp_payload_offset(d.data(), d.size());
            if (off > 0 && d.size() > off) {
              const int flips = 1 + static_cast<int>(rng() % 16);
              for (int f = 0; f < flips; ++f) d[off + rng() % (d.size() - off)] ^= static_cast<std::uint8_t>(1 + rng() % 255);
              have = true;
            }
          }
        }
        if (!have) {
          kind = GarbageKind::kRandom;
          d.resize(1 + rng() % 1400);
          fill_random(d, 0, rng);
        }
        break;
      }
    }
    if (::sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) >= 0) {
      sent_[static_cast<std::size_t>(kind)].fetch_add(1, std::memory_order_relaxed);
    }
  }
}

}  // namespace tgboa::testing
