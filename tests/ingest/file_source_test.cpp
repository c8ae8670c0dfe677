// Replay of recorded files and the test pattern through VideoSource, and
// the error paths: missing or non-video files, bad ports, stop().

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>
#include <tuple>
#include <vector>

#include "ingest_test_support.hpp"
#include "support/run_process.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/yaml_params.hpp"
#include "tgboa/ingest/decode_only.hpp"
#include "tgboa/ingest/video_source.hpp"

namespace tgboa::ingest {
namespace {

using namespace std::chrono_literals;
using testing::HardDeadline;

// Records `frames` frames of 640x480 H.264 (moving ball, 90 fps) once per test binary.
class RecordedFile : public ::testing::Test {
 protected:
  static constexpr int kFrames = 90;
  static void SetUpTestSuite() {
    dir_ = tgboa::testing::make_temp_dir("ingest");
    path_ = dir_ + "/ball.mkv";
    const std::string cmd =
        "timeout 30 gst-launch-1.0 -q videotestsrc num-buffers=" + std::to_string(kFrames) +
        " pattern=ball ! video/x-raw,width=640,height=480,framerate=90/1 ! x264enc tune=zerolatency "
        "speed-preset=ultrafast key-int-max=30 ! h264parse ! matroskamux ! filesink location=" +
        tgboa::testing::shell_quote(path_);
    const auto r = tgboa::testing::run_command(cmd);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

  static std::string dir_;
  static std::string path_;
};
std::string RecordedFile::dir_;
std::string RecordedFile::path_;

struct Replay {
  Status status;
  std::vector<std::int64_t> pts;
  std::vector<std::uint64_t> seqs;
  std::vector<double> means;
  double elapsed_s = 0;
  SourceStats stats;
};

Replay replay(const std::string& path, bool realtime, const IngestParams& params = IngestParams{}) {
  VideoSource source = VideoSource::open_file(path, realtime, params);
  Replay r;
  testing::StopAfter<VideoSource> guard(source, 20s);
  const auto t0 = std::chrono::steady_clock::now();
  r.status = source.run([&](const DecodedFrame& f) {
    EXPECT_EQ(f.y.width_px, 640);
    EXPECT_EQ(f.y.height_px, 480);
    EXPECT_FALSE(f.has_capture_time);
    r.pts.push_back(f.pts_ns);
    r.seqs.push_back(f.seq);
    r.means.push_back(testing::mean_of(f.y, 0, 0, f.y.width_px, f.y.height_px));
  });
  r.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.stats = source.stats();
  return r;
}

TEST_F(RecordedFile, FastReplayYieldsEveryFrameOnceAndRepeatsExactly) {
  HardDeadline deadline(30s, "fast replay");
  const Replay a = replay(path_, false);
  const Replay b = replay(path_, false);
  ASSERT_TRUE(a.status.ok && a.status.eos) << a.status.message;
  ASSERT_TRUE(b.status.ok && b.status.eos) << b.status.message;
  ASSERT_EQ(a.pts.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(a.pts, b.pts);
  EXPECT_EQ(a.means, b.means) << "decoding is deterministic";
  for (std::size_t i = 0; i < a.seqs.size(); ++i) {
    EXPECT_EQ(a.seqs[i], i);
    if (i > 0) {
      EXPECT_GT(a.pts[i], a.pts[i - 1]);
    }
  }
  EXPECT_EQ(a.stats.frames_dropped_at_sink, 0U);
  EXPECT_EQ(a.stats.caps_changes, 0U);
  std::printf("[ replay ] %d frames in %.3f s (%.0f frames/s), caps %s\n", kFrames, a.elapsed_s,
              kFrames / a.elapsed_s, a.stats.caps.c_str());
}

// The decoder-alone reference of `tgboa bench` decodes what replay yields,
// with the threading the settings ask for (read back from avdec_h264).
TEST_F(RecordedFile, DecoderAloneDecodesEveryFrameReplayYieldsWithTheAskedThreading) {
  HardDeadline deadline(60s, "decoder alone");
  const DecodeOnlyResult d = decode_only(path_, IngestParams{}, 20.0);
  EXPECT_EQ(d.frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(d.decoder, "avdec_h264");
  EXPECT_GT(d.wall_s, 0.0);
  EXPECT_GT(d.cpu_s, 0.0);
  EXPECT_EQ(d.decoder_max_threads, 0) << "0: libav's choice, the default";
  EXPECT_EQ(d.decoder_thread_type, "auto");
  for (const auto& [threads, type, name] : {std::tuple{1, DecoderThreadType::kSlice, "slice"},
                                           std::tuple{2, DecoderThreadType::kFrame, "frame"}}) {
    IngestParams p;
    p.file_decoder_threads = threads;
    p.file_decoder_thread_type = type;
    const DecodeOnlyResult e = decode_only(path_, p, 20.0);
    EXPECT_EQ(e.frames, static_cast<std::uint64_t>(kFrames)) << name;
    EXPECT_EQ(e.decoder_max_threads, threads) << name;
    EXPECT_EQ(e.decoder_thread_type, name);
  }
}

// Threading changes how the decoder spreads its work, never the pictures.
TEST_F(RecordedFile, EveryFileDecoderThreadingYieldsTheSameFrames) {
  HardDeadline deadline(60s, "decoder threading");
  const Replay reference = replay(path_, false);
  ASSERT_TRUE(reference.status.ok && reference.status.eos) << reference.status.message;
  for (const int threads : {1, 2, 3}) {
    for (const auto& c : kDecoderThreadTypeChoices) {
      IngestParams p;
      p.file_decoder_threads = threads;
      p.file_decoder_thread_type = c.value;
      const Replay r = replay(path_, false, p);
      ASSERT_TRUE(r.status.ok && r.status.eos) << c.name << " " << threads << ": " << r.status.message;
      EXPECT_EQ(r.pts, reference.pts) << c.name << " " << threads;
      EXPECT_EQ(r.means, reference.means) << c.name << " " << threads;
    }
  }
}

TEST(DecodeOnlyErrors, AMissingOrUndecodableFileIsAConfigErrorNamingIt) {
  HardDeadline deadline(30s, "decode-only errors");
  const std::string dir = tgboa::testing::make_temp_dir("decode-only");
  const std::string text = dir + "/notes.mkv";
  std::ofstream(text) << "not a video\n";
  for (const std::string& path : {dir + "/missing.mkv", text}) {
    try {
      (void)decode_only(path, IngestParams{}, 10.0);
      ADD_FAILURE() << path << " did not throw";
    } catch (const core::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST_F(RecordedFile, RunTwiceOnOneSourceReplaysFromTheStart) {
  HardDeadline deadline(30s, "rerun");
  VideoSource source = VideoSource::open_file(path_, false, IngestParams{});
  std::vector<std::int64_t> first;
  std::vector<std::int64_t> second;
  ASSERT_TRUE(source.run([&](const DecodedFrame& f) { first.push_back(f.pts_ns); }).eos);
  ASSERT_TRUE(source.run([&](const DecodedFrame& f) { second.push_back(f.pts_ns); }).eos);
  EXPECT_EQ(first.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(first, second);
}

TEST_F(RecordedFile, LoopsPlayWithinOneRunBySeekingBackToTheStart) {
  HardDeadline deadline(30s, "loops");
  VideoSource source = VideoSource::open_file(path_, false, IngestParams{});
  source.set_loops(3);
  std::vector<std::int64_t> pts;
  std::vector<double> means;
  const Status st = source.run([&](const DecodedFrame& f) {
    pts.push_back(f.pts_ns);
    means.push_back(testing::mean_of(f.y, 0, 0, f.y.width_px, f.y.height_px));
  });
  ASSERT_TRUE(st.ok && st.eos) << st.message;
  ASSERT_EQ(pts.size(), static_cast<std::size_t>(3 * kFrames));
  for (std::size_t i = 0; i < static_cast<std::size_t>(kFrames); ++i) {
    EXPECT_EQ(pts[i + kFrames], pts[i]);  // every loop is the file from its start
    EXPECT_EQ(means[i + 2 * kFrames], means[i]);
  }
}

TEST_F(RecordedFile, RealtimeReplayTakesAboutTheFileDuration) {
  HardDeadline deadline(30s, "realtime replay");
  const Replay r = replay(path_, true);
  ASSERT_TRUE(r.status.ok && r.status.eos) << r.status.message;
  EXPECT_EQ(r.pts.size(), static_cast<std::size_t>(kFrames));
  const double duration_s = kFrames / 90.0;
  EXPECT_GT(r.elapsed_s, 0.8 * duration_s) << "realtime replay must be paced";
}

TEST_F(RecordedFile, StopFromAnotherThreadEndsRealtimeReplayPromptly) {
  HardDeadline deadline(20s, "stop replay");
  VideoSource source = VideoSource::open_file(path_, true, IngestParams{});
  int frames = 0;
  std::chrono::steady_clock::time_point stop_at;
  std::thread stopper([&] {
    std::this_thread::sleep_for(300ms);
    stop_at = std::chrono::steady_clock::now();
    source.stop();
  });
  const Status status = source.run([&](const DecodedFrame&) { ++frames; });
  const auto stopped = std::chrono::steady_clock::now();
  stopper.join();
  EXPECT_TRUE(status.ok);
  EXPECT_FALSE(status.eos);
  EXPECT_LT(frames, kFrames);
  EXPECT_LT(stopped - stop_at, testing::reaction_bound(200ms));
}

TEST(VideoSourceErrors, MissingFileThrowsOneLineNamingThePath) {
  HardDeadline deadline(10s, "missing file");
  try {
    (void)VideoSource::open_file("/nonexistent/clip.mkv", false, IngestParams{});
    FAIL() << "no error";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "ingest.file");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clip.mkv"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
  }
}

TEST(VideoSourceErrors, TextFileThrowsNotAVideo) {
  HardDeadline deadline(15s, "text file");
  const std::string dir = tgboa::testing::make_temp_dir("ingest-text");
  const std::string path = dir + "/notes.txt";
  {
    std::ofstream out(path);
    for (int i = 0; i < 200; ++i) out << "this is not a video, line " << i << "\n";
  }
  try {
    (void)VideoSource::open_file(path, false, IngestParams{});
    ADD_FAILURE() << "no error";
  } catch (const core::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not a decodable video file"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    std::printf("[ text file ] %s\n", what.c_str());
  }
  std::filesystem::remove_all(dir);
}

TEST(VideoSourceErrors, AudioOnlyFileThrowsNotAVideo) {
  HardDeadline deadline(20s, "audio file");
  const std::string dir = tgboa::testing::make_temp_dir("ingest-audio");
  const std::string path = dir + "/tone.mkv";
  const auto rec = tgboa::testing::run_command(
      "timeout 20 gst-launch-1.0 -q audiotestsrc num-buffers=20 ! audioconvert ! vorbisenc ! matroskamux ! "
      "filesink location=" + tgboa::testing::shell_quote(path));
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  try {
    (void)VideoSource::open_file(path, false, IngestParams{});
    ADD_FAILURE() << "no error";
  } catch (const core::ConfigError& e) {
    std::printf("[ audio file ] %s\n", e.what());
    EXPECT_EQ(e.key(), "ingest.file");
    EXPECT_NE(std::string(e.what()).find("no decodable video stream"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

TEST(VideoSourceFile, PlaysTheVideoOfAFileThatAlsoHasAudio) {
  HardDeadline deadline(20s, "audio+video file");
  const std::string dir = tgboa::testing::make_temp_dir("ingest-av");
  const std::string path = dir + "/av.mkv";
  const auto rec = tgboa::testing::run_command(
      "timeout 20 gst-launch-1.0 -q -e videotestsrc num-buffers=30 ! video/x-raw,width=320,height=240 ! x264enc ! "
      "h264parse ! matroskamux name=m ! filesink location=" + tgboa::testing::shell_quote(path) +
      " audiotestsrc num-buffers=30 ! audioconvert ! vorbisenc ! m.");
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  VideoSource source = VideoSource::open_file(path, false, IngestParams{});
  testing::StopAfter<VideoSource> guard(source, 10s);
  int frames = 0;
  const Status status = source.run([&](const DecodedFrame& f) {
    ++frames;
    EXPECT_EQ(f.y.width_px, 320);
  });
  EXPECT_TRUE(status.eos) << status.message;
  EXPECT_EQ(frames, 30);
  std::filesystem::remove_all(dir);
}

TEST(VideoSourceErrors, PortOutOfRangeThrows) {
  EXPECT_THROW((void)VideoSource::open_rtp(0, IngestParams{}), core::ConfigError);
  EXPECT_THROW((void)VideoSource::open_rtp(65536, IngestParams{}), core::ConfigError);
  EXPECT_THROW((void)VideoSource::open_rtp(-5, IngestParams{}), core::ConfigError);
}

TEST(VideoSourceErrors, PortInUseThrowsAtOpen) {
  HardDeadline deadline(10s, "port in use");
  IngestParams p;
  p.bind_address = "127.0.0.1";
  const int port = testing::free_udp_port();
  VideoSource first = VideoSource::open_rtp(port, p);
  try {
    (void)VideoSource::open_rtp(port, p);
    ADD_FAILURE() << "second bind succeeded";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "ingest.port");
    std::printf("[ port in use ] %s\n", e.what());
  }
}

TEST(VideoSourceErrors, BadBindAddressThrowsAtOpen) {
  IngestParams p;
  p.bind_address = "not-an-address.invalid";
  EXPECT_THROW((void)VideoSource::open_rtp(testing::free_udp_port(), p), core::ConfigError);
}

TEST(VideoSourceStop, StopFromAnotherThreadEndsAnIdleRtpRunWithinABound) {
  HardDeadline deadline(10s, "stop idle rtp");
  IngestParams p;
  p.bind_address = "127.0.0.1";
  VideoSource source = VideoSource::open_rtp(testing::free_udp_port(), p);
  std::chrono::steady_clock::time_point stop_at;
  std::thread stopper([&] {
    std::this_thread::sleep_for(200ms);
    stop_at = std::chrono::steady_clock::now();
    source.stop();
  });
  int frames = 0;
  const Status status = source.run([&](const DecodedFrame&) { ++frames; });
  const auto returned = std::chrono::steady_clock::now();
  stopper.join();
  EXPECT_TRUE(status.ok);
  EXPECT_FALSE(status.eos);
  EXPECT_EQ(frames, 0);
  EXPECT_LT(returned - stop_at, testing::reaction_bound(200ms)) << "stop() must be honoured within about pull_timeout_ms";
}

TEST(VideoSourceStop, StopBeforeRunMakesRunReturnAtOnce) {
  VideoSource source = VideoSource::open_test_pattern(64, 48, 30, 1000);
  source.stop();
  const auto t0 = std::chrono::steady_clock::now();
  const Status status = source.run([](const DecodedFrame&) {});
  EXPECT_TRUE(status.ok);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, testing::reaction_bound(100ms));
}

TEST(TestPattern, DeliversTheRequestedFramesThenEndOfStream) {
  HardDeadline deadline(10s, "test pattern");
  VideoSource source = VideoSource::open_test_pattern(320, 240, 90, 45);
  testing::StopAfter<VideoSource> guard(source, 5s);
  std::vector<double> means;
  const Status status = source.run([&](const DecodedFrame& f) {
    EXPECT_EQ(f.y.width_px, 320);
    EXPECT_EQ(f.y.height_px, 240);
    EXPECT_GE(f.y.stride_bytes, 320);
    means.push_back(testing::mean_of(f.y, 0, 0, 320, 240));
  });
  EXPECT_TRUE(status.ok && status.eos) << status.message;
  EXPECT_EQ(means.size(), 45U);
  EXPECT_NE(means.front(), means.back()) << "the ball moves";
  EXPECT_NE(source.stats().caps.find("I420"), std::string::npos);
}

TEST(TestPattern, RejectsBadSizes) {
  EXPECT_THROW((void)VideoSource::open_test_pattern(0, 480, 90, 10), core::ConfigError);
  EXPECT_THROW((void)VideoSource::open_test_pattern(640, 480, 0, 10), core::ConfigError);
  EXPECT_THROW((void)VideoSource::open_test_pattern(640, 480, 90, 0), core::ConfigError);
}

TEST(IngestParams, ReadsYamlAndRejectsOutOfRangeKeys) {
  IngestParams p;
  core::read_yaml_text("codec: jpeg\njitter_latency_ms: 20\nbind_address: 127.0.0.1\n", p);
  EXPECT_EQ(p.codec, Codec::kJpeg);
  EXPECT_EQ(p.jitter_latency_ms, 20);
  EXPECT_EQ(p.bind_address, "127.0.0.1");
  IngestParams q;
  EXPECT_THROW(core::read_yaml_text("appsink_max_buffers: 0\n", q), core::ConfigError);
  EXPECT_THROW(core::read_yaml_text("codec: vp8\n", q), core::ConfigError);
  EXPECT_THROW(core::read_yaml_text("h264_payload_type: 33\n", q), core::ConfigError);
  core::read_yaml_text("file_decoder_threads: 4\nfile_decoder_thread_type: frame\n", p);
  EXPECT_EQ(p.file_decoder_threads, 4);
  EXPECT_EQ(p.file_decoder_thread_type, DecoderThreadType::kFrame);
  EXPECT_THROW(core::read_yaml_text("file_decoder_threads: 65\n", q), core::ConfigError);
  EXPECT_THROW(core::read_yaml_text("file_decoder_thread_type: fast\n", q), core::ConfigError);
}

TEST(IngestParams, DefaultsAreTheLowLatencyOnes) {
  const IngestParams p;
  EXPECT_EQ(p.jitter_latency_ms, 5);
  EXPECT_EQ(p.appsink_max_buffers, 2);
  EXPECT_EQ(p.h264_payload_type, 96);
  EXPECT_EQ(p.jpeg_payload_type, 26);
  EXPECT_EQ(p.bind_address, "0.0.0.0");
  EXPECT_GE(p.udp_buffer_bytes, 1 << 20);
  EXPECT_NO_THROW(p.validate());
}

}  // namespace
}  // namespace tgboa::ingest
