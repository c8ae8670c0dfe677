// The ground-station view: the overlay against geometry computed here from
// the RegionGrid, the plan thread's copy (no allocation, drops instead of
// waiting), a slow encoder that must not slow a lock-step replay, and the
// real thing: H.264 over RTP on loopback, decoded by ingest::VideoSource and
// read packet by packet for what QGroundControl needs (payload type 96,
// SPS/PPS in band before every key frame, key frames every interval).

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "ingest/ingest_test_support.hpp"
#include "support/pipeline_config.hpp"
#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/ingest/video_file_writer.hpp"
#include "tgboa/ingest/video_source.hpp"
#include "tgboa/pipeline/memory_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/view/ground_view.hpp"
#include "tgboa/view/view_overlay.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::view {
namespace {

using namespace std::chrono_literals;
using ingest::testing::HardDeadline;
using ingest::testing::kUnderTsan;  // rates do not hold under TSan (ingest_test_support.hpp); the threads are still checked

constexpr int kW = 640;
constexpr int kH = 480;

// ---------------------------------------------------------------- overlay

double distance_to_segment(double px, double py, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  const double len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((px - ax) * dx + (py - ay) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(px - (ax + t * dx), py - (ay + t * dy));
}

// Distance from (x, y) to the outline of r (its outermost pixel rows/columns).
double distance_to_outline(int x, int y, const vision::PixelRect& r) {
  const int x1 = r.x_px + r.width_px - 1, y1 = r.y_px + r.height_px - 1;
  const bool inside_y = y >= r.y_px && y <= y1, inside_x = x >= r.x_px && x <= x1;
  double d = 1e9;
  if (inside_y) d = std::min({d, std::abs(double(x - r.x_px)), std::abs(double(x - x1))});
  if (inside_x) d = std::min({d, std::abs(double(y - r.y_px)), std::abs(double(y - y1))});
  return d;
}

ViewAnnotation annotation(int region_count, const std::vector<int>& blocked_ids, int flown) {
  ViewAnnotation a;
  a.seq = 42;
  a.region_count = region_count;
  for (int i = 0; i < region_count; ++i) {
    if (std::find(blocked_ids.begin(), blocked_ids.end(), i + 1) == blocked_ids.end()) {
      a.free_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
  }
  a.flown = flown;
  a.has_mode = true;
  a.mode = pipeline::FlightMode::kFlying;
  a.note = "vehicle_link ok OFFBOARD";
  return a;
}

TEST(ViewOverlay, ShadesBlockedRegionsKeepsFreeOnesAndPointsAtTheFlownRegion) {
  constexpr int kLevel = 200;
  const vision::RegionGrid grid(kW, kH, 4, 4);
  const std::vector<int> blocked = {3, 9, 10};
  constexpr int kFlown = 5;
  const ViewAnnotation a = annotation(grid.region_count(), blocked, kFlown);
  cv::Mat img(kH, kW, CV_8UC1, cv::Scalar(kLevel));
  draw_view_overlay(img, grid, a);

  // The geometry the drawing must follow, from the grid alone.
  const double cx = kW / 2.0, cy = kH / 2.0;
  const vision::Region& target = grid.region(kFlown - 1);
  const double tx = target.centre_u_px, ty = target.centre_v_px;
  const double arrow_len = std::hypot(tx - cx, ty - cy);
  const cv::Rect band = view_text_band(kW, kH);
  constexpr double kLineMargin = 5.0;   // a stroked line reaches 2-3 px from its axis at 640 px
  constexpr double kFrameMargin = 14.0;  // the flown frame: inset 6 px, 6 px wide
  const auto is_blocked = [&](int index) { return std::find(blocked.begin(), blocked.end(), index + 1) != blocked.end(); };

  int free_checked = 0, blocked_checked = 0;
  for (int y = 0; y < kH; y += 3) {
    for (int x = 0; x < kW; x += 3) {
      if (band.contains({x, y})) continue;
      const int index = grid.cell_region(grid.row_of_y(y), grid.col_of_x(x));
      const vision::PixelRect& r = grid.region(index).rect;
      if (distance_to_outline(x, y, r) <= kLineMargin) continue;
      if (index == kFlown - 1 && distance_to_outline(x, y, r) <= kFrameMargin) continue;
      if (distance_to_segment(x, y, cx, cy, tx, ty) <= kLineMargin + 2 ||
          std::hypot(x - tx, y - ty) <= 0.15 * arrow_len + 2 * kLineMargin) {
        continue;
      }
      const int v = img.at<std::uint8_t>(y, x);
      if (is_blocked(index)) {
        const double x1 = r.x_px + r.width_px - 1, y1 = r.y_px + r.height_px - 1;
        if (distance_to_segment(x, y, r.x_px, r.y_px, x1, y1) <= kLineMargin ||
            distance_to_segment(x, y, x1, r.y_px, r.x_px, y1) <= kLineMargin) {
          continue;
        }
        ASSERT_EQ(v, kLevel / 2) << "blocked R" << index + 1 << " at (" << x << "," << y << ") not shaded";
        ++blocked_checked;
      } else {
        ASSERT_EQ(v, kLevel) << "free R" << index + 1 << " at (" << x << "," << y << ") changed";
        ++free_checked;
      }
    }
  }
  EXPECT_GT(free_checked, 10000);
  EXPECT_GT(blocked_checked, 1500);

  // Every region's outline is ink, blocked or free (mid-edge samples, clear of the text).
  for (const vision::Region& r : grid.regions()) {
    const int mid_y = r.rect.y_px + r.rect.height_px / 3;
    const int mid_x = r.rect.x_px + r.rect.width_px / 3;
    EXPECT_EQ(img.at<std::uint8_t>(mid_y, r.rect.x_px), 255) << "left border of R" << r.id;
    EXPECT_EQ(img.at<std::uint8_t>(r.rect.y_px, mid_x), 255) << "top border of R" << r.id;
  }
  // Blocked regions are crossed: the diagonal's middle is ink.
  for (const int id : blocked) {
    const vision::PixelRect& r = grid.region(id - 1).rect;
    const int qx = r.x_px + r.width_px / 4, qy = r.y_px + r.height_px / 4;
    EXPECT_EQ(img.at<std::uint8_t>(qy, qx), 255) << "R" << id << " not crossed";
  }
  // The arrow runs from the image centre towards the flown region's centre,
  // and not the other way.
  for (const double t : {0.2, 0.4, 0.6, 0.8}) {
    const int x = static_cast<int>(std::lround(cx + t * (tx - cx)));
    const int y = static_cast<int>(std::lround(cy + t * (ty - cy)));
    EXPECT_EQ(img.at<std::uint8_t>(y, x), 255) << "arrow at t=" << t;
    const int ox = static_cast<int>(std::lround(cx - t * (tx - cx)));
    const int oy = static_cast<int>(std::lround(cy - t * (ty - cy)));
    EXPECT_NE(img.at<std::uint8_t>(oy, ox), 255) << "arrow drawn backwards at t=" << t;
  }
  // The flown region is framed: ink inside its outline, along its top.
  EXPECT_EQ(img.at<std::uint8_t>(target.rect.y_px + 6, target.rect.x_px + target.rect.width_px / 2), 255);
  // The text band holds the text: some ink in it.
  EXPECT_GT(cv::countNonZero(img(band) == 255), 50);
}

TEST(ViewOverlay, HoldDrawsNoArrowAndRejectsAFrameOfAnotherSize) {
  const vision::RegionGrid grid(kW, kH, 4, 4);
  cv::Mat img(kH, kW, CV_8UC1, cv::Scalar(100));
  draw_view_overlay(img, grid, annotation(grid.region_count(), {}, 0));
  // Where an arrow to R5 would be, inside free R1: untouched.
  const vision::Region& r5 = grid.region(4);
  const int x = static_cast<int>((kW / 2.0 + r5.centre_u_px) / 2), y = static_cast<int>((kH / 2.0 + r5.centre_v_px) / 2);
  EXPECT_EQ(img.at<std::uint8_t>(y, x), 100);
  cv::Mat small(kH / 2, kW / 2, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(draw_view_overlay(small, grid, annotation(grid.region_count(), {}, 0)), std::invalid_argument);
}

// ---------------------------------------------------------------- URL

TEST(ViewUrl, TakesUdpoutOnlyWithQgcDefaultPort) {
  GroundViewParams p;
  parse_view_url("udpout://10.0.0.7:5601", p);
  EXPECT_EQ(p.host, "10.0.0.7");
  EXPECT_EQ(p.port, 5601);
  parse_view_url("udpout://192.168.1.20", p);
  EXPECT_EQ(p.host, "192.168.1.20");
  EXPECT_EQ(p.port, 5600);
  for (const char* bad : {"udpin://0.0.0.0:5600", "serial:///dev/ttyUSB0:57600", "udp://1.2.3.4:5600",
                          "udpout://1.2.3.4:0", "udpout://1.2.3.4:70000", "udpout://:5600", "5600", ""}) {
    try {
      parse_view_url(bad, p);
      ADD_FAILURE() << bad << " accepted";
    } catch (const core::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("udpout://HOST:PORT"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
}

// ---------------------------------------------------------------- plan-thread side

// A sink that keeps what it was given; optionally slow.
class RecordingSink final : public ViewSink {
 public:
  explicit RecordingSink(std::chrono::milliseconds per_frame = 0ms) : per_frame_(per_frame) {}
  void open(int width_px, int height_px) override {
    std::lock_guard lock(mutex_);
    ++opens_;
    width_px_ = width_px;
    height_px_ = height_px;
  }
  bool push(const core::GrayView& frame, std::int64_t pts_ns, std::int64_t) override {
    std::this_thread::sleep_for(per_frame_);
    std::lock_guard lock(mutex_);
    if (pushed_ == 0) first_ = cv::Mat(frame.height_px, frame.width_px, CV_8UC1, const_cast<std::uint8_t*>(frame.data),
                                       static_cast<std::size_t>(frame.stride_bytes)).clone();
    if (pushed_ > 0 && pts_ns <= last_pts_ns_) pts_increasing_ = false;
    last_pts_ns_ = pts_ns;
    ++pushed_;
    return true;
  }
  ingest::Status finish() override {
    std::lock_guard lock(mutex_);
    ++finishes_;
    return ingest::Status::end_of_stream();
  }
  std::mutex mutex_;
  std::chrono::milliseconds per_frame_;
  int opens_ = 0, finishes_ = 0, width_px_ = 0, height_px_ = 0;
  std::uint64_t pushed_ = 0;
  std::int64_t last_pts_ns_ = 0;
  bool pts_increasing_ = true;
  cv::Mat first_;
};

pipeline::FrameRecord record_at(std::uint64_t seq, std::int64_t planned_ns) {
  pipeline::FrameRecord r;
  r.seq = seq;
  r.width_px = kW;
  r.height_px = kH;
  r.region_count = 13;
  r.t.planned_ns = planned_ns;
  return r;
}

TEST(GroundView, CopyOnThePlanThreadAllocatesNothingAndDropsWhenBuffersAreBusy) {
  GroundViewParams p;
  p.fps = 30;
  p.buffers = 3;
  auto sink = std::make_unique<RecordingSink>();
  GroundView v(p, vision::VisionParams{}, kW, kH, nullptr, std::move(sink));
  const cv::Mat frame(kH, kW, CV_8UC1, cv::Scalar(77));
  const core::GrayView gray = vision::gray_view_of(frame);
  const std::int64_t period_ns = 1'000'000'000LL / p.fps;
  // The encoder is not started: after three copies every buffer is busy.
  const bench::AllocCounter allocs;
  for (std::uint64_t i = 0; i < 60; ++i) {
    // 90 fps: two of three frames are not due at 30 fps.
    v.on_frame_image(record_at(i, 1'000'000'000LL + static_cast<std::int64_t>(i) * period_ns / 3), gray);
  }
  EXPECT_EQ(allocs.count(), 0u);
  const GroundViewCounters c = v.counters();
  EXPECT_EQ(c.offered, 60u);
  EXPECT_EQ(c.sent, 0u);
  // Frames 0, 3 and 6 are copied; 1, 2, 4, 5, 7, 8 are not due; from 9 on
  // every frame is due (the cadence waits for a buffer) and finds none.
  EXPECT_EQ(c.skipped_rate, 6u);
  EXPECT_EQ(c.dropped_busy, 51u);
}

std::vector<cv::Mat> layout_frames() {
  const vision::RegionGrid grid(kW, kH, 4, 4);
  return {testing::frame_with_objects_in(grid, {1, 9, 10, 11, 12, 13}, 1),
          testing::frame_with_objects_in(grid, {2, 9, 10, 11, 12, 13}, 2),
          testing::frame_with_objects_in(grid, {1, 8}, 3)};
}

TEST(GroundView, ASlowEncoderNeverDelaysALockStepReplay) {
  const HardDeadline deadline(30s, "slow-view replay");
  const std::string dir = testing::make_temp_dir("view-slow");
  constexpr std::uint64_t kFrames = 300;
  const pipeline::PipelineConfig c = testing::pipeline_test_config(dir, /*lock_step=*/true);
  GroundViewParams p;
  p.fps = 240;     // the rate gate lets most frames through: the busy buffer is what drops them
  p.buffers = 1;
  auto owned = std::make_unique<RecordingSink>(40ms);  // a hopeless encoder: 25 fps at best
  RecordingSink& sink = *owned;
  GroundView v(p, c.vision, c.pipeline.max_width_px, c.pipeline.max_height_px, nullptr, std::move(owned));
  pipeline::MemoryFrameSource source(layout_frames(), kFrames, 90.0, /*live=*/false);
  v.start();
  const pipeline::RunResult r = pipeline::run_pipeline(c, pipeline::PipelineParts{source, nullptr, {&v}});
  v.stop();
  std::filesystem::remove_all(dir);

  ASSERT_FALSE(r.error) << r.error->stage << ": " << r.error->what;
  EXPECT_EQ(r.frames_planned, kFrames) << "lock-step: every frame decided";
  // Waiting for this encoder would take 12 s; the replay itself takes well under one.
  if (!kUnderTsan) {
    EXPECT_LT(r.wall_s, 4.0);
  }
  const GroundViewCounters vc = v.counters();
  EXPECT_EQ(vc.offered, kFrames);
  EXPECT_GT(vc.dropped_busy, 0u);
  EXPECT_GE(vc.sent, 1u);
  EXPECT_EQ(vc.encoder_errors, 0u);
  EXPECT_EQ(vc.sent + vc.dropped_busy + vc.skipped_rate, kFrames) << "every offered frame has one fate";
  std::lock_guard lock(sink.mutex_);
  EXPECT_EQ(sink.opens_, 1);
  EXPECT_EQ(sink.finishes_, 1);
  EXPECT_EQ(sink.width_px_, kW);
  EXPECT_EQ(sink.height_px_, kH);
  EXPECT_TRUE(sink.pts_increasing_);
  // What reached the sink is annotated: the left border of the grid's second column is ink.
  ASSERT_FALSE(sink.first_.empty());
  EXPECT_EQ(sink.first_.at<std::uint8_t>(kH / 3, vision::RegionGrid(kW, kH, 4, 4).col_begin_px(1)), 255);
}

// ---------------------------------------------------------------- real RTP

// A live 60 fps pipeline with the RTP view attached, for `run_s` seconds.
pipeline::RunResult run_live_with_view(GroundView& v, double run_s) {
  const std::string dir = testing::make_temp_dir("view-live");
  const pipeline::PipelineConfig c = testing::pipeline_test_config(dir, /*lock_step=*/false);
  pipeline::MemoryFrameSource source(layout_frames(), static_cast<std::uint64_t>(run_s * 60), 60.0, /*live=*/true);
  v.start();
  pipeline::RunResult r = pipeline::run_pipeline(c, pipeline::PipelineParts{source, nullptr, {&v}});
  v.stop();
  std::filesystem::remove_all(dir);
  return r;
}

GroundViewParams loopback_view(int port) {
  GroundViewParams p;
  p.host = "127.0.0.1";
  p.port = port;
  p.fps = 30;
  p.key_int_frames = 10;  // a key frame every 1/3 s: several in a short test
  return p;
}

TEST(GroundView, StreamsAnnotatedH264ThatAReceiverDecodes) {
  const HardDeadline deadline(30s, "view over RTP");
  const int port = ingest::testing::free_udp_port();
  ingest::IngestParams ip;
  ip.codec = ingest::Codec::kH264;
  ip.bind_address = "127.0.0.1";
  ingest::VideoSource receiver = ingest::VideoSource::open_rtp(port, ip);

  struct Got {
    int width_px = 0, height_px = 0;
    double bright_border_share = 0;  // samples of the grid's x = 160 line that are bright
  };
  std::vector<Got> got;
  got.reserve(256);
  const int border_x = vision::RegionGrid(kW, kH, 4, 4).col_begin_px(1);
  std::thread rx([&] {
    (void)receiver.run([&](const ingest::DecodedFrame& f) {
      Got g{f.y.width_px, f.y.height_px, 0};
      if (f.y.width_px == kW && f.y.height_px == kH) {
        int bright = 0, samples = 0;
        for (int y = 10; y < kH - 40; y += 10, ++samples) {
          const std::uint8_t* row = f.y.row(y);
          if (*std::max_element(row + border_x - 3, row + border_x + 4) >= 200) ++bright;
        }
        g.bright_border_share = double(bright) / samples;
      }
      got.push_back(g);
    });
  });

  GroundView v(loopback_view(port), vision::VisionParams{}, kW, kH, nullptr);
  const pipeline::RunResult r = run_live_with_view(v, 2.5);
  std::this_thread::sleep_for(300ms);  // the tail of the stream
  receiver.stop();
  rx.join();

  ASSERT_FALSE(r.error) << r.error->what;
  const GroundViewCounters vc = v.counters();
  EXPECT_EQ(vc.encoder_errors, 0u) << v.last_error();
  EXPECT_GE(vc.sent, kUnderTsan ? 1u : 40u) << "30 fps for 2.5 s";
  EXPECT_GT(vc.skipped_rate, 0u) << "60 fps in, 30 fps out";
  ASSERT_GE(got.size(), kUnderTsan ? 1u : 30u) << "decoded frames of " << vc.sent << " sent";
  int annotated = 0;
  for (const Got& g : got) {
    EXPECT_EQ(g.width_px, kW);
    EXPECT_EQ(g.height_px, kH);
    if (g.bright_border_share >= 0.9) ++annotated;
  }
  EXPECT_GE(annotated, static_cast<int>(got.size()) * 9 / 10) << "grid line visible through H.264";
}

// What QGroundControl's udpsrc ! rtph264depay ! h264parse ! avdec_h264
// needs to join at any time: RTP v2, payload type 96, a 90 kHz clock, and
// SPS and PPS in band ahead of every IDR, which comes every key interval.
TEST(GroundView, SendsWhatQgcNeedsToJoinLate) {
  const HardDeadline deadline(30s, "view RTP packets");
  const int port = ingest::testing::free_udp_port();
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  const int rcvbuf = 8 << 20;
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  timeval tv{0, 200'000};
  (void)::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);

  std::atomic<bool> done{false};
  std::vector<std::vector<std::uint8_t>> packets;
  std::thread rx([&] {
    std::vector<std::uint8_t> buf(65536);
    while (!done.load()) {
      const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n > 0) packets.emplace_back(buf.begin(), buf.begin() + n);
    }
  });
  GroundView v(loopback_view(port), vision::VisionParams{}, kW, kH, nullptr);
  const pipeline::RunResult r = run_live_with_view(v, 2.0);
  std::this_thread::sleep_for(200ms);
  done.store(true);
  rx.join();
  ::close(fd);
  ASSERT_FALSE(r.error) << r.error->what;
  ASSERT_GT(packets.size(), kUnderTsan ? 0u : 30u);

  // Counted per access unit (RTP timestamp): x264's zerolatency cuts a
  // frame into several slices, each an IDR NAL unit of the same frame.
  int idr = 0, idr_with_config = 0;
  bool sps = false, pps = false;
  std::uint32_t ssrc = 0, ts = 0, last_idr_ts = 0;
  const auto nal = [&](int type) {
    if (type == 7) sps = true;
    if (type == 8) pps = true;
    if (type == 5 && (idr == 0 || ts != last_idr_ts)) {
      ++idr;
      last_idr_ts = ts;
      if (sps && pps) ++idr_with_config;
      sps = pps = false;
    }
  };
  for (std::size_t i = 0; i < packets.size(); ++i) {
    const std::vector<std::uint8_t>& p = packets[i];
    ASSERT_GE(p.size(), 13u);
    ASSERT_EQ(p[0] >> 6, 2) << "RTP version";
    ASSERT_EQ(p[1] & 0x7f, 96) << "payload type";
    const std::uint32_t s = (std::uint32_t{p[8]} << 24) | (std::uint32_t{p[9]} << 16) | (p[10] << 8) | p[11];
    ts = (std::uint32_t{p[4]} << 24) | (std::uint32_t{p[5]} << 16) | (p[6] << 8) | p[7];
    if (i == 0) ssrc = s;
    ASSERT_EQ(s, ssrc) << "one stream";
    std::size_t off = 12 + 4 * (p[0] & 0x0f);
    if ((p[0] & 0x10) != 0) {  // header extension (the capture time)
      ASSERT_GE(p.size(), off + 4);
      off += 4 + 4 * ((std::size_t{p[off + 2]} << 8) | p[off + 3]);
    }
    ASSERT_LT(off, p.size());
    const int type = p[off] & 0x1f;
    if (type == 24) {  // STAP-A: several NAL units
      for (std::size_t k = off + 1; k + 2 < p.size();) {
        const std::size_t len = (std::size_t{p[k]} << 8) | p[k + 1];
        if (k + 2 + len > p.size() || len == 0) break;
        nal(p[k + 2] & 0x1f);
        k += 2 + len;
      }
    } else if (type == 28) {  // FU-A: the start fragment names the NAL type
      ASSERT_LT(off + 1, p.size());
      if ((p[off + 1] & 0x80) != 0) nal(p[off + 1] & 0x1f);
    } else {
      nal(type);
    }
  }
  // 2 s at 30 fps with a key frame every 10 frames.
  EXPECT_GE(idr, kUnderTsan ? 1 : 4);
  EXPECT_EQ(idr_with_config, idr) << "every IDR has SPS and PPS ahead of it";
}

// ---------------------------------------------------------------- CLI

TEST(ViewCli, ReplayWithViewSendsAndReportsOneLine) {
  const HardDeadline deadline(60s, "tgboa replay --view");
  const std::string dir = testing::make_temp_dir("view-cli");
  const std::string file = dir + "/flight.mkv";
  {
    ingest::VideoFileWriter::Settings s;
    s.fps = 30;
    ingest::VideoFileWriter w = ingest::VideoFileWriter::open(file, s);
    const std::vector<cv::Mat> frames = layout_frames();
    for (int i = 0; i < 60; ++i) {
      ASSERT_TRUE(w.push(vision::gray_view_of(frames[static_cast<std::size_t>(i / 20)]), i * 33'333'333LL));
    }
    ASSERT_TRUE(w.finish().ok);
  }
  const std::string cli = testing::shell_quote(TGBOA_CLI_PATH);
  const int port = ingest::testing::free_udp_port();
  const testing::ProcessResult ok = testing::run_command(
      cli + " replay " + testing::shell_quote(file) + " --realtime --quiet --view udpout://127.0.0.1:" +
      std::to_string(port));
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  const std::string line = "tgboa: view: ";
  const std::size_t at = ok.err.find(line);
  ASSERT_NE(at, std::string::npos) << ok.err;
  EXPECT_NE(ok.err.find("frames sent to 127.0.0.1:" + std::to_string(port)), std::string::npos) << ok.err;
  EXPECT_GT(std::atoi(ok.err.c_str() + at + line.size()), kUnderTsan ? 0 : 20) << ok.err;

  for (const char* bad : {"udpin://0.0.0.0:5600", "udpout://1.2.3.4:99999"}) {
    const testing::ProcessResult r =
        testing::run_command(cli + " replay " + testing::shell_quote(file) + " --view " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("--view"), std::string::npos) << r.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tgboa::view
