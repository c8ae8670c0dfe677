// The byte transports on 127.0.0.1 and on a pseudo-terminal pair. Every wait
// is bounded: receives have timeouts, loops have attempt counts or deadlines.
#include "tgboa/mavlink/link.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tgboa/core/config_error.hpp"

// Counts every operator new in the process, for the no-allocation test
// (tgboa_alloc_counter would be the same; this keeps the test's link line
// as it is).
namespace {
std::atomic<std::uint64_t> g_allocations{0};
}  // namespace
[[gnu::noinline]] void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
// Out of line, as if in their own file: inlined next to a new-expression,
// GCC would take the free() for a mismatched deallocation.
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tgboa::mavlink {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

bool send_text(Link& link, const std::string& s) {
  return link.send(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

// One receive() with a timeout; the text it got ("" on timeout).
std::string receive_text(Link& link, std::chrono::milliseconds timeout = 2000ms) {
  std::array<std::uint8_t, 2048> buf{};
  const std::size_t n = link.receive(buf.data(), buf.size(), timeout);
  return std::string(buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
}

// A port nobody listens on right now (the kernel picked it, we let it go).
std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  EXPECT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  socklen_t len = sizeof a;
  EXPECT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len), 0);
  ::close(fd);
  return ntohs(a.sin_port);
}

struct UdpIn {
  std::unique_ptr<Link> link;
  std::uint16_t port = 0;
};

// Another process may take the free port between our probe and the bind:
// try a few.
UdpIn open_udpin() {
  for (int attempt = 0; attempt < 10; ++attempt) {
    const std::uint16_t port = free_udp_port();
    try {
      return {open_link("udpin://127.0.0.1:" + std::to_string(port)), port};
    } catch (const std::runtime_error&) {
    }
  }
  ADD_FAILURE() << "no free UDP port in 10 attempts";
  return {};
}

std::unique_ptr<Link> open_udpout(std::uint16_t port) { return open_link("udpout://127.0.0.1:" + std::to_string(port)); }

bool one_line(const std::string& s) { return !s.empty() && s.find('\n') == std::string::npos && s.find('\r') == std::string::npos; }

// --- parse_link_url ------------------------------------------------------

TEST(ParseLinkUrl, AcceptsTheMavsdkForms) {
  LinkUrl u = parse_link_url("udpin://0.0.0.0:14540");
  EXPECT_EQ(u.kind, LinkUrl::Kind::kUdpIn);
  EXPECT_EQ(u.host, "0.0.0.0");
  EXPECT_EQ(u.port, 14540);

  u = parse_link_url("udpout://127.0.0.1:14580");
  EXPECT_EQ(u.kind, LinkUrl::Kind::kUdpOut);
  EXPECT_EQ(u.host, "127.0.0.1");
  EXPECT_EQ(u.port, 14580);

  u = parse_link_url("udpout://my-gcs.local:1");
  EXPECT_EQ(u.host, "my-gcs.local");
  EXPECT_EQ(u.port, 1);
  EXPECT_EQ(parse_link_url("udpin://localhost:65535").port, 65535);

  u = parse_link_url("serial:///dev/ttyUSB0:57600");
  EXPECT_EQ(u.kind, LinkUrl::Kind::kSerial);
  EXPECT_EQ(u.device, "/dev/ttyUSB0");
  EXPECT_EQ(u.baud, 57600);

  // by-path names contain colons: the baud is after the last one.
  u = parse_link_url("serial:///dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0-port0:921600");
  EXPECT_EQ(u.device, "/dev/serial/by-path/pci-0000:00:14.0-usb-0:2:1.0-port0");
  EXPECT_EQ(u.baud, 921600);

  for (const int baud : {9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600, 1000000, 1500000,
                         2000000, 3000000, 4000000}) {
    EXPECT_EQ(parse_link_url("serial:///dev/ttyACM0:" + std::to_string(baud)).baud, baud);
  }
}

TEST(ParseLinkUrl, RejectsBadFormsWithOneLineNamingTheUrl) {
  struct Case {
    std::string url;
    std::string says;  // a word the message must contain
  };
  const std::vector<Case> cases = {
      {"", "scheme"},
      {"udpin", "scheme"},
      {"udpin:/0.0.0.0:14540", "scheme"},
      {"udp://0.0.0.0:14540", "unknown scheme"},
      {"tcp://127.0.0.1:5760", "unknown scheme"},
      {"UDPIN://0.0.0.0:14540", "unknown scheme"},
      {"udpin://", "missing"},
      {"udpin://0.0.0.0", "missing"},
      {"udpin://0.0.0.0:", "missing port"},
      {"udpin://:14540", "empty host"},
      {"udpout://:14540", "empty host"},
      {"udpin://0.0.0.0:0", "outside"},
      {"udpin://0.0.0.0:65536", "outside"},
      {"udpin://0.0.0.0:99999999999", "not a number"},
      {"udpin://0.0.0.0:-1", "not a number"},
      {"udpin://0.0.0.0:14540x", "not a number"},
      {"udpin://0.0.0.0:14540/", "not a number"},
      {"udpin://0.0.0.0:14540 ", "not a number"},
      {"udpin://0.0.0.0:14540\n", "not a number"},
      {"udpin://[::1]:14540", "IPv4"},
      {"udpin://fe80::1:14540", "IPv4"},
      {"udpout://my host:14540", "IPv4"},
      {"udpout://a/b:14540", "IPv4"},
      {"serial:///dev/ttyACM0", "missing :BAUD"},
      {"serial://dev/ttyUSB0:57600", "absolute"},
      {"serial://", "absolute"},
      {"serial:///dev/ttyUSB0:", "not a number"},
      {"serial:///dev/ttyUSB0:57600x", "not a number"},
      {"serial:///dev/ttyUSB0:1234", "unsupported baud 1234"},
      {"serial:///dev/ttyUSB0:0", "unsupported baud 0"},
      {"serial:///:57600", "no device"},
      {"serial:///dev/:57600", "no device"},
  };
  for (const Case& c : cases) {
    try {
      (void)parse_link_url(c.url);
      ADD_FAILURE() << "accepted '" << c.url << "'";
    } catch (const core::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_TRUE(one_line(what)) << what;
      EXPECT_NE(what.find(core::printable(c.url)), std::string::npos) << what;
      EXPECT_NE(what.find(c.says), std::string::npos) << c.url << " -> " << what;
      EXPECT_NE(what.find("udpin://ADDR:PORT"), std::string::npos) << what;
    }
  }
}

TEST(OpenLink, ChecksAHandBuiltUrlLikeAParsedOne) {
  LinkUrl u;
  u.kind = LinkUrl::Kind::kUdpIn;
  u.host = "127.0.0.1";
  u.port = 0;
  EXPECT_THROW((void)open_link(u), core::ConfigError);
  u.kind = LinkUrl::Kind::kUdpOut;
  u.host = "";
  u.port = 14540;
  EXPECT_THROW((void)open_link(u), core::ConfigError);
  LinkUrl s;
  s.kind = LinkUrl::Kind::kSerial;
  s.device = "/dev/ttyUSB0";
  s.baud = 1234;
  try {
    (void)open_link(s);
    ADD_FAILURE() << "baud 1234 accepted";
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("1234"), std::string::npos) << e.what();
  }
}

