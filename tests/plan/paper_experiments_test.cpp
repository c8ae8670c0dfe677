// The paper's three experiments (Sections 3.1-3.3): frames with objects in
// exactly the regions the paper names must give its free sets and every
// vector of Tables 3, 4 and 5, to 1 mm.

#include <gtest/gtest.h>

#include <map>

#include "support/synthetic_frames.hpp"
#include "tgboa/plan/equations.hpp"
#include "tgboa/plan/frame_analyzer.hpp"
#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::plan {
namespace {

using Table = std::map<int, Eigen::Vector3d>;

std::string fmt_vec(const Eigen::Vector3d& v) {
  return "t(" + format_metres(v.x()) + ", " + format_metres(v.y()) + ", " + format_metres(v.z()) + ")";
}

// The vectors of Tables 3-5, with two departures from the print: Table 3 has
// no R8 row although Section 3.1 says R2-R8 are free, so R8 is added here with
// the vector Table 4 prints for it; and Table 4's R8 parametric and symmetric
// columns drop the sign of z, so its vector column (-0.613) is used.
const Table kTable3 = {{2, {10, -2.4, 0.613}}, {3, {10, -2.4, 1.838}}, {4, {10, -0.8, 1.838}},
                       {5, {10, 0.8, 1.838}},  {6, {10, 2.4, 1.838}},  {7, {10, 2.4, 0.613}},
                       {8, {10, 2.4, -0.613}}};
const Table kTable4 = {{1, {10, 0, 0}},       {3, {10, -2.4, 1.838}}, {4, {10, -0.8, 1.838}},
                       {5, {10, 0.8, 1.838}}, {6, {10, 2.4, 1.838}},  {7, {10, 2.4, 0.613}},
                       {8, {10, 2.4, -0.613}}};
const Table kTable5 = {{2, {10, -2.4, 0.613}},   {3, {10, -2.4, 1.838}},   {4, {10, -0.8, 1.838}},
                       {5, {10, 0.8, 1.838}},    {6, {10, 2.4, 1.838}},    {7, {10, 2.4, 0.613}},
                       {9, {10, 2.4, -1.838}},   {10, {10, 0.8, -1.838}},  {11, {10, -0.8, -1.838}},
                       {12, {10, -2.4, -1.838}}, {13, {10, -2.4, -0.613}}};

void check_experiment(int experiment, const Table& table, int paper_choice) {
  FrameAnalyzer analyzer(vision::VisionParams{}, CameraParams{}, PlanParams{});
  analyzer.prepare(640, 480);
  const cv::Mat frame =
      testing::frame_with_objects_in(analyzer.grid(), testing::paper_experiment_blocked(experiment), 100u + static_cast<unsigned>(experiment));
  const FrameAnalysis& a = analyzer.analyze(vision::gray_view_of(frame), paper_choice);

  std::vector<int> free_ids;
  for (int i = 0; i < a.occupancy.region_count; ++i) {
    if (a.occupancy.is_free(i)) free_ids.push_back(i + 1);
  }
  std::vector<int> expected_ids;
  for (const auto& [id, v] : table) expected_ids.push_back(id);
  ASSERT_EQ(free_ids, expected_ids) << "experiment " << experiment;

  for (const auto& [id, v] : table) {
    const LineTrajectory t = analyzer.planner().trajectory_to(id - 1, Eigen::Vector3d::Zero());
    EXPECT_NEAR(t.vector_m.x(), v.x(), 1e-3) << "R" << id;
    EXPECT_NEAR(t.vector_m.y(), v.y(), 1e-3) << "R" << id;
    EXPECT_NEAR(t.vector_m.z(), v.z(), 1e-3) << "R" << id;
    // The printed equations carry the table's numbers exactly.
    EXPECT_NE(vector_equation(t).find(fmt_vec(v)), std::string::npos) << vector_equation(t);
  }
  ASSERT_EQ(a.plan.kind, PlanKind::kGo);
  EXPECT_EQ(a.plan.selected_id(), paper_choice);
  EXPECT_EQ(a.plan.reason, SelectionReason::kForced);
  const auto& w = a.plan.trajectory;
  ASSERT_EQ(w.waypoint_count, 5);
  EXPECT_DOUBLE_EQ(w.hold_s, 5.0);
  for (int i = 1; i <= 5; ++i) {
    EXPECT_NEAR((w.waypoints_m[static_cast<std::size_t>(i - 1)] - table.at(paper_choice) * i / 5.0).norm(), 0.0, 2e-3);
  }
}

TEST(PaperExperiments, Experiment1GivesTable3AndFliesF7) { check_experiment(1, kTable3, 7); }
TEST(PaperExperiments, Experiment2GivesTable4AndFliesF1) { check_experiment(2, kTable4, 1); }
TEST(PaperExperiments, Experiment3GivesTable5AndFliesF12) { check_experiment(3, kTable5, 12); }

TEST(PaperExperiments, PolicyPicksTheRegionClosestToStraightAhead) {
  FrameAnalyzer analyzer(vision::VisionParams{}, CameraParams{}, PlanParams{});
  analyzer.prepare(640, 480);
  // Experiment 2 leaves R1 free: straight ahead wins, as the paper chose.
  cv::Mat f = testing::frame_with_objects_in(analyzer.grid(), testing::paper_experiment_blocked(2), 7);
  const FrameAnalysis& a = analyzer.analyze(vision::gray_view_of(f));
  EXPECT_EQ(a.plan.selected_id(), 1);
  EXPECT_EQ(a.plan.reason, SelectionReason::kPolicy);
}

}  // namespace
}  // namespace tgboa::plan
