// The ingest -> pipeline adapter on a short recorded file: frames and PTS
// across loops, the sink stopping the source, stop() before run(), stats.

#include "tgboa/sources/video_frame_source.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "support/run_process.hpp"
#include "tgboa/ingest/video_file_writer.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::sources {
namespace {

constexpr int kFrames = 12;

class Recording : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = tgboa::testing::make_temp_dir("sources");
    path_ = dir_ + "/clip.mkv";
    ingest::VideoFileWriter::Settings s;
    s.width_px = 64;
    s.height_px = 48;
    s.fps = 30;
    ingest::VideoFileWriter w = ingest::VideoFileWriter::open(path_, s);
    cv::Mat frame(s.height_px, s.width_px, CV_8UC1);
    for (int i = 0; i < kFrames; ++i) {
      frame.setTo(cv::Scalar(20 * i));
      ASSERT_TRUE(w.push(vision::gray_view_of(frame), static_cast<std::int64_t>(i) * 33'333'333));
    }
    ASSERT_TRUE(w.finish().ok);
  }
  static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }
  static std::string dir_;
  static std::string path_;
};
std::string Recording::dir_;
std::string Recording::path_;

struct Collect final : pipeline::FrameSink {
  std::vector<std::int64_t> pts;
  std::size_t stop_after = 0;  // 0: never
  bool on_frame(const pipeline::SourceFrame& f) noexcept override {
    pts.push_back(f.pts_ns);
    return stop_after == 0 || pts.size() < stop_after;
  }
};

TEST_F(Recording, LoopsKeepThePtsIncreasing) {
  VideoFrameSource source(ingest::VideoSource::open_file(path_, false, ingest::IngestParams{}), false, 2);
  EXPECT_FALSE(source.live());
  EXPECT_NE(source.describe().find(" x2"), std::string::npos) << source.describe();
  Collect sink;
  const pipeline::SourceEnd end = source.run(sink);
  ASSERT_TRUE(end.ok) << end.message;
  EXPECT_TRUE(end.end_of_stream);
  ASSERT_EQ(sink.pts.size(), 2u * kFrames);
  for (std::size_t i = 1; i < sink.pts.size(); ++i) EXPECT_GT(sink.pts[i], sink.pts[i - 1]) << "frame " << i;
  // The second loop continues one frame step after the first ended (the
  // container keeps milliseconds: steps of 33 or 34 ms at 30 fps).
  std::int64_t min_step = sink.pts[1] - sink.pts[0];
  std::int64_t max_step = min_step;
  for (int i = 1; i < kFrames; ++i) {
    min_step = std::min(min_step, sink.pts[i] - sink.pts[i - 1]);
    max_step = std::max(max_step, sink.pts[i] - sink.pts[i - 1]);
  }
  const std::int64_t gap = sink.pts[kFrames] - sink.pts[kFrames - 1];
  EXPECT_GE(gap, min_step);
  EXPECT_LE(gap, max_step);
  EXPECT_EQ(source.stats().frames, 2u * kFrames);
}

TEST_F(Recording, SinkReturningFalseStopsTheSource) {
  VideoFrameSource source(ingest::VideoSource::open_file(path_, false, ingest::IngestParams{}), false, 1);
  Collect sink;
  sink.stop_after = 3;
  const pipeline::SourceEnd end = source.run(sink);
  EXPECT_TRUE(end.ok);
  EXPECT_FALSE(end.end_of_stream);
  EXPECT_EQ(end.message, "stopped by the pipeline");
  EXPECT_EQ(sink.pts.size(), 3u);
}

TEST_F(Recording, StopBeforeRunDeliversNothing) {
  VideoFrameSource source(ingest::VideoSource::open_file(path_, false, ingest::IngestParams{}), false, 1);
  source.stop();
  Collect sink;
  const pipeline::SourceEnd end = source.run(sink);
  EXPECT_TRUE(end.ok);
  EXPECT_FALSE(end.end_of_stream);
  EXPECT_TRUE(sink.pts.empty());
}

}  // namespace
}  // namespace tgboa::sources
