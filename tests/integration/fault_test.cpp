// Fault tests on loopback: the real RtpSender streams known
// obstacle layouts (each frame stamped with its index in the RFC 6051 capture
// time) through a seeded fault relay (loss, jitter, duplication, corruption;
// these kernels have no netem) or beside a flood of bad datagrams, into the
// real receiver and the threaded pipeline. Bad input must be counted and
// skipped, never crash or hang; the frames that arrive are decided with the
// right free sets. Plus: a resolution change mid-stream, and telemetry
// outputs that cannot be written (`tgboa live --jsonl /dev/full`).
//
// Every test streams a few seconds and has a hard deadline. Under TSan only
// the throughput expectations are relaxed (ingest_test_support.hpp).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <array>
#include <set>
#include <thread>

#include "ingest/ingest_test_support.hpp"
#include "integration/live_pipeline_support.hpp"
#include "support/rtp_garbage.hpp"
#include "support/run_process.hpp"
#include "support/udp_fault_relay.hpp"
#include "tgboa/ingest/rtp_sender.hpp"
#include "tgboa/ingest/video_source.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/scene/obstacle_scene.hpp"
#include "tgboa/sources/video_frame_source.hpp"

namespace tgboa {
namespace {

using ingest::testing::HardDeadline;
using ingest::testing::kUnderTsan;
using ingest::testing::required_frames;
using testing::config_for;
using testing::free_of;
using testing::kFramesPerLayout;
using testing::kLayouts;

constexpr int kFrames = 270;  // 3 s at 90 fps

using ingest::testing::rate_required;

class Faults : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("faults"); }
  void TearDown() override {
    if (std::getenv("TGBOA_KEEP") == nullptr) {
      std::filesystem::remove_all(dir_);
    } else {
      std::fprintf(stderr, "kept %s\n", dir_.c_str());
    }
  }
  std::string dir_;
};

// Frame records of the JSONL (other lines, such as events, are skipped).
std::vector<nlohmann::json> frame_records(const std::string& path) {
  std::vector<nlohmann::json> out;
  for (auto& j : testing::read_jsonl(path)) {
    if (j.contains("free") && j.contains("seq")) out.push_back(std::move(j));
  }
  return out;
}

struct Check {
  std::size_t records = 0;
  std::size_t stamped = 0;
  std::size_t right = 0;  // free set of the stamped frame or its successor (docs/ingest.md)
  std::set<std::int64_t> distinct;
  std::string first_wrong;
};

// Compares every decided frame's free set with what the sender sent.
Check check_free_sets(const std::vector<nlohmann::json>& records, scene::ObstacleScene& scene,
                      std::int64_t base_unix_ns, std::int64_t first, std::int64_t count, int width, int height) {
  Check c;
  for (const auto& j : records) {
    const std::int64_t sent = testing::stamped_index(j, base_unix_ns);
    if (sent < first || sent >= first + count) continue;
    if (j["width"].get<int>() != width || j["height"].get<int>() != height) continue;
    ++c.records;
    ++c.stamped;
    c.distinct.insert(sent);
    const auto got = j["free"].get<std::vector<int>>();
    const auto own = free_of(scene.blocked_regions(static_cast<std::uint64_t>(sent)));
    const auto next = free_of(scene.blocked_regions(static_cast<std::uint64_t>(sent + 1)));
    if (got == own || got == next) {
      ++c.right;
    } else if (c.first_wrong.empty()) {
      c.first_wrong = "frame stamped #" + std::to_string(sent) + ": " + j["free"].dump();
    }
  }
  return c;
}

void print_run(const char* what, const pipeline::RunResult& r) {
  const auto& s = r.source_stats;
  std::printf("[%s] frames in %llu planned %llu dropped_no_slot %llu | packets lost %llu late %llu duplicate %llu "
              "invalid %llu | decoder errors %llu caps changes %llu dropped at appsink %llu discarded damaged %llu | "
              "control steps %llu\n",
              what, static_cast<unsigned long long>(r.frames_in), static_cast<unsigned long long>(r.frames_planned),
              static_cast<unsigned long long>(r.dropped_no_slot), static_cast<unsigned long long>(s.packets_lost),
              static_cast<unsigned long long>(s.packets_late), static_cast<unsigned long long>(s.packets_duplicate),
              static_cast<unsigned long long>(s.invalid_packets), static_cast<unsigned long long>(s.decoder_errors),
              static_cast<unsigned long long>(s.caps_changes), static_cast<unsigned long long>(s.frames_dropped_at_sink),
              static_cast<unsigned long long>(s.frames_discarded_damaged), static_cast<unsigned long long>(r.control.steps));
}

