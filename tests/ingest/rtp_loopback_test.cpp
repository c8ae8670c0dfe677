// Live RTP over loopback, end to end through real GStreamer: RtpSender
// (x264enc / jpegenc, rtph264pay / rtpjpegpay, udpsink) -> 127.0.0.1 ->
// VideoSource::open_rtp. Every test is bounded by a HardDeadline.

#include <gtest/gtest.h>
#include <sys/socket.h>

#include <chrono>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "ingest_test_support.hpp"
#include "tgboa/ingest/ntp_time.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/ingest/video_source.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::ingest {
namespace {

using namespace std::chrono_literals;
using testing::HardDeadline;

struct Received {
  int index = -1;  // decoded from the pixels
  int width_px = 0;
  int height_px = 0;
  double object_mean = 0;
  double background_mean = 0;
  std::int64_t pts_ns = 0;
  std::int64_t arrival_ns = 0;
  std::uint64_t seq = 0;
  bool has_capture_time = false;
  std::int64_t capture_ntp_ns = 0;
};

struct LoopbackResult {
  std::vector<Received> frames;
  Status status;
  SourceStats stats;
  double elapsed_s = 0;
};

constexpr std::int64_t kCaptureBaseNs = unix_to_ntp_ns(1'700'000'000LL * kNsPerS);
constexpr std::int64_t kCaptureStepNs = 11'111'111;

// Streams `count` indexed frames paced at fps from a second thread while
// this thread receives; returns when every frame arrived or 1 s after the
// sender finished.
LoopbackResult stream_loopback(const RtpSenderParams& sender_params_in, const IngestParams& params, int count,
                               bool explicit_capture_times) {
  const int port = testing::free_udp_port();
  VideoSource source = VideoSource::open_rtp(port, params);
  RtpSenderParams sender_params = sender_params_in;
  sender_params.port = port;
  const std::vector<cv::Mat> frames =
      testing::indexed_frames(count, sender_params.width_px, sender_params.height_px);

  LoopbackResult result;
  result.frames.reserve(static_cast<std::size_t>(count));
  std::atomic<bool> sender_done{false};
  std::thread sender_thread([&] {
    RtpSender sender = RtpSender::open(sender_params);
    const auto period = std::chrono::nanoseconds(kNsPerS / sender_params.fps);
    const auto start = std::chrono::steady_clock::now() + 50ms;  // receiver is already bound
    for (int i = 0; i < count; ++i) {
      std::this_thread::sleep_until(start + i * period);
      const std::int64_t capture = explicit_capture_times ? kCaptureBaseNs + i * kCaptureStepNs : -1;
      if (!sender.push(vision::gray_view_of(frames[static_cast<std::size_t>(i)]), i * period.count(), capture)) break;
    }
    (void)sender.finish();
    std::this_thread::sleep_for(1s);  // let the tail arrive, then end the receiver
    sender_done.store(true);
    source.stop();
  });

  const auto t0 = std::chrono::steady_clock::now();
  result.status = source.run([&](const DecodedFrame& f) {
    Received r;
    r.index = testing::decode_index(f.y);
    r.width_px = f.y.width_px;
    r.height_px = f.y.height_px;
    r.object_mean = testing::object_mean(f.y);
    r.background_mean = testing::background_mean(f.y);
    r.pts_ns = f.pts_ns;
    r.arrival_ns = f.arrival_ns;
    r.seq = f.seq;
    r.has_capture_time = f.has_capture_time;
    r.capture_ntp_ns = f.capture_ntp_ns;
    result.frames.push_back(r);
    if (static_cast<int>(result.frames.size()) == count) source.stop();
  });
  result.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sender_thread.join();
  result.stats = source.stats();
  return result;
}

IngestParams loopback_params(Codec codec) {
  IngestParams p;
  p.codec = codec;
  p.bind_address = "127.0.0.1";
  return p;
}

// The transport (socket, gate, jitter buffer, depayloader, decoder) must
// deliver `fraction` of the sent frames to the appsink. The appsink itself
// keeps only the newest appsink_max_buffers frames: on a loaded machine the
// decoder's first frames can come in a burst faster than the consumer wakes,
// and the oldest of them are dropped by that declared live policy. Such drops
// must be counted, every one of them, and stay few.
void expect_transport_kept_frames(const SourceStats& stats, std::size_t delivered, int sent, double fraction,
                                  const char* what) {
  EXPECT_GE(stats.frames_reached_sink, testing::required_frames(sent, fraction))
      << what << ": " << (sent - static_cast<long long>(stats.frames_reached_sink)) << " of " << sent
      << " lost before the sink; rtp lost=" << stats.rtp_packets_lost;
  EXPECT_EQ(delivered + stats.frames_dropped_at_sink, stats.frames_reached_sink)
      << what << ": every frame that reached the sink is handed over or counted as dropped there";
  EXPECT_GE(delivered, testing::required_frames(sent, 0.95))
      << what << ": " << stats.frames_dropped_at_sink << " frames dropped at the sink, the consumer fell behind";
}

void expect_faithful_stream(const LoopbackResult& r, int count, int width_px, int height_px, const char* what) {
  ASSERT_TRUE(r.status.ok) << what << ": " << r.status.message;
  expect_transport_kept_frames(r.stats, r.frames.size(), count, 0.99, what);
  int previous_index = -1;
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    const Received& f = r.frames[i];
    ASSERT_EQ(f.width_px, width_px) << what;
    ASSERT_EQ(f.height_px, height_px) << what;
    EXPECT_EQ(f.seq, i) << what;
    EXPECT_GT(f.object_mean, 170) << what << " frame " << i;
    EXPECT_LT(f.background_mean, 80) << what << " frame " << i;
    ASSERT_GE(f.index, 0) << what << ": frame " << i << " has an unreadable index";
    EXPECT_GT(f.index, previous_index) << what << ": frames out of order at " << i;
    previous_index = f.index;
    if (i > 0) {
      EXPECT_GE(f.arrival_ns, r.frames[i - 1].arrival_ns) << what;
      EXPECT_GT(f.pts_ns, r.frames[i - 1].pts_ns) << what;
    }
  }
  EXPECT_EQ(r.stats.frames_pulled, r.frames.size()) << what;
  EXPECT_EQ(r.stats.width_px, width_px);
  EXPECT_EQ(r.stats.bus_errors, 0U);
  std::printf("[ %s ] %zu/%d frames in %.2f s, rtp pushed=%llu lost=%llu late=%llu, sink drops=%llu, caps %s\n", what,
              r.frames.size(), count, r.elapsed_s, static_cast<unsigned long long>(r.stats.rtp_packets_pushed),
              static_cast<unsigned long long>(r.stats.rtp_packets_lost),
              static_cast<unsigned long long>(r.stats.rtp_packets_late),
              static_cast<unsigned long long>(r.stats.frames_dropped_at_sink), r.stats.caps.c_str());
}

TEST(RtpLoopback, ReceivesH264FramesIntactInOrderAt90Fps) {
  HardDeadline deadline(30s, "h264 loopback");
  RtpSenderParams sender;
  sender.codec = Codec::kH264;
  const LoopbackResult r = stream_loopback(sender, loopback_params(Codec::kH264), 180, false);
  expect_faithful_stream(r, 180, 640, 480, "h264");
  if (!testing::kUnderTsan) {
    EXPECT_GT(r.stats.rtp_packets_pushed, 180U);
  }
}

TEST(RtpLoopback, ReceivesJpegFramesIntactInOrderAt90Fps) {
  HardDeadline deadline(30s, "jpeg loopback");
  RtpSenderParams sender;
  sender.codec = Codec::kJpeg;
  const LoopbackResult r = stream_loopback(sender, loopback_params(Codec::kJpeg), 180, false);
  expect_faithful_stream(r, 180, 640, 480, "jpeg");
}

TEST(RtpLoopback, ReportsSenderCaptureTimeWhenNtp64ExtensionIsSent) {
  HardDeadline deadline(20s, "ntp present");
  RtpSenderParams sender;
  sender.ntp_extension = true;
  const LoopbackResult r = stream_loopback(sender, loopback_params(Codec::kH264), 45, true);
  ASSERT_TRUE(r.status.ok) << r.status.message;
  ASSERT_GE(r.frames.size(), testing::required_frames(45, 0.9));
  for (const Received& f : r.frames) {
    ASSERT_TRUE(f.has_capture_time) << "frame " << f.index;
    // 64-bit NTP keeps ~0.23 ns resolution: the time comes back to the nanosecond.
    const std::int64_t expected = kCaptureBaseNs + f.index * kCaptureStepNs;
    EXPECT_NEAR(static_cast<double>(f.capture_ntp_ns), static_cast<double>(expected), 2.0) << "frame " << f.index;
  }
  EXPECT_EQ(r.stats.frames_with_capture_time, r.frames.size());
}

TEST(RtpLoopback, CaptureTimeIsCloseToArrivalOnTheSameHost) {
  HardDeadline deadline(20s, "ntp realtime");
  RtpSenderParams sender;
  sender.ntp_extension = true;
  const LoopbackResult r = stream_loopback(sender, loopback_params(Codec::kH264), 30, false);
  ASSERT_TRUE(r.status.ok) << r.status.message;
  ASSERT_GE(r.frames.size(), testing::required_frames(30, 0.5));
  const std::int64_t now = realtime_ntp_ns();
  for (const Received& f : r.frames) {
    ASSERT_TRUE(f.has_capture_time);
    EXPECT_LT(now - f.capture_ntp_ns, 10LL * kNsPerS);
    EXPECT_GT(now - f.capture_ntp_ns, 0);
  }
}

TEST(RtpLoopback, HasNoCaptureTimeWhenSenderOmitsTheExtension) {
  HardDeadline deadline(20s, "ntp absent");
  RtpSenderParams sender;
  sender.ntp_extension = false;
  const LoopbackResult r = stream_loopback(sender, loopback_params(Codec::kH264), 30, false);
  ASSERT_TRUE(r.status.ok) << r.status.message;
  ASSERT_GE(r.frames.size(), testing::required_frames(30, 0.85));
  for (const Received& f : r.frames) EXPECT_FALSE(f.has_capture_time);
  EXPECT_EQ(r.stats.frames_with_capture_time, 0U);
}

TEST(RtpLoopback, IgnoresTheExtensionWhenNotConfigured) {
  HardDeadline deadline(20s, "ntp off");
  RtpSenderParams sender;
  sender.ntp_extension = true;
  IngestParams params = loopback_params(Codec::kH264);
  params.ntp_capture_time = false;
  const LoopbackResult r = stream_loopback(sender, params, 30, true);
  ASSERT_TRUE(r.status.ok) << r.status.message;
  ASSERT_GE(r.frames.size(), testing::required_frames(30, 0.85));
  for (const Received& f : r.frames) EXPECT_FALSE(f.has_capture_time);
}

TEST(RtpLoopback, SurvivesGarbageDatagramsMixedIntoTheStream) {
  HardDeadline deadline(30s, "garbage");
  const int port = testing::free_udp_port();
  VideoSource source = VideoSource::open_rtp(port, loopback_params(Codec::kH264));
  constexpr int kCount = 90;
  const std::vector<cv::Mat> frames = testing::indexed_frames(kCount);

  std::thread noise_thread([&] {
    // Random bytes, and random "RTP" packets with the right version and
    // payload type but nonsense sequence numbers and payload.
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    to.sin_port = htons(static_cast<std::uint16_t>(port));
    std::mt19937 rng(42);
    std::vector<std::uint8_t> packet(1400);
    std::this_thread::sleep_for(150ms);
    for (int i = 0; i < 200; ++i) {
      const std::size_t size = 1 + rng() % packet.size();
      for (auto& b : packet) b = static_cast<std::uint8_t>(rng());
      if (i % 2 == 1 && size >= 12) {
        packet[0] = 0x80;
        packet[1] = 96;
      }
      (void)::sendto(fd, packet.data(), size, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
      std::this_thread::sleep_for(4ms);
    }
    ::close(fd);
  });
  std::thread sender_thread([&] {
    RtpSenderParams p;
    p.port = port;
    RtpSender sender = RtpSender::open(p);
    const auto period = std::chrono::nanoseconds(kNsPerS / p.fps);
    const auto start = std::chrono::steady_clock::now() + 50ms;
    for (int i = 0; i < kCount; ++i) {
      std::this_thread::sleep_until(start + i * period);
      if (!sender.push(vision::gray_view_of(frames[static_cast<std::size_t>(i)]), i * period.count())) break;
    }
    (void)sender.finish();
    std::this_thread::sleep_for(1s);
    source.stop();
  });
  int readable = 0;
  int total = 0;
  std::vector<bool> seen(kCount, false);
  const Status status = source.run([&](const DecodedFrame& f) {
    ++total;
    const int index = testing::decode_index(f.y);
    if (index >= 0) ++readable;
    if (index >= 0 && index < kCount) seen[static_cast<std::size_t>(index)] = true;
  });
  sender_thread.join();
  noise_thread.join();
  const SourceStats stats = source.stats();
  std::string missing;
  for (int i = 0; i < kCount; ++i) {
    if (!seen[static_cast<std::size_t>(i)]) missing += " " + std::to_string(i);
  }
  std::printf("[ garbage ] %d frames (%d readable), invalid=%llu foreign=%llu ssrc_changes=%llu warnings=%llu "
              "decoder=%llu lost=%llu reached_sink=%llu dropped_at_sink=%llu discarded_damaged=%llu missing:%s\n",
              total, readable, static_cast<unsigned long long>(stats.rtp_invalid_packets),
              static_cast<unsigned long long>(stats.rtp_foreign_packets),
              static_cast<unsigned long long>(stats.rtp_ssrc_changes),
              static_cast<unsigned long long>(stats.warnings), static_cast<unsigned long long>(stats.decoder_warnings),
              static_cast<unsigned long long>(stats.rtp_packets_lost),
              static_cast<unsigned long long>(stats.frames_reached_sink),
              static_cast<unsigned long long>(stats.frames_dropped_at_sink),
              static_cast<unsigned long long>(stats.frames_discarded_damaged), missing.c_str());
  // Garbage that arrives before the stream's SSRC is locked passes the gate
  // uncounted; the noise starts after the stream, so normally all 200 count.
  if (!testing::kUnderTsan) {
    EXPECT_NEAR(static_cast<double>(stats.rtp_invalid_packets + stats.rtp_foreign_packets), 200.0, 5.0)
        << "every garbage datagram is counted";
  }
  EXPECT_TRUE(status.ok) << status.message;
  expect_transport_kept_frames(stats, static_cast<std::size_t>(total), kCount, 0.98,
                               "the stream must go on around the garbage");
  EXPECT_EQ(readable, total) << "with output_corrupt off, damaged frames are dropped, not shown";
}

TEST(RtpLoopback, ReportsSizeChangeWhenTheSenderRestartsWithAnotherSize) {
  HardDeadline deadline(30s, "caps change");
  const int port = testing::free_udp_port();
  VideoSource source = VideoSource::open_rtp(port, loopback_params(Codec::kH264));
  // The new sender's first packets are taken as strays until its SSRC is
  // followed, which can cost its first key frame: send two GOPs per size.
  constexpr int kPerSize = 60;
  std::thread sender_thread([&] {
    for (const auto& [w, h] : {std::pair{640, 480}, std::pair{320, 240}}) {
      RtpSenderParams p;
      p.port = port;
      p.width_px = w;
      p.height_px = h;
      const std::vector<cv::Mat> frames = testing::indexed_frames(kPerSize, w, h);
      RtpSender sender = RtpSender::open(p);
      const auto period = std::chrono::nanoseconds(kNsPerS / p.fps);
      const auto start = std::chrono::steady_clock::now();
      for (int i = 0; i < kPerSize; ++i) {
        std::this_thread::sleep_until(start + i * period);
        if (!sender.push(vision::gray_view_of(frames[static_cast<std::size_t>(i)]), i * period.count())) break;
      }
      (void)sender.finish();
      std::this_thread::sleep_for(200ms);
    }
    std::this_thread::sleep_for(800ms);
    source.stop();
  });
  int large = 0;
  int small = 0;
  const Status status = source.run([&](const DecodedFrame& f) {
    if (f.y.width_px == 640 && f.y.height_px == 480) ++large;
    if (f.y.width_px == 320 && f.y.height_px == 240) ++small;
  });
  sender_thread.join();
  const SourceStats stats = source.stats();
  std::printf("[ caps change ] 640x480: %d, 320x240: %d, caps changes %llu, status '%s'\n", large, small,
              static_cast<unsigned long long>(stats.caps_changes), status.message.c_str());
  EXPECT_TRUE(status.ok) << status.message;
  EXPECT_GE(static_cast<std::size_t>(large), testing::required_frames(kPerSize, 0.95));
  EXPECT_GE(static_cast<std::size_t>(small), testing::required_frames(kPerSize, 0.45));
  EXPECT_EQ(stats.rtp_ssrc_changes, 1U);
  if (!testing::kUnderTsan) {
    EXPECT_GE(stats.caps_changes, 1U);
    EXPECT_EQ(stats.width_px, 320);
  }
}

}  // namespace
}  // namespace tgboa::ingest