// --- udp -----------------------------------------------------------------

TEST(Udp, BytesBothWays) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto out = open_udpout(in.port);
  EXPECT_EQ(out->describe(), "udpout 127.0.0.1:" + std::to_string(in.port));
  EXPECT_EQ(in.link->describe(), "udpin 127.0.0.1:" + std::to_string(in.port) + " (no peer yet)");

  ASSERT_TRUE(send_text(*out, "hello"));
  EXPECT_EQ(receive_text(*in.link), "hello");
  EXPECT_NE(in.link->describe().find("(peer 127.0.0.1:"), std::string::npos) << in.link->describe();

  ASSERT_TRUE(send_text(*in.link, "back"));
  EXPECT_EQ(receive_text(*out), "back");

  EXPECT_EQ(out->stats().bytes_sent.load(), 5U);
  EXPECT_EQ(in.link->stats().bytes_received.load(), 5U);
  EXPECT_EQ(in.link->stats().bytes_sent.load(), 4U);
  EXPECT_EQ(out->stats().bytes_received.load(), 4U);
  EXPECT_EQ(in.link->stats().peer_changes.load(), 0U);
  EXPECT_EQ(in.link->stats().send_errors.load(), 0U);
}

TEST(Udp, HostNameIsResolvedAtOpen) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto out = open_link("udpout://localhost:" + std::to_string(in.port));
  EXPECT_EQ(out->describe(), "udpout 127.0.0.1:" + std::to_string(in.port));
  ASSERT_TRUE(send_text(*out, "named"));
  EXPECT_EQ(receive_text(*in.link), "named");
}