void print_relay(const char* what, const testing::RelayCounters& c) {
  std::printf("[%s] relay: received %llu forwarded %llu dropped %llu duplicated %llu corrupted %llu reordered %llu "
              "overflow %llu discarded at stop %llu send errors %llu\n",
              what, static_cast<unsigned long long>(c.received), static_cast<unsigned long long>(c.forwarded),
              static_cast<unsigned long long>(c.dropped), static_cast<unsigned long long>(c.duplicated),
              static_cast<unsigned long long>(c.corrupted), static_cast<unsigned long long>(c.reordered),
              static_cast<unsigned long long>(c.overflow), static_cast<unsigned long long>(c.discarded_at_stop),
              static_cast<unsigned long long>(c.send_errors));
}

// Streams kFrames layout frames through `relay` (or straight to the receiver
// when null) into a live pipeline on `port`; returns the run's result.
struct LiveRun {
  pipeline::RunResult result;
  std::vector<nlohmann::json> records;
  std::int64_t base_unix_ns = 0;
};

LiveRun run_live(const std::string& dir, int port, int send_port, const ingest::IngestParams& in,
                 scene::ObstacleScene& scene, int key_int_frames = 30, int frames = kFrames) {
  sources::VideoFrameSource source(ingest::VideoSource::open_rtp(port, in), true, 1);
  ingest::RtpSenderParams out;
  out.port = send_port;
  out.key_int_frames = key_int_frames;
  ingest::RtpSender sender = ingest::RtpSender::open(out);
  LiveRun run;
  run.base_unix_ns = testing::stamp_base_unix_ns();
  std::thread send([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // receiver running
    testing::stream_layouts(sender, scene, 0, frames, run.base_unix_ns);
    (void)sender.finish();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last (delayed) packets arrive
    source.stop();
  });
  try {
    run.result = pipeline::run_pipeline(config_for(dir, false), source);
  } catch (...) {
    source.stop();
    send.join();  // never destroy a joinable thread: the exception reaches the test
    throw;
  }
  send.join();
  run.records = frame_records(dir + "/frames.jsonl");
  return run;
}

ingest::IngestParams loopback_params() {
  ingest::IngestParams in;
  in.bind_address = "127.0.0.1";
  return in;
}

// Every frame the source delivered was decided or counted as dropped.
void expect_every_frame_accounted(const pipeline::RunResult& r, const LiveRun& run) {
  EXPECT_EQ(r.frames_in, r.frames_planned + r.dropped_no_slot);
  EXPECT_EQ(run.records.size(), r.frames_planned);
  EXPECT_EQ(r.to_binarize.dropped + r.to_label.dropped + r.to_correlate.dropped + r.to_plan.dropped, 0u);
}

// The relay's link: one fault profile through the whole live path.
struct LinkRun {
  LiveRun live;
  testing::RelayCounters relay;
  Check check;
};

LinkRun run_link(const std::string& dir, const char* what, const testing::FaultProfile& faults,
                 const ingest::IngestParams& in, int key_int_frames) {
  const int port = ingest::testing::free_udp_port();
  testing::UdpFaultRelay relay(port, faults);
  scene::ObstacleScene scene = scene::ObstacleScene::layouts(640, 480, kLayouts, kFramesPerLayout, 7);
  LinkRun l;
  l.live = run_live(dir, port, relay.port(), in, scene, key_int_frames);
  relay.stop();
  l.relay = relay.counters();
  l.check = check_free_sets(l.live.records, scene, l.live.base_unix_ns, 0, kFrames, 640, 480);
  print_run(what, l.live.result);
  print_relay(what, l.relay);
  std::printf("[%s] decided %zu of %d sent (%.1f%%), %zu with the right free set, %zu wrong\n", what,
              l.check.records, kFrames, 100.0 * static_cast<double>(l.check.records) / kFrames, l.check.right,
              l.check.records - l.check.right);
  return l;
}

