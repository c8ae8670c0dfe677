// flight::simulate (`tgboa simulate` as a call): the paper's Figure 7 step
// response settles, a chain starts each plan where the previous ended, the
// CSV has one common-schema row per step, and the JSON report's shape.

#include "tgboa/flight/simulation.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "support/run_process.hpp"
#include "tgboa/flight/control_csv.hpp"

namespace tgboa::flight {
namespace {

SimulationSettings paper_settings(const Eigen::Vector3d& v, double duration_s) {
  SimulationSettings s;
  s.plans.push_back(plan::ReferencePlan::from_vector(v, 5, 5.0));
  s.duration_s = duration_s;
  return s;
}

TEST(Simulate, Figure7SettlesEveryWaypoint) {
  const SimulationReport r = simulate(paper_settings({10.0, 2.4, 0.613}, 25.0));
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(r.steps, 25000);
  EXPECT_DOUBLE_EQ(r.end_s, 25.0);
  EXPECT_LT((r.final_position_m - Eigen::Vector3d(10.0, 2.4, 0.613)).norm(), 0.05);
  ASSERT_EQ(r.plans.size(), 1u);
  EXPECT_DOUBLE_EQ(r.plans[0].start_s, 0.0);
  int waypoints = 0;
  for (int i = 0; i < r.metrics.waypoint_count(); ++i) {
    const auto& w = r.metrics.waypoint(i);
    if (w.index < 0) continue;
    ++waypoints;
    EXPECT_FALSE(std::isnan(w.settling_s)) << "waypoint " << w.index;
  }
  EXPECT_EQ(waypoints, 5);
  EXPECT_GT(r.sim_wall_s, 0.0);
  EXPECT_GE(r.wall_s, r.sim_wall_s);
}

TEST(Simulate, ChainStartsEachPlanWhereThePreviousEnded) {
  SimulationSettings s;
  s.plans = {plan::ReferencePlan::from_vector({5.0, 0.0, 0.0}, 2, 5.0),
             plan::ReferencePlan::from_vector({0.0, 5.0, 0.0}, 2, 5.0)};
  s.duration_s = 20.0;
  const SimulationReport r = simulate(s);
  ASSERT_EQ(r.plans.size(), 2u);
  EXPECT_NEAR(r.plans[1].start_s, 10.0, 1e-9);
  EXPECT_NEAR(r.plans[1].origin_m.x(), 5.0, 0.05);
  EXPECT_NEAR(r.final_position_m.x(), 5.0, 0.05);
  EXPECT_NEAR(r.final_position_m.y(), 5.0, 0.05);
}

TEST(Simulate, WritesOneCommonSchemaRowPerStep) {
  const std::string dir = tgboa::testing::make_temp_dir("simulation");
  SimulationSettings s = paper_settings({2.0, 0.0, 0.0}, 2.0);
  s.csv_path = dir + "/f.csv";
  const SimulationReport r = simulate(s);
  std::ifstream in(s.csv_path);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line + "\n", std::string(kControlCsvHeader));
  long long rows = 0;
  std::string last;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, r.steps);
  EXPECT_EQ(last.substr(0, 6), "1.999,");
  EXPECT_NE(last.find(",0,flying"), std::string::npos) << last;  // a plain vector: region 0
  std::filesystem::remove_all(dir);
}

TEST(Simulate, HoldingPlanHovers) {
  SimulationSettings s;
  s.plans = {plan::ReferencePlan::hold()};
  s.duration_s = 1.0;
  const SimulationReport r = simulate(s);
  EXPECT_LT(r.final_position_m.norm(), 1e-6);
  const nlohmann::json j = report_json(r);
  EXPECT_EQ(j["plans"][0]["kind"], "hold");
  EXPECT_TRUE(j["waypoints"].empty());
  EXPECT_TRUE(j["worst_settling_s"].is_null());
}

TEST(Simulate, RejectsANonPositiveDuration) {
  EXPECT_THROW((void)simulate(paper_settings({1.0, 0.0, 0.0}, 0.0)), std::invalid_argument);
}

TEST(ReportJson, HasTheDocumentedKeys) {
  const nlohmann::json j = report_json(simulate(paper_settings({1.0, 0.0, 0.0}, 1.0)));
  for (const char* k : {"plans", "simulated_s", "steps", "step_s", "tolerance_m", "waypoints", "all_settled",
                        "worst_settling_s", "rms_error_m", "peak_tilt_rad", "peak_tilt_deg", "saturation_s",
                        "final_position_m", "wall_s", "sim_wall_s", "sim_s_per_wall_s"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["plans"][0]["kind"], "trajectory");
  EXPECT_EQ(j["plans"][0]["origin_m"].size(), 3u);
}

}  // namespace
}  // namespace tgboa::flight
