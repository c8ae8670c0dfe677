// SRTP (RFC 3711) on loopback, end to end: the real RtpSender with srtpenc
// streams known obstacle layouts (each frame stamped with its index) into
// `tgboa live`'s receiver (udpsrc ! srtpdec ! RTP gate ! ...) and the
// threaded pipeline, directly or through the seeded fault relay. Only the
// right key decides frames; every packet srtpdec drops is counted as exactly
// one of auth failure, replay or refused stream; what is decided has the
// right free sets, also when the relay corrupts payloads (which plain RTP
// cannot detect: docs/ingest.md, drop_damaged_frames).
//
// Every test streams about 3 s and has a hard deadline. Under TSan only the
// throughput expectations are relaxed (ingest_test_support.hpp); the
// counters' identities hold there too.

#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <thread>

#include "ingest/ingest_test_support.hpp"
#include "integration/live_pipeline_support.hpp"
#include "support/rtp_garbage.hpp"
#include "support/run_process.hpp"
#include "support/udp_fault_relay.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/ingest/video_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/scene/obstacle_scene.hpp"
#include "tgboa/sources/video_frame_source.hpp"

namespace tgboa {
namespace {

using ingest::testing::HardDeadline;
using ingest::testing::kUnderAsan;
using ingest::testing::kUnderTsan;
using ingest::testing::rate_required;
using ingest::testing::required_frames;
using testing::config_for;
using testing::free_of;
using testing::kFramesPerLayout;
using testing::kLayouts;

constexpr int kFrames = 270;  // 3 s at 90 fps


struct Check {
  std::size_t records = 0;
  std::size_t right = 0;  // free set of the stamped frame or its successor (docs/ingest.md)
  std::string first_wrong;
};

Check check_free_sets(const std::vector<nlohmann::json>& records, scene::ObstacleScene& scene,
                      std::int64_t base_unix_ns) {
  Check c;
  for (const auto& j : records) {
    if (!j.contains("free") || !j.contains("seq")) continue;
    const std::int64_t sent = testing::stamped_index(j, base_unix_ns);
    ++c.records;
    const auto got = j["free"].get<std::vector<int>>();
    if (sent >= 0 && (got == free_of(scene.blocked_regions(static_cast<std::uint64_t>(sent))) ||
                      got == free_of(scene.blocked_regions(static_cast<std::uint64_t>(sent + 1))))) {
      ++c.right;
    } else if (c.first_wrong.empty()) {
      c.first_wrong = "frame stamped #" + std::to_string(sent) + ": " + j["free"].dump();
    }
  }
  return c;
}

// Sends datagrams to 127.0.0.1:port from a socket of its own (a replaying or forging attacker).
class Attacker {
 public:
  Attacker() : fd_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {}
  ~Attacker() { ::close(fd_); }
  Attacker(const Attacker&) = delete;
  Attacker& operator=(const Attacker&) = delete;
  std::uint64_t send(int port, const std::vector<std::uint8_t>& d) const {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    return ::sendto(fd_, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to) >= 0 ? 1 : 0;
  }

 private:
  int fd_;
};

class Srtp : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("srtp");
    key_ = dir_ + "/video.key";
    core::write_key_file(key_, ingest::srtp_master_length_bytes(ingest::SrtpCipher::kAes128Icm), false, "test");
    other_key_ = dir_ + "/other.key";
    core::write_key_file(other_key_, ingest::srtp_master_length_bytes(ingest::SrtpCipher::kAes128Icm), false, "test");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  [[nodiscard]] ingest::IngestParams receiver() const {
    ingest::IngestParams in;
    in.bind_address = "127.0.0.1";
    in.srtp_key_file = key_;
    return in;
  }
  [[nodiscard]] ingest::RtpSenderParams sender(int port, const std::string& key) const {
    ingest::RtpSenderParams out;
    out.port = port;
    out.srtp_key_file = key;
    return out;
  }