// (a) 5% loss, 20 ms uniform jitter (reordering), 2% duplication, seeded.
// Key frames every 10 frames: after a loss nothing is decoded until the
// next intact key frame, and at 5% loss hardly a 30-frame GOP starts
// intact (docs/testing.md).
TEST_F(Faults, LossJitterAndDuplicationKeepThePipelineRunningAndAreReported) {
  HardDeadline deadline(std::chrono::seconds(60), "loss/jitter test");
  testing::FaultProfile faults;
  faults.loss = 0.05;
  faults.jitter_ms = 20;
  faults.duplicate = 0.02;
  faults.seed = 42;
  // A jitter buffer longer than the jitter (as a user on such a link sets
  // it): with the default 5 ms, the reordering alone makes nearly every
  // frame late (docs/testing.md).
  ingest::IngestParams in = loopback_params();
  in.jitter_latency_ms = 40;
  const LinkRun l = run_link(dir_, "loss 5% jitter 20 ms dup 2%, jitter buffer 40 ms", faults, in, 10);
  const pipeline::RunResult& r = l.live.result;
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_GT(l.relay.dropped, 0u);
  EXPECT_GT(l.relay.duplicated, 0u);
  EXPECT_GT(l.relay.reordered, 0u);
  EXPECT_GT(r.source_stats.packets_lost, 0u) << "the loss must be reported";
  EXPECT_GT(r.control.steps, 2000u) << "the 1 kHz loop keeps flying through the loss";
  expect_every_frame_accounted(r, l.live);
  if (!kUnderTsan) {
    EXPECT_GT(r.frames_planned, 0u);
  }
  EXPECT_EQ(l.check.records, r.frames_planned) << "every decided frame carries its stamp";
  // x264 zerolatency cuts frames into slices and avdec_h264 conceals a
  // missing one without flagging the frame, so a concealed frame can show
  // a wrong free set (docs/ingest.md); with drop_damaged_frames what a loss
  // may have damaged never reaches the detector.
  EXPECT_GT(r.source_stats.frames_discarded_damaged, 0u);
  EXPECT_EQ(l.check.right, l.check.records) << l.check.first_wrong;
}

// 20 ms jitter alone with a jitter buffer that waits 40 ms: the reordering is
// repaired, most frames decided, every one with the right free set.
TEST_F(Faults, JitterIsRepairedByAJitterBufferLongerThanTheJitter) {
  HardDeadline deadline(std::chrono::seconds(60), "jitter test, 40 ms jitter buffer");
  testing::FaultProfile faults;
  faults.jitter_ms = 20;
  faults.duplicate = 0.02;
  faults.seed = 43;
  ingest::IngestParams in = loopback_params();
  in.jitter_latency_ms = 40;
  const LinkRun l = run_link(dir_, "jitter 20 ms dup 2%, jitter buffer 40 ms", faults, in, 10);
  const pipeline::RunResult& r = l.live.result;
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_GT(l.relay.reordered, 0u);
  expect_every_frame_accounted(r, l.live);
  // Not every frame: the first GOP can be lost when the stream's first
  // packets arrive out of order, and a packet the loaded relay delays past
  // the 40 ms costs the rest of its GOP (drop_damaged_frames). On a busy
  // machine such late packets multiply, hence only 60% asserted (the runs
  // behind it: docs/testing.md).
  EXPECT_GE(l.check.records, rate_required(kFrames, 0.6));
  EXPECT_EQ(l.check.right, l.check.records) << l.check.first_wrong;
}

// Duplication alone: duplicates are counted and dropped by the jitter buffer.
TEST_F(Faults, DuplicatedPacketsAreCountedAndHarmless) {
  HardDeadline deadline(std::chrono::seconds(60), "duplication test");
  testing::FaultProfile faults;
  faults.duplicate = 0.05;
  faults.seed = 44;
  const LinkRun l = run_link(dir_, "dup 5%", faults, loopback_params(), 30);
  const pipeline::RunResult& r = l.live.result;
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_GT(r.source_stats.packets_duplicate + r.source_stats.packets_late, 0u);
  expect_every_frame_accounted(r, l.live);
  EXPECT_GE(l.check.records, rate_required(kFrames, 0.99));
  EXPECT_EQ(l.check.right, l.check.records) << l.check.first_wrong;
}

// (b) A flood of bad datagrams mixed into a good H.264 stream.
struct FloodRun {
  LiveRun live;
  std::array<std::uint64_t, testing::kGarbageKinds> sent{};
  Check check;
};

