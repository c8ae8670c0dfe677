// The report of one frame (text and JSON) on the paper's Experiment 1, and
// the JSON read back as the plan `tgboa simulate --plan` flies.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "support/run_process.hpp"
#include "support/synthetic_frames.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/report/analysis_json.hpp"
#include "tgboa/report/analysis_text.hpp"
#include "tgboa/report/plan_file.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::report {
namespace {

// Experiment 1 (Section 3.1): R1 and R9-R13 blocked, R7 flown.
class Experiment1 : public ::testing::Test {
 protected:
  void SetUp() override {
    analyzer_.prepare(640, 480);
    frame_ = testing::frame_with_objects_in(analyzer_.grid(), testing::paper_experiment_blocked(1), 101);
    analysis_ = &analyzer_.analyze(vision::gray_view_of(frame_), 7);
  }
  std::string text() const {
    std::ostringstream out;
    print_analysis(out, "exp1.png", frame_.cols, frame_.rows, analyzer_, *analysis_, vision::VisionParams{});
    return out.str();
  }
  nlohmann::json json() const { return analysis_json("exp1.png", frame_.cols, frame_.rows, analyzer_, *analysis_); }

  plan::FrameAnalyzer analyzer_{vision::VisionParams{}, plan::CameraParams{}, plan::PlanParams{}};
  cv::Mat frame_;
  const plan::FrameAnalysis* analysis_ = nullptr;
};

TEST_F(Experiment1, TextHasTable3sRowsWithR7Starred) {
  const std::string out = text();
  EXPECT_NE(out.find("image: exp1.png (640x480)\n"), std::string::npos) << out;
  EXPECT_NE(out.find("free:    R2 R3 R4 R5 R6 R7 R8\n"), std::string::npos) << out;
  EXPECT_NE(out.find("blocked: R1 R9 R10 R11 R12 R13\n"), std::string::npos) << out;
  // Table 3 (with the R8 row Section 3.1 implies; tests/plan/paper_experiments_test.cpp).
  const char* rows[] = {"R2    f2 = (0, 0, 0) + t(10, -2.4, 0.613)",  "R3    f3 = (0, 0, 0) + t(10, -2.4, 1.838)",
                        "R4    f4 = (0, 0, 0) + t(10, -0.8, 1.838)",  "R5    f5 = (0, 0, 0) + t(10, 0.8, 1.838)",
                        "R6    f6 = (0, 0, 0) + t(10, 2.4, 1.838)",   "R7    f7 = (0, 0, 0) + t(10, 2.4, 0.613)",
                        "R8    f8 = (0, 0, 0) + t(10, 2.4, -0.613)"};
  for (const char* row : rows) EXPECT_NE(out.find(row), std::string::npos) << row << "\n" << out;
  EXPECT_NE(out.find("\n* R7 "), std::string::npos) << out;
  EXPECT_NE(out.find("x/10 = y/2.4 = z/0.613"), std::string::npos) << out;
  EXPECT_NE(out.find("selected: R7 (forced)"), std::string::npos) << out;
  EXPECT_EQ(out.find("R9    f9"), std::string::npos) << "a blocked region has no row\n" << out;
}

TEST_F(Experiment1, RegionListsSayNoneWhenEmpty) {
  EXPECT_EQ(region_list(*analysis_, true), "R2 R3 R4 R5 R6 R7 R8");
  EXPECT_EQ(region_list(*analysis_, false), "R1 R9 R10 R11 R12 R13");
  plan::FrameAnalyzer all_blocked{vision::VisionParams{}, plan::CameraParams{}, plan::PlanParams{}};
  all_blocked.prepare(640, 480);
  const cv::Mat f =
      testing::frame_with_objects_in(all_blocked.grid(), {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13}, 5);
  const auto& a = all_blocked.analyze(vision::gray_view_of(f));
  EXPECT_EQ(region_list(a, true), "none");
  const nlohmann::json j = analysis_json("b.png", f.cols, f.rows, all_blocked, a);
  EXPECT_TRUE(j["selected"].is_null());
  EXPECT_TRUE(j["trajectory"].is_null());
  EXPECT_EQ(plan_from_analysis(j, plan::PlanParams{}, "b.png").kind, plan::ReferencePlan::Kind::kHold);
}

TEST_F(Experiment1, JsonRoundTripsThroughThePlanReader) {
  const nlohmann::json j = json();
  EXPECT_EQ(j["free"], nlohmann::json({2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(j["selected"], 7);
  ASSERT_EQ(j["regions"].size(), 13u);
  ASSERT_EQ(j["trajectories"].size(), 7u);

  // Through the text a file holds, as `tgboa analyze --json > f; tgboa simulate --plan f`.
  const std::string dir = testing::make_temp_dir("report");
  const std::string path = dir + "/exp1.jsonl";
  std::ofstream(path) << "\n" << j.dump() << "\n" << j.dump() << "\n";
  const plan::ReferencePlan p = read_plan_file(path, plan::PlanParams{});
  std::filesystem::remove_all(dir);

  const auto& t = analysis_->plan.trajectory;
  ASSERT_EQ(p.kind, plan::ReferencePlan::Kind::kTrajectory);
  EXPECT_EQ(p.region, 7);
  EXPECT_EQ(p.vector_m, t.vector_m);
  EXPECT_DOUBLE_EQ(p.hold_s, t.hold_s);
  ASSERT_EQ(p.waypoint_count, t.waypoint_count);
  for (int i = 0; i < t.waypoint_count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // JSON keeps doubles exactly (shortest round-trip form).
    EXPECT_EQ(p.waypoints_m[k], t.waypoints_m[k] - t.origin_m) << i;
  }
  EXPECT_EQ(plan_from_analysis(j, plan::PlanParams{}, "x").waypoint_count, p.waypoint_count);
}

}  // namespace
}  // namespace tgboa::report