  struct LiveRun {
    pipeline::RunResult result;
    std::vector<nlohmann::json> records;
    std::int64_t base_unix_ns = 0;
  };

  // A live pipeline on `port`; `send(base, source)` runs in a second thread
  // once the receiver runs, and the source stops 500 ms after it returns.
  template <class Send>
  LiveRun run_live(int port, const ingest::IngestParams& in, Send&& send) {
    sources::VideoFrameSource source(ingest::VideoSource::open_rtp(port, in), true, 1);
    LiveRun run;
    run.base_unix_ns = testing::stamp_base_unix_ns();
    std::thread sender_thread([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      send(run.base_unix_ns, source);
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      source.stop();
    });
    try {
      run.result = pipeline::run_pipeline(config_for(dir_, false), source);
    } catch (...) {
      source.stop();
      sender_thread.join();
      throw;
    }
    sender_thread.join();
    run.records = testing::read_jsonl(dir_ + "/frames.jsonl");
    std::filesystem::remove(dir_ + "/frames.jsonl");
    return run;
  }

  // kFrames layout frames through `out`, paced at 90 fps.
  static void stream(const ingest::RtpSenderParams& out, scene::ObstacleScene& scene, std::int64_t base,
                     int frames = kFrames, std::int64_t period_ns = 11'111'111) {
    ingest::RtpSender s = ingest::RtpSender::open(out);
    testing::stream_layouts(s, scene, 0, frames, base, period_ns);
    (void)s.finish();
  }

  std::string dir_;
  std::string key_;
  std::string other_key_;
};

scene::ObstacleScene layouts() { return scene::ObstacleScene::layouts(640, 480, kLayouts, kFramesPerLayout, 7); }

void print(const char* what, const pipeline::RunResult& r, const Check& c) {
  const auto& s = r.source_stats;
  std::printf("[%s] frames in %llu planned %llu | srtp packets %llu auth failures %llu replays %llu refused %llu | "
              "invalid %llu lost %llu discarded damaged %llu | decided %zu of %d, %zu right\n",
              what, static_cast<unsigned long long>(r.frames_in), static_cast<unsigned long long>(r.frames_planned),
              static_cast<unsigned long long>(s.srtp_packets), static_cast<unsigned long long>(s.srtp_auth_failures),
              static_cast<unsigned long long>(s.srtp_replays), static_cast<unsigned long long>(s.srtp_streams_refused),
              static_cast<unsigned long long>(s.invalid_packets), static_cast<unsigned long long>(s.packets_lost),
              static_cast<unsigned long long>(s.frames_discarded_damaged), c.records, kFrames, c.right);
}

TEST_F(Srtp, TheRightKeyDecidesTheStream) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp right key");
  const int port = ingest::testing::free_udp_port();
  scene::ObstacleScene scene = layouts();
  const LiveRun run =
      run_live(port, receiver(), [&](std::int64_t base, auto&) { stream(sender(port, key_), scene, base); });
  const Check c = check_free_sets(run.records, scene, run.base_unix_ns);
  print("right key", run.result, c);
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  EXPECT_TRUE(s.srtp);
  EXPECT_GT(s.srtp_packets, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(s.srtp_auth_failures + s.srtp_replays + s.srtp_streams_refused, 0u);
  EXPECT_GE(c.records, rate_required(kFrames, 0.97));
  EXPECT_EQ(c.right, c.records) << c.first_wrong;
}

TEST_F(Srtp, AWrongKeyDecidesNothingAndEveryPacketFailsAuthentication) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp wrong key");
  const int port = ingest::testing::free_udp_port();
  scene::ObstacleScene scene = layouts();
  const LiveRun run =
      run_live(port, receiver(), [&](std::int64_t base, auto&) { stream(sender(port, other_key_), scene, base, 90); });
  print("wrong key", run.result, {});
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  EXPECT_EQ(run.result.frames_in, 0u);
  EXPECT_TRUE(run.records.empty());
  EXPECT_GT(s.srtp_packets, 90u);
  // Each packet is a new context attempt that fails and is evicted: auth
  // failures, never refusals, and not one reaches the RTP gate.
  EXPECT_EQ(s.srtp_auth_failures, s.srtp_packets);
  EXPECT_EQ(s.invalid_packets, 0u);
}