TEST(Udp, UdpInDropsSendsBeforeAnyPeerSpoke) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  EXPECT_FALSE(send_text(*in.link, "nobody"));
  EXPECT_FALSE(send_text(*in.link, "nobody"));
  EXPECT_EQ(in.link->stats().sends_without_peer.load(), 2U);
  EXPECT_EQ(in.link->stats().send_errors.load(), 0U);
  EXPECT_EQ(in.link->stats().bytes_sent.load(), 0U);
}

TEST(Udp, UdpInAnswersThePeerThatSpokeLast) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto a = open_udpout(in.port);
  auto b = open_udpout(in.port);

  ASSERT_TRUE(send_text(*a, "from a"));
  EXPECT_EQ(receive_text(*in.link), "from a");
  ASSERT_TRUE(send_text(*in.link, "to a"));
  EXPECT_EQ(receive_text(*a), "to a");
  EXPECT_EQ(receive_text(*b, 50ms), "");

  ASSERT_TRUE(send_text(*b, "from b"));
  EXPECT_EQ(receive_text(*in.link), "from b");
  EXPECT_EQ(in.link->stats().peer_changes.load(), 1U);
  ASSERT_TRUE(send_text(*in.link, "to b"));
  EXPECT_EQ(receive_text(*b), "to b");
  EXPECT_EQ(receive_text(*a, 50ms), "");

  // The same speaker again is no change.
  ASSERT_TRUE(send_text(*b, "from b again"));
  EXPECT_EQ(receive_text(*in.link), "from b again");
  EXPECT_EQ(in.link->stats().peer_changes.load(), 1U);

  ASSERT_TRUE(send_text(*a, "a again"));
  EXPECT_EQ(receive_text(*in.link), "a again");
  EXPECT_EQ(in.link->stats().peer_changes.load(), 2U);
  ASSERT_TRUE(send_text(*in.link, "to a again"));
  EXPECT_EQ(receive_text(*a), "to a again");
}

TEST(Udp, AnEmptyDatagramNamesThePeerButIsNoData) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto out = open_udpout(in.port);
  ASSERT_TRUE(out->send(nullptr, 0));
  // receive() waits on past it: 0 still means timeout.
  EXPECT_EQ(receive_text(*in.link, 100ms), "");
  ASSERT_TRUE(send_text(*in.link, "seen you"));
  EXPECT_EQ(receive_text(*out), "seen you");
}

TEST(Udp, ADatagramLargerThanTheBufferIsCutAndCounted) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto out = open_udpout(in.port);
  const std::vector<std::uint8_t> big(100, 0x5a);
  ASSERT_TRUE(out->send(big.data(), big.size()));
  std::array<std::uint8_t, 10> small{};
  EXPECT_EQ(in.link->receive(small.data(), small.size(), 2000ms), 10U);
  EXPECT_EQ(in.link->stats().datagrams_truncated.load(), 1U);
  EXPECT_EQ(in.link->stats().bytes_received.load(), 10U);
}

