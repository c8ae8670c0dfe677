// The plan-file reader on files that are not a usable analysis: one line
// naming the file and what is wrong, never a crash or a silent hold.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/run_process.hpp"
#include "tgboa/report/input_error.hpp"
#include "tgboa/report/plan_file.hpp"

namespace tgboa::report {
namespace {

class PlanFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("plan_file"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  // The message of the InputError reading path throws ("" when none).
  static std::string error_of(const std::string& path) {
    try {
      (void)read_plan_file(path, plan::PlanParams{});
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(PlanFile, MalformedFilesGiveOneLineNamingTheFile) {
  const std::string cases[][2] = {
      {"notjson.jsonl", "{not json\n"},
      {"empty.jsonl", "\n  \n"},
      {"array.jsonl", "[1, 2, 3]\n"},
      {"traj.jsonl", R"({"selected": 3, "trajectory": 5})"},
      {"novec.jsonl", R"({"selected": 3, "trajectory": {"region": 3}})"},
      {"shortvec.jsonl", R"({"selected": 3, "trajectory": {"vector_m": [1, 2]}})"},
      {"strvec.jsonl", R"({"selected": 3, "trajectory": {"vector_m": [1, "2", 3]}})"},
      {"hold.jsonl", R"({"selected": 3, "trajectory": {"vector_m": [1, 2, 3], "hold_s": -1}})"},
      {"wps.jsonl", R"({"selected": 3, "trajectory": {"vector_m": [1, 2, 3], "waypoints_m": []}})"},
  };
  for (const auto& c : cases) {
    const std::string path = write(c[0], c[1]);
    const std::string msg = error_of(path);
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << c[0] << ": " << msg;
    EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 0) << msg;
  }
  EXPECT_NE(error_of(dir_ + "/notjson.jsonl").find("line 1 is not JSON"), std::string::npos);
  EXPECT_NE(error_of(dir_ + "/empty.jsonl").find("no JSON object"), std::string::npos);
  EXPECT_NE(error_of(dir_ + "/novec.jsonl").find("trajectory.vector_m is missing"), std::string::npos);
  EXPECT_NE(error_of(dir_ + "/hold.jsonl").find("hold_s"), std::string::npos);
  EXPECT_EQ(error_of(dir_ + "/missing.jsonl"), dir_ + "/missing.jsonl: cannot open for reading");
}

TEST_F(PlanFile, NoSelectionIsAHold) {
  const auto p = read_plan_file(write("h.jsonl", R"({"selected": null, "trajectory": null})" "\n"), {});
  EXPECT_EQ(p.kind, plan::ReferencePlan::Kind::kHold);
}

TEST_F(PlanFile, MissingWaypointsAndHoldComeFromTheSettings) {
  plan::PlanParams defaults;
  defaults.hold_s = 2.0;
  const std::string path =
      write("v.jsonl", R"({"selected": 12, "trajectory": {"region": 12, "vector_m": [10, -2.4, -1.838]}})");
  const auto p = read_plan_file(path, defaults);
  ASSERT_EQ(p.kind, plan::ReferencePlan::Kind::kTrajectory);
  EXPECT_EQ(p.region, 12);
  EXPECT_DOUBLE_EQ(p.hold_s, 2.0);
  EXPECT_EQ(p.waypoint_count, defaults.waypoint_count);
  const Eigen::Vector3d& last = p.waypoints_m[static_cast<std::size_t>(p.waypoint_count - 1)];
  EXPECT_NEAR((last - Eigen::Vector3d(10, -2.4, -1.838)).norm(), 0.0, 1e-12);
}

TEST_F(PlanFile, WaypointsAreOffsetsFromTheOrigin) {
  const auto p = read_plan_file(
      write("o.jsonl",
            R"({"selected": 2, "trajectory": {"region": 2, "origin_m": [1, 1, 1], "vector_m": [2, 0, 0], )"
            R"("waypoints_m": [[2, 1, 1], [3, 1, 1]], "hold_s": 0.5}})"),
      {});
  ASSERT_EQ(p.waypoint_count, 2);
  EXPECT_EQ(p.waypoints_m[0], Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(p.waypoints_m[1], Eigen::Vector3d(2, 0, 0));
  EXPECT_DOUBLE_EQ(p.hold_s, 0.5);
}

}  // namespace
}  // namespace tgboa::report