TEST_F(Srtp, PlainRtpToAnSrtpReceiverDecidesNothingAndIsCounted) {
  HardDeadline deadline(std::chrono::seconds(60), "plain rtp to srtp");
  const int port = ingest::testing::free_udp_port();
  scene::ObstacleScene scene = layouts();
  const LiveRun run =
      run_live(port, receiver(), [&](std::int64_t base, auto&) { stream(sender(port, ""), scene, base, 90); });
  print("plain rtp", run.result, {});
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  EXPECT_EQ(run.result.frames_in, 0u);
  EXPECT_GT(s.srtp_packets, 90u);
  EXPECT_EQ(s.srtp_auth_failures, s.srtp_packets);
}

// The relay taps the sender's SRTP packets; after the stream, copies of the
// first ones (long below the 1024-packet window) and of the last ones (inside
// it, already authenticated) are sent again: nothing new is decided, each is
// a replay.
TEST_F(Srtp, ReplayedPacketsDecideNothingNewAndAreCountedAsReplays) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp replay");
  const int port = ingest::testing::free_udp_port();
  testing::UdpFaultRelay tap(port, testing::FaultProfile{});
  scene::ObstacleScene scene = layouts();
  std::uint64_t frames_before_replay = 0;
  std::uint64_t replayed = 0;
  std::uint64_t srtp_before_replay = 0;
  const LiveRun run = run_live(port, receiver(), [&](std::int64_t base, auto& source) {
    ingest::RtpSender s = ingest::RtpSender::open(sender(tap.port(), key_));
    testing::stream_layouts(s, scene, 0, 45, base);
    const auto early = tap.recent(testing::UdpFaultRelay::kRecentKept);
    testing::stream_layouts(s, scene, 45, kFrames - 45, base);
    (void)s.finish();
    // Until the receiver has worked through what was sent (slowly under TSan).
    std::this_thread::sleep_for(std::chrono::milliseconds(kUnderTsan ? 3000 : 300));
    const auto late = tap.recent(testing::UdpFaultRelay::kRecentKept);
    frames_before_replay = source.stats().frames;
    srtp_before_replay = source.stats().srtp_packets;
    const Attacker attacker;
    for (const auto* batch : {&early, &late}) {
      for (const auto& d : *batch) {
        replayed += attacker.send(port, d);
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    }
  });
  tap.stop();
  const Check c = check_free_sets(run.records, scene, run.base_unix_ns);
  print("replay", run.result, c);
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  EXPECT_EQ(replayed, 2 * testing::UdpFaultRelay::kRecentKept);
  EXPECT_EQ(s.srtp_packets, srtp_before_replay + replayed) << "every replayed datagram reached srtpdec";
  EXPECT_EQ(s.srtp_replays, replayed);
  EXPECT_EQ(s.srtp_auth_failures, 0u);
  EXPECT_EQ(run.result.frames_in, frames_before_replay) << "a replay decided a frame";
  EXPECT_GE(c.records, rate_required(kFrames, 0.97));
  EXPECT_EQ(c.right, c.records) << c.first_wrong;
}