TEST(Udp, UdpOutWithoutListenerKeepsWorkingOnceOneAppears) {
  const std::uint16_t port = free_udp_port();
  auto out = open_udpout(port);
  for (int i = 0; i < 5; ++i) (void)send_text(*out, "into the void");  // true or false (counted): both fine
  EXPECT_EQ(out->stats().send_errors.load() + out->stats().bytes_sent.load() / 13, 5U);
  // Any ICMP error pending on the socket is swallowed, not thrown.
  EXPECT_EQ(receive_text(*out, 50ms), "");
  EXPECT_EQ(receive_text(*out, 0ms), "");

  std::unique_ptr<Link> in;
  try {
    in = open_link("udpin://127.0.0.1:" + std::to_string(port));
  } catch (const std::runtime_error& e) {
    GTEST_SKIP() << "another process took the probed port: " << e.what();
  }
  std::string got;
  for (int attempt = 0; attempt < 20 && got.empty(); ++attempt) {
    (void)send_text(*out, "anyone?");
    got = receive_text(*in, 100ms);
  }
  EXPECT_EQ(got, "anyone?");
  ASSERT_TRUE(send_text(*in, "yes"));
  EXPECT_EQ(receive_text(*out), "yes");
}

TEST(Udp, BindingAPortInUseIsOneLineNamingTheUrl) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  const std::string url = "udpin://127.0.0.1:" + std::to_string(in.port);
  try {
    (void)open_link(url);
    ADD_FAILURE() << "a second bind of " << url << " succeeded";
  } catch (const core::ConfigError& e) {
    ADD_FAILURE() << "an OS failure reported as a bad setting: " << e.what();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(one_line(what)) << what;
    EXPECT_NE(what.find(url), std::string::npos) << what;
    EXPECT_NE(what.find(std::strerror(EADDRINUSE)), std::string::npos) << what;
  }
}

TEST(Udp, BindingAnAddressThatIsNotOursFails) {
  // 192.0.2.1 (TEST-NET-1) is not an address of this host.
  try {
    (void)open_link("udpin://192.0.2.1:14540");
    GTEST_SKIP() << "this host binds foreign addresses (net.ipv4.ip_nonlocal_bind)";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(one_line(e.what())) << e.what();
    EXPECT_NE(std::string(e.what()).find("udpin://192.0.2.1:14540"), std::string::npos) << e.what();
  }
}

// The sender reads the peer the receiver writes: under TSan this is the test
// that would see a torn or racy peer address.
TEST(Udp, SendAndReceiveRunConcurrently) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto a = open_udpout(in.port);
  auto b = open_udpout(in.port);
  constexpr int kDatagrams = 200;

  std::atomic<bool> stop{false};
  std::atomic<int> received{0};
  std::thread receiver([&] {
    std::array<std::uint8_t, 64> buf{};
    const auto deadline = Clock::now() + 10s;
    while (received.load() < kDatagrams && Clock::now() < deadline) {
      if (in.link->receive(buf.data(), buf.size(), 100ms) > 0) received.fetch_add(1);
    }
  });
  std::thread sender([&] {
    const auto reply = bytes("reply");
    while (!stop.load()) {
      (void)in.link->send(reply.data(), reply.size());
      (void)in.link->describe();
      std::this_thread::sleep_for(200us);  // pacing, not synchronisation
    }
  });
  for (int i = 0; i < kDatagrams; ++i) {
    ASSERT_TRUE(send_text(i % 2 == 0 ? *a : *b, "ping"));
    if (i % 16 == 15) std::this_thread::sleep_for(1ms);  // keep the receive buffer from overflowing
  }
  receiver.join();
  stop.store(true);
  sender.join();
  EXPECT_EQ(received.load(), kDatagrams);
  EXPECT_GE(in.link->stats().peer_changes.load(), 1U);
  // Replies went to a or b, never anywhere else.
  EXPECT_EQ(in.link->stats().send_errors.load(), 0U);
}

