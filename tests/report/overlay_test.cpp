// The annotated frame (the grid, tints, the selection), still-image loading,
// and `tgboa analyze` as one call.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/report/analyze_run.hpp"
#include "tgboa/report/gray_image.hpp"
#include "tgboa/report/overlay.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::report {
namespace {

const cv::Vec3b kWhite(255, 255, 255);
const cv::Vec3b kFree(255, 90, 0);  // blue, BGR

TEST(Overlay, DrawsTheGridAndMarksFreeRegions) {
  plan::FrameAnalyzer analyzer(vision::VisionParams{}, plan::CameraParams{}, plan::PlanParams{});
  analyzer.prepare(640, 480);
  const cv::Mat frame = testing::frame_with_objects_in(analyzer.grid(), testing::paper_experiment_blocked(1), 3);
  const auto& a = analyzer.analyze(vision::gray_view_of(frame), 7);
  const cv::Mat out = draw_overlay(frame, analyzer, a);
  ASSERT_EQ(out.type(), CV_8UC3);
  ASSERT_EQ(out.size(), frame.size());
  for (const vision::Region& r : analyzer.grid().regions()) {
    // Every region's left and right borders are drawn (objects are inset from them).
    int white = 0;
    for (int y = r.rect.y_px; y < r.rect.y_px + r.rect.height_px; ++y) {
      white += out.at<cv::Vec3b>(y, r.rect.x_px) == kWhite ? 1 : 0;
      white += out.at<cv::Vec3b>(y, r.rect.x_px + r.rect.width_px - 1) == kWhite ? 1 : 0;
    }
    EXPECT_GT(white, r.rect.height_px) << "R" << r.id;
    // Free regions other than the selected one carry a blue centre dot.
    if (a.occupancy.is_free(r.id - 1) && r.id != 7) {
      EXPECT_EQ(out.at<cv::Vec3b>(static_cast<int>(r.centre_v_px), static_cast<int>(r.centre_u_px)), kFree) << r.id;
    }
  }
  // Blocked R13 is tinted red, free R2 blue, away from borders and marks.
  const auto tint_at = [&](int id) {
    const vision::Region& r = analyzer.grid().region(id - 1);
    return out.at<cv::Vec3b>(r.rect.y_px + 5, r.rect.x_px + r.rect.width_px / 2);
  };
  EXPECT_GT(tint_at(13)[2], tint_at(13)[0]);
  EXPECT_GT(tint_at(2)[0], tint_at(2)[2]);
}

class AnalyzeRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("analyze_run");
    const vision::RegionGrid grid(640, 480, 4, 4);
    cv::Mat f = testing::frame_with_objects_in(grid, testing::paper_experiment_blocked(1), 42);
    cv::imwrite(dir_ + "/gray.png", f);
    cv::merge(std::vector<cv::Mat>{f, f, f}, f);
    cv::imwrite(dir_ + "/colour.png", f);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(AnalyzeRun, ColourAndGrayFilesReadTheSame) {
  const cv::Mat g = read_gray_image(dir_ + "/gray.png");
  const cv::Mat c = read_gray_image(dir_ + "/colour.png");
  ASSERT_EQ(c.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(g, c, cv::NORM_INF), 0.0);
}

TEST_F(AnalyzeRun, UnreadableImagesNameTheFile) {
  std::ofstream(dir_ + "/garbage.png") << "not a png";
  for (const std::string& path : {dir_ + "/garbage.png", dir_ + "/missing.png"}) {
    try {
      (void)read_gray_image(path);
      ADD_FAILURE() << path;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
    }
  }
}

TEST_F(AnalyzeRun, ReportsEveryImageAndNumbersTheOverlays) {
  AnalyzeSettings s;
  s.images = {dir_ + "/gray.png", dir_ + "/colour.png"};
  s.select_id = 7;
  s.overlay_path = dir_ + "/ov.png";
  std::ostringstream out;
  ASSERT_TRUE(analyze_images(s, out));
  EXPECT_NE(out.str().find("overlay: " + dir_ + "/ov-2.png\n"), std::string::npos) << out.str();
  EXPECT_EQ(cv::imread(dir_ + "/ov-1.png").size(), cv::Size(640, 480));
  EXPECT_FALSE(cv::imread(dir_ + "/ov-2.png").empty());

  s.json = true;
  s.overlay_path.clear();
  std::ostringstream json;
  ASSERT_TRUE(analyze_images(s, json));
  std::istringstream lines(json.str());
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) EXPECT_EQ(nlohmann::json::parse(line)["selected"], 7);
  EXPECT_EQ(n, 2);
}

TEST_F(AnalyzeRun, SelectingBeyondTheGridSaysHowManyRegionsThereAre) {
  AnalyzeSettings s;
  s.images = {dir_ + "/gray.png"};
  s.select_id = 14;
  std::ostringstream out;
  try {
    (void)analyze_images(s, out);
    ADD_FAILURE() << "no error";
  } catch (const SelectError& e) {
    EXPECT_EQ(e.select_id(), 14);
    EXPECT_EQ(e.region_count(), 13);
  }
  EXPECT_TRUE(out.str().empty());
}

TEST(OverlayPath, OneImageKeepsTheNameSeveralAreNumbered) {
  EXPECT_EQ(overlay_path("out/o.png", 0, 1), "out/o.png");
  EXPECT_EQ(overlay_path("out/o.png", 1, 3), "out/o-2.png");
  EXPECT_EQ(overlay_path("o.png", 0, 2), "o-1.png");
}

}  // namespace
}  // namespace tgboa::report