FloodRun run_flood(const std::string& dir, const char* what, const testing::GarbageMix& mix) {
  const int port = ingest::testing::free_udp_port();
  testing::UdpFaultRelay tap(port, testing::FaultProfile{});  // a clean link that keeps copies of what it sent
  testing::RtpGarbage garbage(port, mix, &tap);
  scene::ObstacleScene scene = scene::ObstacleScene::layouts(640, 480, kLayouts, kFramesPerLayout, 7);
  FloodRun f;
  f.live = run_live(dir, port, tap.port(), loopback_params(), scene);
  garbage.stop();
  tap.stop();
  f.sent = garbage.sent();
  f.check = check_free_sets(f.live.records, scene, f.live.base_unix_ns, 0, kFrames, 640, 480);
  print_run(what, f.live.result);
  std::printf("[%s] sent: random %llu truncated %llu wrong pt %llu second ssrc %llu corrupted copies %llu\n", what,
              static_cast<unsigned long long>(f.sent[0]), static_cast<unsigned long long>(f.sent[1]),
              static_cast<unsigned long long>(f.sent[2]), static_cast<unsigned long long>(f.sent[3]),
              static_cast<unsigned long long>(f.sent[4]));
  std::printf("[%s] decided %zu of %d good frames (%.1f%%), %zu with the right free set\n", what, f.check.records,
              kFrames, 100.0 * static_cast<double>(f.check.records) / kFrames, f.check.right);
  return f;
}

// Every kind of garbage mixed into the stream, 500 datagrams a second:
// random datagrams, truncated RTP, a wrong payload type, a second sender's
// SSRC and corrupted late copies of real packets (the original arrived first).
TEST_F(Faults, AGarbageFloodIsCountedAndAtLeast95PercentOfGoodFramesAreDecided) {
  HardDeadline deadline(std::chrono::seconds(60), "garbage flood test");
  testing::GarbageMix mix;
  mix.weights = {1, 1, 1, 1, 1};
  mix.rate_hz = 500;
  mix.seed = 11;
  mix.max_duration = std::chrono::seconds(5);
  const FloodRun f = run_flood(dir_, "garbage 500/s", mix);
  const pipeline::RunResult& r = f.live.result;
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_GT(r.source_stats.invalid_packets, 0u) << "bad packets must be counted";
  for (std::size_t k = 0; k < f.sent.size(); ++k) EXPECT_GT(f.sent[k], 0u) << "kind " << k;
  EXPECT_GE(f.check.records, rate_required(kFrames, 0.95)) << "received " << r.frames_in;
  EXPECT_EQ(f.check.right, f.check.records) << f.check.first_wrong;
  expect_every_frame_accounted(r, f.live);
}

// A second sender (another SSRC, the same payload type) on the port while
// the drone's camera streams. The RTP gate (src/ingest/video_source.cpp,
// gate_rtp) follows a new SSRC only once the locked one has been silent for
// 200 ms or is outnumbered four to one, and for H.264 locks only on a
// packet that opens a key frame, so a stray sender that starts first never
// holds the stream (docs/testing.md has the runs before each rule).
TEST_F(Faults, ASecondSenderOnThePortDoesNotTakeOverTheStream) {
  HardDeadline deadline(std::chrono::seconds(60), "second sender test");
  testing::GarbageMix mix;
  mix.weights = {0, 0, 0, 1, 0};
  mix.rate_hz = 100;
  mix.seed = 12;
  mix.max_duration = std::chrono::seconds(5);
  const FloodRun f = run_flood(dir_, "second ssrc 100/s", mix);
  const pipeline::RunResult& r = f.live.result;
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_GT(r.source_stats.invalid_packets, 0u);
  EXPECT_GE(f.check.records, rate_required(kFrames, 0.95)) << "received " << r.frames_in;
  EXPECT_EQ(f.check.right, f.check.records) << f.check.first_wrong;
}

// Corrupted H.264 NAL units reach the decoder (the relay damages 2% of the
// packets' payloads past the NAL/FU headers): nothing crashes or hangs, the
// pipeline keeps deciding and the controller keeps flying. Not asserted: the
// content (libav conceals damaged slices without reporting an error, so
// many frames show wrong free sets; docs/testing.md).
TEST_F(Faults, CorruptedNalUnitsNeitherCrashNorStopThePipeline) {
  HardDeadline deadline(std::chrono::seconds(60), "corrupted NAL test");
  testing::FaultProfile faults;
  faults.corrupt = 0.02;
  faults.seed = 5;
  const LinkRun l = run_link(dir_, "corrupt 2%", faults, loopback_params(), 30);
  const pipeline::RunResult& r = l.live.result;
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  EXPECT_GT(l.relay.corrupted, 0u);
  expect_every_frame_accounted(r, l.live);
  if (!kUnderTsan) {
    EXPECT_GT(r.frames_planned, kFrames / 4u);
  }
  EXPECT_GT(r.control.steps, 2000u);
}

