// Runs the real `tgboa analyze` binary on real files.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/gray_view_of.hpp"
#include "tgboa/world/world_camera.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::app {
namespace {

using testing::run_command;
using testing::shell_quote;

const std::string kCli = TGBOA_CLI_PATH;
const std::string kSource = TGBOA_SOURCE_DIR;

class AnalyzeCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("analyze"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write_frame(const std::string& name, const std::vector<int>& blocked, bool colour = false) {
    const vision::RegionGrid grid(640, 480, 4, 4);
    cv::Mat f = testing::frame_with_objects_in(grid, blocked, 42);
    if (colour) cv::merge(std::vector<cv::Mat>{f, f, f}, f);
    const std::string path = dir_ + "/" + name;
    cv::imwrite(path, f);
    return path;
  }
  std::string dir_;
};

std::vector<nlohmann::json> json_lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

TEST_F(AnalyzeCli, JsonHasTheDocumentedShape) {
  const std::string img = write_frame("exp1.png", testing::paper_experiment_blocked(1));
  const auto r = run_command(shell_quote(kCli) + " analyze --json --select 7 " + shell_quote(img));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 1u);
  const auto& j = lines[0];
  EXPECT_EQ(j["image"]["path"], img);
  EXPECT_EQ(j["image"]["width"], 640);
  EXPECT_EQ(j["image"]["height"], 480);
  EXPECT_TRUE(j["threshold"].is_number_integer());
  ASSERT_EQ(j["objects"].size(), 6u);
  EXPECT_EQ(j["objects"][0]["bbox"].size(), 4u);
  EXPECT_EQ(j["objects"][0]["centroid"].size(), 2u);
  EXPECT_TRUE(j["objects"][0]["area"].is_number_integer());
  ASSERT_EQ(j["regions"].size(), 13u);
  for (const auto& reg : j["regions"]) {
    for (const char* key : {"id", "rect", "overlap_px", "free", "target_m"}) EXPECT_TRUE(reg.contains(key)) << key;
  }
  EXPECT_EQ(j["free"], nlohmann::json({2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(j["blocked"], nlohmann::json({1, 9, 10, 11, 12, 13}));
  EXPECT_EQ(j["selected"], 7);
  EXPECT_EQ(j["trajectory"]["region"], 7);
  EXPECT_NEAR(j["trajectory"]["vector_m"][1].get<double>(), 2.4, 1e-9);
  EXPECT_EQ(j["trajectory"]["waypoints_m"].size(), 5u);
  EXPECT_EQ(j["trajectory"]["hold_s"], 5.0);
  for (const char* key : {"binarize", "label", "correlate", "plan", "total"}) EXPECT_TRUE(j["timing_us"].contains(key));
}

TEST_F(AnalyzeCli, HumanOutputHasTheTableAndTheSelection) {
  const std::string img = write_frame("exp3.png", testing::paper_experiment_blocked(3), true);
  const auto r = run_command(shell_quote(kCli) + " analyze --select 12 " + shell_quote(img));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("blocked: R1 R8"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("* R12"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("f12 = (0, 0, 0) + t(10, -2.4, -1.838)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("x/10 = y/-2.4 = z/-1.838"), std::string::npos) << r.out;
}

TEST_F(AnalyzeCli, SeveralImagesGiveOneLineEachAndNumberedOverlays) {
  const std::string a = write_frame("a.png", testing::paper_experiment_blocked(1));
  const std::string b = write_frame("b.png", {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13});
  const auto r = run_command(shell_quote(kCli) + " analyze --json --overlay " + shell_quote(dir_ + "/ov.png") + " " +
                             shell_quote(a) + " " + shell_quote(b));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[1]["selected"].is_null());  // every region blocked: hold
  EXPECT_TRUE(lines[1]["trajectory"].is_null());
  EXPECT_EQ(lines[1]["select_reason"], "no_free_region");
  EXPECT_FALSE(cv::imread(dir_ + "/ov-1.png").empty());
  EXPECT_FALSE(cv::imread(dir_ + "/ov-2.png").empty());
}

void expect_usage_error(const std::string& args, const std::string& fragment) {
  const auto r = run_command(shell_quote(kCli) + " " + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line expected:\n" << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST_F(AnalyzeCli, BadInputIsOneLineAndExitTwo) {
  const std::string img = write_frame("ok.png", {1});
  expect_usage_error("analyze /nonexistent/frame.png", "no such image file");
  expect_usage_error("analyze", "images");
  expect_usage_error("analyze --select 0 " + shell_quote(img), "select");
  expect_usage_error("analyze --select 14 " + shell_quote(img), "only 13 regions");
  expect_usage_error("analyze --bogus " + shell_quote(img), "bogus");
  expect_usage_error("analyze --overlay /nonexistent/dir/x.png " + shell_quote(img), "does not exist");
  expect_usage_error("analyze " + shell_quote(img) + " /nonexistent/second.png", "second.png");
  {
    std::ofstream(dir_ + "/garbage.png") << "not a png at all";
    expect_usage_error("analyze " + shell_quote(dir_ + "/garbage.png"), "cannot decode");
  }
  {
    std::ofstream(dir_ + "/bad.yaml") << "vision:\n  min_object_area_px: -3\n";
    expect_usage_error("analyze --config " + shell_quote(dir_ + "/bad.yaml") + " " + shell_quote(img),
                       "vision.min_object_area_px");
  }
  {
    std::ofstream(dir_ + "/typo.yaml") << "vison:\n  polarity: dark\n";
    expect_usage_error("analyze --config " + shell_quote(dir_ + "/typo.yaml") + " " + shell_quote(img), "vison");
  }
  expect_usage_error("analyze --config /nonexistent.yaml " + shell_quote(img), "cannot open");
  expect_usage_error("frobnicate", "frobnicate");
}

TEST_F(AnalyzeCli, BundledSampleRunsOnTheDefaultProfile) {
  const auto r = run_command(shell_quote(kCli) + " analyze --json --config " +
                             shell_quote(kSource + "/pipelines/paper.yaml") + " " +
                             shell_quote(kSource + "/pipelines/samples/paper_exp1.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = json_lines(r.out).at(0);
  EXPECT_EQ(j["free"], nlohmann::json({2, 3, 4, 5, 6, 7, 8}));
}

// Still natural frames (the world camera's, written as PNG) through the CLI
// with the natural profile, in one run as a directory of stills would be:
// the level camera's horizon is the middle row of each (the sky test
// averages over the images in order, as over a flight's frames), the
// regions are those the in-process chain decides over the same sequence,
// and over the frames the profile blocks fewer regions wrongly than the
// paper's (whose Otsu split takes the bright sky for the object) and misses
// no more.
TEST_F(AnalyzeCli, NaturalProfileOnStillNaturalFramesSplitsAtTheMiddleRow) {
  const std::string natural_yaml = kSource + "/pipelines/natural.yaml";
  const Profile natural = load_profile(natural_yaml);
  world::RenderParams render = natural.render;
  const world::World w = world::generate_world(natural.world, 5003);
  world::WorldCamera camera(natural.camera, 640, 480, render, 7);
  const vision::RegionGrid grid(640, 480, natural.vision.grid_rows, natural.vision.grid_cols);
  constexpr int kFrames = 4;
  std::vector<cv::Mat> frames;
  std::vector<vision::Occupancy> truths;
  std::string images;
  for (int k = 0; k < kFrames; ++k) {
    const Eigen::Vector3d at = w.start_m + (k / 5.0) * (w.goal_m - w.start_m);
    cv::Mat gray;
    camera.render(w, at, std::atan2(w.goal_m.y() - w.start_m.y(), w.goal_m.x() - w.start_m.x()),
                  static_cast<std::uint64_t>(k), gray);
    const std::string img = dir_ + "/natural" + std::to_string(k) + ".png";
    ASSERT_TRUE(cv::imwrite(img, gray));
    images += " " + shell_quote(img);
    frames.push_back(gray.clone());
    // The truth's regions, through the natural profile's labeller and correlator.
    vision::ComponentLabeller labeller(640, 480);
    vision::RegionCorrelator correlator(natural.vision);
    correlator.reserve(640, 480);
    truths.emplace_back();
    correlator.process(labeller.process(vision::gray_view_of(camera.truth_mask())), grid, truths.back());
  }
  const auto r = run_command(shell_quote(kCli) + " analyze --json --config " + shell_quote(natural_yaml) + images);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), static_cast<std::size_t>(kFrames)) << r.out;
  const auto paper = run_command(shell_quote(kCli) + " analyze --json" + images);
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  const auto paper_lines = json_lines(paper.out);
  ASSERT_EQ(paper_lines.size(), static_cast<std::size_t>(kFrames)) << paper.out;
  plan::FrameAnalyzer in_process(natural.vision, natural.camera, natural.plan);
  int wrong_natural = 0;
  int wrong_paper = 0;
  int missed_natural = 0;
  int missed_paper = 0;
  for (int k = 0; k < kFrames; ++k) {
    const auto& j = lines[static_cast<std::size_t>(k)];
    const auto& jp = paper_lines[static_cast<std::size_t>(k)];
    const vision::Occupancy& truth = truths[static_cast<std::size_t>(k)];
    const plan::FrameAnalysis& a = in_process.analyze(vision::gray_view_of(frames[static_cast<std::size_t>(k)]));
    EXPECT_EQ(a.decision.split_row_px, 240) << "frame " << k;
    for (int i = 0; i < grid.region_count(); ++i) {
      const bool free = j["regions"][static_cast<std::size_t>(i)]["free"].get<bool>();
      const bool paper_free = jp["regions"][static_cast<std::size_t>(i)]["free"].get<bool>();
      EXPECT_EQ(free, a.occupancy.is_free(i)) << "frame " << k << " region " << i;
      wrong_natural += (!free && truth.is_free(i)) ? 1 : 0;
      wrong_paper += (!paper_free && truth.is_free(i)) ? 1 : 0;
      missed_natural += (free && !truth.is_free(i)) ? 1 : 0;
      missed_paper += (paper_free && !truth.is_free(i)) ? 1 : 0;
    }
  }
  EXPECT_LT(wrong_natural, wrong_paper);
  EXPECT_LE(missed_natural, missed_paper);
  std::printf("4 natural frames: natural profile %d false blocks, %d misses; paper profile %d, %d\n", wrong_natural,
              missed_natural, wrong_paper, missed_paper);
  const auto text = run_command(shell_quote(kCli) + " analyze --config " + shell_quote(natural_yaml) + " " +
                                shell_quote(dir_ + "/natural0.png"));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("above row 240; ground each row against its median"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("; objects at the horizon continue across it within 10 levels"), std::string::npos)
      << text.out;
}

// A body-fixed camera's still frame, rolled and pitched: with --attitude the
// natural profile's vision (horizon: attitude) splits it along the horizon
// of that attitude, as the in-process chain does, and blocks fewer regions
// wrongly than the same profile splitting it at the middle row.
TEST_F(AnalyzeCli, AttitudePlacesTheHorizonOfABodyCamerasStill) {
  // The natural profile with horizon: attitude, each still's sky test its own
  // (the in-process analyzers below each see one frame).
  const std::string natural_yaml = kSource + "/pipelines/natural.yaml";
  std::string text;
  {
    std::ifstream in(natural_yaml);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"horizon: level", "horizon: attitude"},
                                 {"sky_contrast_frames: 90", "sky_contrast_frames: 1"}}) {
    const std::size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  const std::string yaml = dir_ + "/attitude.yaml";
  std::ofstream(yaml) << text;
  Profile natural = load_profile(yaml);
  ASSERT_EQ(natural.vision.horizon, vision::Horizon::kAttitude);
  natural.render.camera_mount = world::CameraMount::kBody;
  const world::World w = world::generate_world(natural.world, 5001);
  const vision::RegionGrid grid(640, 480, natural.vision.grid_rows, natural.vision.grid_cols);
  const double roll_deg = 14.0;
  const double pitch_deg = 9.0;
  const vision::CameraAttitude att{roll_deg * std::numbers::pi / 180.0, pitch_deg * std::numbers::pi / 180.0};
  int wrong_attitude = 0;
  int wrong_level = 0;
  int tilted = 0;  // frames split along the horizon (the others had no daylight sky over the ground)
  for (int k = 0; k < 3; ++k) {
    world::WorldCamera camera(natural.camera, 640, 480, natural.render, 9);
    world::CameraPose pose;
    pose.p_world_m = w.start_m + (k / 4.0) * (w.goal_m - w.start_m);
    pose.euler_rad = {att.roll_rad, att.pitch_rad,
                      std::atan2(w.goal_m.y() - w.start_m.y(), w.goal_m.x() - w.start_m.x())};
    cv::Mat gray;
    camera.render(w, pose, 0, gray);
    const std::string img = dir_ + "/body" + std::to_string(k) + ".png";
    ASSERT_TRUE(cv::imwrite(img, gray));
    vision::ComponentLabeller labeller(640, 480);
    vision::RegionCorrelator correlator(natural.vision);
    correlator.reserve(640, 480);
    vision::Occupancy truth;
    correlator.process(labeller.process(vision::gray_view_of(camera.truth_mask())), grid, truth);

    const std::string base = shell_quote(kCli) + " analyze --json --config " + shell_quote(yaml) + " ";
    const auto with = run_command(base + "--attitude 14,9 " + shell_quote(img));
    ASSERT_EQ(with.exit_code, 0) << with.err;
    const auto without = run_command(base + shell_quote(img));
    ASSERT_EQ(without.exit_code, 0) << without.err;
    const auto j = json_lines(with.out).at(0);
    const auto jl = json_lines(without.out).at(0);
    plan::FrameAnalyzer in_process(natural.vision, natural.camera, natural.plan);
    const plan::FrameAnalysis& a = in_process.analyze(vision::gray_view_of(gray), 0, -1, &att);
    tilted += a.decision.tilted() ? 1 : 0;
    for (int i = 0; i < grid.region_count(); ++i) {
      const bool free = j["regions"][static_cast<std::size_t>(i)]["free"].get<bool>();
      const bool level_free = jl["regions"][static_cast<std::size_t>(i)]["free"].get<bool>();
      EXPECT_EQ(free, a.occupancy.is_free(i)) << "frame " << k << " region " << i;
      wrong_attitude += (!free && truth.is_free(i)) ? 1 : 0;
      wrong_level += (!level_free && truth.is_free(i)) ? 1 : 0;
    }
  }
  EXPECT_GE(tilted, 2);
  EXPECT_LT(wrong_attitude, wrong_level);
  std::printf("3 body-camera stills (roll %.0f, pitch %.0f deg): false blocks %d with the attitude, %d level\n",
              roll_deg, pitch_deg, wrong_attitude, wrong_level);
  const auto human = run_command(shell_quote(kCli) + " analyze --config " + shell_quote(yaml) + " --attitude 14,9 " +
                                 shell_quote(dir_ + "/body0.png"));
  ASSERT_EQ(human.exit_code, 0) << human.err;
  EXPECT_NE(human.out.find("above the horizon from row"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("ground each line along the horizon against its median"), std::string::npos) << human.out;
  // Bad attitudes, and one the profile would not use.
  const std::string img = shell_quote(dir_ + "/body0.png");
  const std::string config = " --config " + shell_quote(yaml) + " ";
  expect_usage_error("analyze" + config + "--attitude 14 " + img, "needs two numbers");
  expect_usage_error("analyze" + config + "--attitude 1,2,3 " + img, "needs two numbers");
  expect_usage_error("analyze" + config + "--attitude 14,x " + img, "'x' is not a number");
  expect_usage_error("analyze" + config + "--attitude 14,9deg " + img, "is not a number");
  expect_usage_error("analyze" + config + "--attitude nan,0 " + img, "is not a number");
  expect_usage_error("analyze" + config + "--attitude 200,0 " + img, "beyond +-180 degrees");
  expect_usage_error("analyze --config " + shell_quote(natural_yaml) + " --attitude 14,9 " + img,
                     "vision.horizon is not attitude");
}

}  // namespace
}  // namespace tgboa::app