TEST(Udp, SendAndReceiveDoNotAllocate) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  auto out = open_udpout(in.port);
  std::array<std::uint8_t, 280> frame{};
  std::array<std::uint8_t, 2048> buf{};
  ASSERT_TRUE(out->send(frame.data(), frame.size()));  // the peer speaks first
  ASSERT_EQ(in.link->receive(buf.data(), buf.size(), 2000ms), frame.size());
  const std::uint64_t before = g_allocations.load();
  std::size_t delivered = 0;
  for (int i = 0; i < 100; ++i) {
    (void)out->send(frame.data(), frame.size());
    delivered += in.link->receive(buf.data(), buf.size(), 2000ms);
    (void)in.link->send(frame.data(), frame.size());
    delivered += out->receive(buf.data(), buf.size(), 2000ms);
  }
  in.link->interrupt();
  delivered += in.link->receive(buf.data(), buf.size(), 2000ms);
  (void)in.link->stats().bytes_sent.load();
  const std::uint64_t allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(delivered, 200 * frame.size());
  // The counter counts: describe() builds a string longer than SSO holds.
  const std::uint64_t control = g_allocations.load();
  EXPECT_GT(in.link->describe().size(), 15U);
  EXPECT_GT(g_allocations.load(), control);
}

// --- interrupt -----------------------------------------------------------

TEST(Interrupt, WakesABlockedReceiveFromAnotherThread) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  std::atomic<bool> entered{false};
  std::optional<std::size_t> got;
  Clock::duration took{};
  std::thread receiver([&] {
    std::array<std::uint8_t, 64> buf{};
    entered.store(true);
    const auto t0 = Clock::now();
    // "For ever", which must not overflow the deadline arithmetic either.
    got = in.link->receive(buf.data(), buf.size(), std::chrono::milliseconds::max());
    took = Clock::now() - t0;
  });
  while (!entered.load()) std::this_thread::yield();
  in.link->interrupt();
  receiver.join();
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, 0U);
  EXPECT_LT(took, 2s);
}

TEST(Interrupt, OneBeforeReceiveIsKeptForItAndUsedUp) {
  UdpIn in = open_udpin();
  ASSERT_TRUE(in.link);
  std::array<std::uint8_t, 64> buf{};
  in.link->interrupt();
  const auto t0 = Clock::now();
  EXPECT_EQ(in.link->receive(buf.data(), buf.size(), 10s), 0U);
  EXPECT_LT(Clock::now() - t0, 2s);
  // Used up: the next receive waits for its timeout again.
  const auto t1 = Clock::now();
  EXPECT_EQ(in.link->receive(buf.data(), buf.size(), 30ms), 0U);
  EXPECT_GE(Clock::now() - t1, 25ms);
}

// --- serial over a pseudo-terminal pair ----------------------------------

struct Pty {
  int master = -1;
  std::string slave;
  Pty() {
    master = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return;
    std::array<char, 128> name{};
    if (::ptsname_r(master, name.data(), name.size()) != 0) return;
    slave = name.data();
  }
  ~Pty() { close_master(); }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  void close_master() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  [[nodiscard]] std::string url(int baud = 115200) const { return "serial://" + slave + ":" + std::to_string(baud); }

  // Reads exactly n bytes from the master, or fewer at the deadline.
  std::vector<std::uint8_t> read_master(std::size_t n, std::chrono::milliseconds timeout = 5000ms) const {
    std::vector<std::uint8_t> got;
    got.reserve(n);
    const auto deadline = Clock::now() + timeout;
    std::array<std::uint8_t, 4096> buf{};
    while (got.size() < n && Clock::now() < deadline) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t r = ::read(master, buf.data(), std::min(buf.size(), n - got.size()));
      if (r > 0) got.insert(got.end(), buf.begin(), buf.begin() + r);
    }
    return got;
  }

  // Writes all of data to the master, waiting for room; false at the deadline.
  bool write_master(const std::vector<std::uint8_t>& data, std::chrono::milliseconds timeout = 5000ms) const {
    std::size_t done = 0;
    const auto deadline = Clock::now() + timeout;
    while (done < data.size() && Clock::now() < deadline) {
      pollfd p{master, POLLOUT, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t w = ::write(master, data.data() + done, data.size() - done);
      if (w > 0) done += static_cast<std::size_t>(w);
    }
    return done == data.size();
  }
};