// RTP headers with a fresh random SSRC each, the stream's payload type and
// random payload: a flood of forged streams.
void flood_random_ssrcs(int port, int count, std::uint64_t& sent) {
  const Attacker attacker;
  std::mt19937 rng(99);
  std::vector<std::uint8_t> d(600);
  for (int i = 0; i < count; ++i) {
    for (auto& b : d) b = static_cast<std::uint8_t>(rng());
    d[0] = 0x80;
    d[1] = 96;
    sent += attacker.send(port, d);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// Beside the camera: a second keyed sender with another key (another SSRC,
// other content), plain packets of a third SSRC, and then 1000 random SSRCs.
// None of it is decided, all of it is counted; forged streams hold no
// context after their failed packet, so the camera keeps its frames.
TEST_F(Srtp, ForgedSsrcsAreCountedAndNeverDecided) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp forged ssrc");
  const int port = ingest::testing::free_udp_port();
  scene::ObstacleScene scene = layouts();
  // Small and slow, so its encoder leaves the two cores to the camera's.
  scene::ObstacleScene other = scene::ObstacleScene::layouts(320, 240, {{3, 4, 5, 6, 7}, {2, 3}}, 20, 3);
  std::uint64_t flood = 0;
  std::array<std::uint64_t, testing::kGarbageKinds> plain{};
  const LiveRun run = run_live(port, receiver(), [&](std::int64_t base, auto&) {
    testing::GarbageMix mix;
    mix.weights = {0, 0, 0, 1, 0};  // plain FU-A packets of another SSRC
    mix.rate_hz = 100;
    mix.seed = 12;
    mix.max_duration = std::chrono::seconds(5);
    testing::RtpGarbage garbage(port, mix);
    std::thread forger([&] {
      ingest::RtpSenderParams out = sender(port, other_key_);
      out.width_px = 320;
      out.height_px = 240;
      out.fps = 30;
      stream(out, other, base + 500'000'000'000LL, 90, 33'333'333);
    });
    std::thread flooder([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
      flood_random_ssrcs(port, 1000, flood);
    });
    stream(sender(port, key_), scene, base);
    forger.join();
    flooder.join();
    garbage.stop();
    plain = garbage.sent();
  });
  const Check c = check_free_sets(run.records, scene, run.base_unix_ns);
  print("forged ssrcs", run.result, c);
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  EXPECT_GT(plain[3], 100u);
  EXPECT_GT(flood, 900u);
  // Under TSan the socket can overflow while the slowed streaming thread
  // catches up; a datagram lost there never reaches srtpdec.
  if (!kUnderTsan) {
    EXPECT_GE(s.srtp_auth_failures, flood + plain[3]) << "the other key's packets come on top";
  }
  EXPECT_GT(s.srtp_auth_failures, 0u);
  EXPECT_EQ(s.srtp_streams_refused, 0u) << "failed streams are evicted";
  EXPECT_EQ(c.right, c.records) << c.first_wrong;
  EXPECT_GE(c.records, rate_required(kFrames, 0.95));
}

// srtp_max_streams = 1: once the camera holds the one context, every forged
// SSRC is refused without a context (srtp_streams_refused), which is what
// bounds srtpdec's memory under the flood.
TEST_F(Srtp, StreamsBeyondSrtpMaxStreamsAreRefused) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp max streams");
  const int port = ingest::testing::free_udp_port();
  scene::ObstacleScene scene = layouts();
  ingest::IngestParams in = receiver();
  in.srtp_max_streams = 1;
  std::uint64_t flood = 0;
  const LiveRun run = run_live(port, in, [&](std::int64_t base, auto&) {
    std::thread flooder([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the camera's first packet came first
      flood_random_ssrcs(port, 1000, flood);
    });
    stream(sender(port, key_), scene, base);
    flooder.join();
  });
  const Check c = check_free_sets(run.records, scene, run.base_unix_ns);
  print("max streams 1", run.result, c);
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  if (kUnderTsan) {
    EXPECT_LE(s.srtp_streams_refused, flood);  // the socket may overflow there
    EXPECT_GT(s.srtp_streams_refused, 0u);
  } else {
    EXPECT_EQ(s.srtp_streams_refused, flood);
  }
  EXPECT_EQ(s.srtp_auth_failures, 0u);
  EXPECT_EQ(c.right, c.records) << c.first_wrong;
  EXPECT_GE(c.records, rate_required(kFrames, 0.95));
}

// The fault test's corruption (2% of packets, bytes flipped past the NAL
// headers): with plain RTP 128 of 270 decided frames had wrong free sets.
// Under SRTP a flipped byte fails the tag, the packet is lost instead, and
// drop_damaged_frames withholds what the loss damaged: nothing wrong is decided.
TEST_F(Srtp, CorruptedPayloadsAreRejectedAndNothingWrongIsDecided) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp corruption");
  const int port = ingest::testing::free_udp_port();
  testing::FaultProfile faults;
  faults.corrupt = 0.02;
  faults.seed = 5;
  testing::UdpFaultRelay relay(port, faults);
  scene::ObstacleScene scene = layouts();
  const LiveRun run = run_live(port, receiver(), [&](std::int64_t base, auto&) {
    ingest::RtpSenderParams out = sender(relay.port(), key_);
    out.key_int_frames = 10;  // so that some GOPs arrive whole at 2% packet loss
    stream(out, scene, base);
  });
  relay.stop();
  const Check c = check_free_sets(run.records, scene, run.base_unix_ns);
  print("corrupt 2%", run.result, c);
  const auto& s = run.result.source_stats;
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  const testing::RelayCounters rc = relay.counters();
  EXPECT_GT(rc.corrupted, 0u);
  if (kUnderTsan) {
    EXPECT_LE(s.srtp_auth_failures, rc.corrupted);  // the socket may overflow there
  } else {
    EXPECT_EQ(s.srtp_auth_failures, rc.corrupted) << "each corrupted packet, and only those, fails";
  }
  EXPECT_EQ(s.srtp_replays, 0u);
  EXPECT_EQ(c.right, c.records) << c.first_wrong;
  if (!kUnderTsan) {
    EXPECT_GT(c.records, 0u);
  }
}