// (c) The sender restarts at another size: the grid follows, caps changes
// are counted, and frames of every size are decided with the right free sets.
TEST_F(Faults, AResolutionChangeMidStreamIsFollowedByTheGridAndBuffers) {
  // Under TSan every stage, the renderer and each frame-sized memcpy inside
  // GStreamer run several times slower; at 90 fps the receiver then drops
  // most frames for want of a free slot (docs/testing.md). There the point
  // is the races of the caps-change path, so the sender runs at 30 fps and
  // the decided fraction is not the claim.
  const std::int64_t period_ns = kUnderTsan ? 33'333'333 : 11'111'111;
  const int per_phase = kUnderTsan ? 120 : 180;
  const double decided_fraction = kUnderTsan ? 0.5 : 0.95;
  HardDeadline deadline(std::chrono::seconds(kUnderTsan ? 120 : 60), "resolution change test");
  const int port = ingest::testing::free_udp_port();
  sources::VideoFrameSource source(ingest::VideoSource::open_rtp(port, loopback_params()), true, 1);
  struct Phase {
    int width, height, first, count;
  };
  // 640x480 (reserved), 320x240 (smaller), 800x600 (larger than reserved: one allocation per slot).
  const std::vector<Phase> phases = {
      {640, 480, 0, per_phase}, {320, 240, per_phase, per_phase}, {800, 600, 2 * per_phase, per_phase}};
  std::vector<scene::ObstacleScene> scenes;
  for (const auto& p : phases) scenes.push_back(scene::ObstacleScene::layouts(p.width, p.height, kLayouts, kFramesPerLayout, 7));
  const std::int64_t base = testing::stamp_base_unix_ns();
  std::thread send([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    for (std::size_t i = 0; i < phases.size(); ++i) {
      ingest::RtpSenderParams out;
      out.port = port;
      out.width_px = phases[i].width;
      out.height_px = phases[i].height;
      ingest::RtpSender sender = ingest::RtpSender::open(out);  // a new SSRC, new sequence numbers
      testing::stream_layouts(sender, scenes[i], phases[i].first, phases[i].count, base, period_ns);
      (void)sender.finish();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    source.stop();
  });
  const pipeline::RunResult r = pipeline::run_pipeline(config_for(dir_, false), source);
  send.join();
  print_run("resolution change", r);
  ASSERT_TRUE(r.source_end.ok) << r.source_end.message;
  const auto records = frame_records(dir_ + "/frames.jsonl");
  EXPECT_GE(r.source_stats.caps_changes, 2u);
  for (std::size_t i = 0; i < phases.size(); ++i) {
    const Phase& p = phases[i];
    const Check c = check_free_sets(records, scenes[i], base, p.first, p.count, p.width, p.height);
    std::printf("[resolution %dx%d] decided %zu of %d (%.1f%%), %zu with the right free set\n", p.width, p.height,
                c.records, p.count, 100.0 * static_cast<double>(c.records) / p.count, c.right);
    EXPECT_EQ(c.right, c.records) << p.width << "x" << p.height << ": " << c.first_wrong;
    // The first key frame of a restarted sender arrives before the old SSRC
    // has been silent for 200 ms, so a phase starts at its second key frame
    // (30 frames later).
    EXPECT_GE(c.records, rate_required(p.count - 40, decided_fraction)) << p.width << "x" << p.height;
  }
  // Every record's size is one the sender sent; the larger size grew the slots.
  for (const auto& j : records) {
    const int w = j["width"].get<int>();
    EXPECT_TRUE(w == 640 || w == 320 || w == 800) << j.dump();
  }
  if (!kUnderTsan) {
    EXPECT_GT(r.resized_buffers, 0u);
  }
}

// (d) Telemetry outputs that fail: /dev/full takes the open but every write
// fails with ENOSPC; the flight loop must not notice.
const std::string kCli = testing::shell_quote(TGBOA_CLI_PATH);

std::string live_with_sender(int port, const std::string& live_args) {
  return "timeout 60 sh -c '" + std::string(TGBOA_CLI_PATH) + " send --port " + std::to_string(port) +
         " --duration 4 >/dev/null 2>&1 & snd=$!; " + std::string(TGBOA_CLI_PATH) + " live --rtp " +
         std::to_string(port) + " --bind 127.0.0.1 --quiet --duration 3 " + live_args +
         "; rc=$?; kill $snd 2>/dev/null; wait $snd; exit $rc'";
}

TEST_F(Faults, AFullTelemetryDiskIsReportedAndTheFlightGoesOn) {
  HardDeadline deadline(std::chrono::seconds(90), "/dev/full test");
  // The same run twice: telemetry to files, then to /dev/full.
  std::vector<nlohmann::json> summaries;
  for (const std::string& out : {dir_ + "/f.jsonl --csv " + dir_ + "/c.csv", std::string("/dev/full --csv /dev/full")}) {
    const int port = ingest::testing::free_udp_port();
    const std::string summary = dir_ + "/s.json";
    const auto r = testing::run_command(live_with_sender(port, "--jsonl " + out + " --summary " + summary));
    std::printf("[--jsonl %s] exit %d\n%s%s", out.c_str(), r.exit_code, r.out.c_str(), r.err.c_str());
    // Documented (README, "Faults"): the run completes, the summary reports
    // the write errors, the exit code is 0 (the flight was not affected).
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::ifstream in(summary);
    ASSERT_TRUE(in.good());
    summaries.push_back(nlohmann::json::parse(in));
    if (out.rfind("/dev/full", 0) == 0) {
      EXPECT_NE(r.out.find("write errors"), std::string::npos) << r.out;
    }
  }
  const auto& ok = summaries[0];
  const auto& full = summaries[1];
  EXPECT_EQ(ok["telemetry"]["write_errors"].get<std::uint64_t>(), 0u);
  EXPECT_GT(full["telemetry"]["write_errors"].get<std::uint64_t>(), 0u) << full["telemetry"].dump();
  EXPECT_NE(full["telemetry"].value("write_error", std::string()).find("space"), std::string::npos)
      << full["telemetry"].dump();
  // The flight loop does not notice: as many 1 kHz steps as with working files.
  const double steps_ok = ok["control"]["steps"].get<double>();
  const double steps_full = full["control"]["steps"].get<double>();
  std::printf("[/dev/full] control steps %.0f (files: %.0f), overruns %llu (files: %llu)\n", steps_full, steps_ok,
              full["control"]["overruns"].get<unsigned long long>(), ok["control"]["overruns"].get<unsigned long long>());
  // Under TSan the two instrumented processes' step counts scatter by about
  // 20% (wake-up stalls; docs/testing.md): throughput only.
  EXPECT_GT(steps_full, (kUnderTsan ? 0.6 : 0.9) * steps_ok);
  // And both fly at 1 kHz for the run's wall time (catch-up steps included).
  for (const auto* j : {&ok, &full}) {
    EXPECT_GT((*j)["control"]["steps"].get<double>(), 0.6 * 1000.0 * (*j)["wall_s"].get<double>()) << (*j)["control"].dump();
  }
  if (!kUnderTsan) {
    EXPECT_GT(full["frames"]["processed"].get<double>(), 0.8 * ok["frames"]["processed"].get<double>());
  }
}

TEST_F(Faults, ASummaryThatCannotBeWrittenFailsTheRun) {
  HardDeadline deadline(std::chrono::seconds(60), "summary on /dev/full test");
  const int port = ingest::testing::free_udp_port();
  const auto r = testing::run_command(live_with_sender(port, "--summary /dev/full"));
  std::printf("[summary /dev/full] exit %d\n%s", r.exit_code, r.err.c_str());
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("cannot write the summary"), std::string::npos) << r.err;
}

TEST_F(Faults, AnUnwritableOutputPathIsAOneLineUsageError) {
  // A directory as the JSONL path: the open fails (even as root) before
  // anything starts, so even without --quiet the error is the only line.
  for (const char* quiet : {"--quiet ", ""}) {
    for (const std::string& args :
         std::vector<std::string>{"--jsonl " + dir_, "--csv " + dir_, "--jsonl /proc/self/nonexistent/x.jsonl"}) {
      const auto r = testing::run_command(kCli + " live --rtp " + std::to_string(ingest::testing::free_udp_port()) +
                                          " --bind 127.0.0.1 --duration 1 " + quiet + args);
      EXPECT_EQ(r.exit_code, 2) << quiet << args << "\n" << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << quiet << args << ": one line expected:\n"
                                                                 << r.err;
    }
  }
}

}  // namespace
}  // namespace tgboa