std::vector<std::uint8_t> pattern(std::size_t n) {
  std::vector<std::uint8_t> v(n);
  std::uint32_t x = 12345;
  for (auto& b : v) {
    x = x * 1103515245U + 12345U;
    b = static_cast<std::uint8_t>(x >> 16);
  }
  return v;
}

TEST(Serial, BytesBothWaysOverAPty) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  auto link = open_link(pty.url());
  EXPECT_EQ(link->describe(), "serial " + pty.slave + " 115200");

  // Raw mode: \n and \r pass untouched, nothing is echoed.
  const auto to_master = bytes("\xfd\x09\n\r\x03\x11\x13 link");
  ASSERT_TRUE(link->send(to_master.data(), to_master.size()));
  EXPECT_EQ(pty.read_master(to_master.size()), to_master);

  const auto to_link = bytes("\xfe\x00\n\r\x04\x1a master");
  ASSERT_TRUE(pty.write_master(to_link));
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 256> buf{};
  for (int i = 0; i < 20 && got.size() < to_link.size(); ++i) {
    const std::size_t n = link->receive(buf.data(), buf.size(), 500ms);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  EXPECT_EQ(got, to_link);
  EXPECT_EQ(pty.read_master(1, 50ms).size(), 0U) << "echoed";
  EXPECT_EQ(link->stats().bytes_sent.load(), to_master.size());
  EXPECT_EQ(link->stats().bytes_received.load(), to_link.size());
}

TEST(Serial, A64KiBTransferArrivesIntactBothWays) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  auto link = open_link(pty.url(921600));
  constexpr std::size_t kTotal = 64 * 1024;
  const auto data = pattern(kTotal);

  // master -> link: the writer waits for room, the link reads as it comes.
  bool written = false;
  std::thread writer([&] { written = pty.write_master(data, 10000ms); });
  std::vector<std::uint8_t> got;
  got.reserve(kTotal);
  std::array<std::uint8_t, 4096> buf{};
  const auto deadline = Clock::now() + 10s;
  while (got.size() < kTotal && Clock::now() < deadline) {
    const std::size_t n = link->receive(buf.data(), buf.size(), 200ms);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
  }
  writer.join();
  EXPECT_TRUE(written);
  EXPECT_TRUE(got == data) << "received " << got.size() << " of " << kTotal << " bytes, or different ones";

  // link -> master: send() never waits, so the test paces it chunk by chunk
  // (as a sender would by rate); each chunk fits in the pty's queue.
  constexpr std::size_t kChunk = 1024;
  std::vector<std::uint8_t> back;
  back.reserve(kTotal);
  for (std::size_t off = 0; off < kTotal; off += kChunk) {
    ASSERT_TRUE(link->send(data.data() + off, kChunk)) << "at " << off;
    const auto part = pty.read_master(kChunk);
    ASSERT_EQ(part.size(), kChunk) << "at " << off;
    back.insert(back.end(), part.begin(), part.end());
  }
  EXPECT_TRUE(back == data);
  EXPECT_EQ(link->stats().send_errors.load(), 0U);
}

TEST(Serial, SendAndReceiveDoNotAllocate) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  auto link = open_link(pty.url());
  std::array<std::uint8_t, 280> frame{};
  std::array<std::uint8_t, 512> buf{};
  const std::uint64_t before = g_allocations.load();
  std::size_t to_master = 0;
  std::size_t to_link = 0;
  for (int i = 0; i < 50; ++i) {
    (void)link->send(frame.data(), frame.size());
    for (std::size_t got = 0; got < frame.size();) {
      pollfd p{pty.master, POLLIN, 0};
      if (::poll(&p, 1, 2000) <= 0) break;
      const ssize_t r = ::read(pty.master, buf.data(), frame.size() - got);
      if (r <= 0) break;
      got += static_cast<std::size_t>(r);
      to_master += static_cast<std::size_t>(r);
    }
    if (::write(pty.master, frame.data(), frame.size()) != static_cast<ssize_t>(frame.size())) break;
    for (std::size_t got = 0; got < frame.size();) {
      const std::size_t n = link->receive(buf.data(), frame.size() - got, 2000ms);
      if (n == 0) break;
      got += n;
      to_link += n;
    }
  }
  const std::uint64_t allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(to_master, 50 * frame.size());
  EXPECT_EQ(to_link, 50 * frame.size());
}