// The fault test's garbage flood (500 datagrams/s: random, truncated RTP,
// wrong payload type, a second SSRC, corrupted copies of real packets) beside
// the SRTP camera: all of it dropped by srtpdec, the camera decided.
TEST_F(Srtp, AGarbageFloodLeavesAtLeast99PercentOfFramesDecided) {
  HardDeadline deadline(std::chrono::seconds(60), "srtp garbage flood");
  const int port = ingest::testing::free_udp_port();
  testing::UdpFaultRelay tap(port, testing::FaultProfile{});
  testing::GarbageMix mix;
  mix.weights = {1, 1, 1, 1, 1};
  mix.rate_hz = 500;
  mix.seed = 11;
  mix.max_duration = std::chrono::seconds(5);
  testing::RtpGarbage garbage(port, mix, &tap);
  scene::ObstacleScene scene = layouts();
  const LiveRun run =
      run_live(port, receiver(), [&](std::int64_t base, auto&) { stream(sender(tap.port(), key_), scene, base); });
  garbage.stop();
  tap.stop();
  const Check c = check_free_sets(run.records, scene, run.base_unix_ns);
  print("garbage 500/s", run.result, c);
  const auto& s = run.result.source_stats;
  const auto sent = garbage.sent();
  ASSERT_TRUE(run.result.source_end.ok) << run.result.source_end.message;
  for (std::size_t k = 0; k < sent.size(); ++k) EXPECT_GT(sent[k], 0u) << "kind " << k;
  // Corrupted copies arrive after their originals: libsrtp finds their index
  // authenticated already and calls them replays before looking at the tag.
  EXPECT_GT(s.srtp_replays, 0u);
  EXPECT_GT(s.srtp_auth_failures, 0u);
  EXPECT_GE(c.records, rate_required(kFrames, 0.99));
  EXPECT_EQ(c.right, c.records) << c.first_wrong;
}

}  // namespace
}  // namespace tgboa
