#include "tgboa/bench/udp_port.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <random>
#include <stdexcept>

namespace tgboa::bench {

namespace {

// Binds port (0: the kernel picks) on 127.0.0.1 and returns the port bound, -1 if it is taken.
int try_bind(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  socklen_t len = sizeof addr;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0;
  ::close(fd);
  return ok ? ntohs(addr.sin_port) : -1;
}

}  // namespace

int free_udp_port() {
  // Below Linux's ephemeral range (32768-60999 by default): a port the
  // kernel handed out and took back is the next client socket's to get, so
  // another process may bind it between this check and the caller's bind.
  // Ports chosen here at random are only ever taken by another caller of
  // this function drawing the same one.
  static std::atomic<std::uint64_t> calls{0};
  std::mt19937_64 rng(static_cast<std::uint64_t>(::getpid()) * 0x9E3779B97F4A7C15ull ^
                      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
                      calls.fetch_add(1));
  std::uniform_int_distribution<int> pick(20000, 32767);
  for (int attempt = 0; attempt < 64; ++attempt) {
    const int port = try_bind(pick(rng));
    if (port > 0) return port;
  }
  const int port = try_bind(0);
  if (port <= 0) throw std::runtime_error("cannot find a free UDP port on 127.0.0.1");
  return port;
}

}  // namespace tgboa::bench