TEST(Serial, AFullQueueDropsTheRestAndCountsIt) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  auto link = open_link(pty.url());
  // Nobody reads the master: the queue fills and send() returns at once.
  const auto chunk = pattern(4096);
  bool refused = false;
  const auto t0 = Clock::now();
  for (int i = 0; i < 256 && !refused; ++i) refused = !link->send(chunk.data(), chunk.size());
  EXPECT_TRUE(refused);
  EXPECT_LT(Clock::now() - t0, 2s);
  EXPECT_GE(link->stats().send_errors.load(), 1U);
}

TEST(Serial, ClosingTheMasterEndsReceiveWithOneLine) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  auto link = open_link(pty.url());
  pty.close_master();
  const auto t0 = Clock::now();
  try {
    // More than one call: a link that returned 0 at once instead of throwing
    // would make its receiver spin.
    for (int i = 0; i < 3; ++i) (void)receive_text(*link, 1000ms);
    ADD_FAILURE() << "receive() on a hung-up pty did not throw";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(one_line(what)) << what;
    EXPECT_NE(what.find(pty.slave), std::string::npos) << what;
    EXPECT_NE(what.find("hung up"), std::string::npos) << what;
  }
  EXPECT_LT(Clock::now() - t0, 1s);
  // send() on the dead device refuses and counts, never throws.
  const auto b = bytes("late");
  EXPECT_FALSE(link->send(b.data(), b.size()));
  EXPECT_EQ(link->stats().send_errors.load(), 1U);
}

TEST(Serial, InterruptWakesASerialReceive) {
  Pty pty;
  ASSERT_FALSE(pty.slave.empty()) << "no pseudo-terminal";
  auto link = open_link(pty.url());
  std::atomic<bool> entered{false};
  std::size_t got = 1;
  std::thread receiver([&] {
    std::array<std::uint8_t, 64> buf{};
    entered.store(true);
    got = link->receive(buf.data(), buf.size(), 10s);
  });
  while (!entered.load()) std::this_thread::yield();
  const auto t0 = Clock::now();
  link->interrupt();
  receiver.join();
  EXPECT_EQ(got, 0U);
  EXPECT_LT(Clock::now() - t0, 2s);
}

TEST(Serial, BadBaudIsABadSetting) {
  try {
    (void)open_link("serial:///dev/ttyUSB0:1234");
    ADD_FAILURE() << "baud 1234 accepted";
  } catch (const core::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_TRUE(one_line(what)) << what;
    EXPECT_NE(what.find("unsupported baud 1234"), std::string::npos) << what;
    EXPECT_NE(what.find("115200"), std::string::npos) << "lists the supported rates: " << what;
  }
}

TEST(Serial, AMissingDeviceOrANonTerminalIsAnOsFailure) {
  const std::string missing = "serial:///dev/tgboa-no-such-tty:57600";
  try {
    (void)open_link(missing);
    ADD_FAILURE() << "opened a missing device";
  } catch (const core::ConfigError& e) {
    ADD_FAILURE() << "an OS failure reported as a bad setting: " << e.what();
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(one_line(what)) << what;
    EXPECT_NE(what.find(missing), std::string::npos) << what;
    EXPECT_NE(what.find(std::strerror(ENOENT)), std::string::npos) << what;
  }
  try {
    (void)open_link("serial:///dev/null:57600");
    ADD_FAILURE() << "/dev/null accepted as a serial port";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(one_line(what)) << what;
    EXPECT_NE(what.find("not a serial device"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace tgboa::mavlink
