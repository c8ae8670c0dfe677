// Runs the real `tgboa simulate` binary: CSV columns, the JSON summary, the
// plan file of `tgboa analyze --json`, the chain, and bad arguments.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "support/run_process.hpp"

namespace tgboa::app {
namespace {

using tgboa::testing::run_command;
using tgboa::testing::shell_quote;

const std::string kCli = TGBOA_CLI_PATH;

class SimulateCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = tgboa::testing::make_temp_dir("simulate"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path(name)) << text; }
  std::string dir_;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

TEST_F(SimulateCli, CsvHasOneRowPerControlStepWithTheDocumentedColumns) {
  const auto r = run_command(shell_quote(kCli) + " simulate --vector 10,2.4,0.613 --duration 2 --csv " +
                             shell_quote(path("f7.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(path("f7.csv"));
  std::string header;
  ASSERT_TRUE(std::getline(in, header));
  const auto columns = split(header);
  const std::set<std::string> have(columns.begin(), columns.end());
  // The one controller CSV schema (the pipeline's control.csv has the same).
  for (const char* c : {"t", "x", "y", "z", "phi", "theta", "psi", "x_ref", "y_ref", "z_ref", "psi_ref", "u1", "u2", "u3",
                        "u4", "w1", "w2", "w3", "w4", "region", "mode"}) {
    EXPECT_TRUE(have.count(c)) << "missing column " << c;
  }
  EXPECT_EQ(columns.size(), 21u) << header;
  int rows = 0;
  std::string last;
  for (std::string line; std::getline(in, line);) {
    ++rows;
    ASSERT_EQ(split(line).size(), columns.size()) << "row " << rows;
    last = line;
  }
  EXPECT_EQ(rows, 2000);  // 2 s at 1 kHz
  EXPECT_NEAR(std::stod(split(last)[0]), 1.999, 1e-9);
  EXPECT_EQ(split(last).back(), "flying");  // the 25 s plan is still running
  EXPECT_EQ(split(last)[columns.size() - 2], "0");  // a plain vector has no region
}

TEST_F(SimulateCli, JsonSummaryHasTheDocumentedShape) {
  const auto r = run_command(shell_quote(kCli) + " simulate --vector 10,0,0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["command"], "simulate");
  EXPECT_EQ(j["mode"], "steps");
  EXPECT_DOUBLE_EQ(j["simulated_s"].get<double>(), 25.0);
  ASSERT_EQ(j["waypoints"].size(), 5u);
  for (const auto& w : j["waypoints"]) {
    for (const char* k : {"index", "target_m", "start_s", "settling_s", "overshoot_m", "overshoot_percent",
                          "steady_state_error_m", "settled"}) {
      EXPECT_TRUE(w.contains(k)) << k;
    }
    EXPECT_TRUE(w["settled"].get<bool>());
    EXPECT_LE(w["settling_s"].get<double>(), 4.0);
  }
  for (const char* k : {"rms_error_m", "peak_tilt_rad", "peak_tilt_deg", "saturation_s", "wall_s",
                        "sim_s_per_wall_s", "final_position_m", "plans", "settings"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_GT(j["sim_s_per_wall_s"].get<double>(), 1.0);
  EXPECT_NEAR(j["final_position_m"][0].get<double>(), 10.0, 0.05);
  EXPECT_TRUE(j["settings"]["control"].contains("x1"));
}

TEST_F(SimulateCli, FliesThePlanThatAnalyzeJsonPrints) {
  // The shape `tgboa analyze --json` prints (one object per line; the first counts).
  write("plan.jsonl",
        R"({"selected": 12, "trajectory": {"region": 12, "origin_m": [0, 0, 0], "vector_m": [10, -2.4, -1.838],)"
        R"( "waypoints_m": [[2, -0.48, -0.3676], [4, -0.96, -0.7352], [6, -1.44, -1.1028], [8, -1.92, -1.4704],)"
        R"( [10, -2.4, -1.838]], "hold_s": 5}})"
        "\n"
        R"({"selected": null, "trajectory": null})"
        "\n");
  const auto r = run_command(shell_quote(kCli) + " simulate --plan " + shell_quote(path("plan.jsonl")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["plans"][0]["region"], 12);
  EXPECT_EQ(j["waypoints"].size(), 5u);
  EXPECT_NEAR(j["final_position_m"][2].get<double>(), -1.838, 0.05);
}

TEST_F(SimulateCli, NullSelectionHoversInPlace) {
  write("hold.jsonl", R"({"selected": null, "trajectory": null})"
                      "\n");
  const auto r = run_command(shell_quote(kCli) + " simulate --plan " + shell_quote(path("hold.jsonl")) + " --duration 3");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["plans"][0]["kind"], "hold");
  EXPECT_TRUE(j["waypoints"].empty());
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(j["final_position_m"][i].get<double>(), 0.0, 1e-6);
}

TEST_F(SimulateCli, ChainStartsEachVectorWhereThePreviousEnded) {
  const auto r = run_command(shell_quote(kCli) + " simulate --chain 10,2.4,0.613 10,0,0 10,-2.4,-1.838 --mode smooth");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["plans"].size(), 3u);
  EXPECT_EQ(j["mode"], "smooth");
  EXPECT_DOUBLE_EQ(j["plans"][1]["start_s"].get<double>(), 25.0);
  EXPECT_NEAR(j["plans"][1]["origin_m"][0].get<double>(), 10.0, 0.05);
  EXPECT_NEAR(j["plans"][2]["origin_m"][0].get<double>(), 20.0, 0.05);
  EXPECT_NEAR(j["final_position_m"][0].get<double>(), 30.0, 0.05);
  EXPECT_NEAR(j["final_position_m"][2].get<double>(), 0.613 - 1.838, 0.05);
}

TEST_F(SimulateCli, PlotWritesAPng) {
  const auto r = run_command(shell_quote(kCli) + " simulate --vector 10,2.4,0.613 --duration 6 --plot " +
                             shell_quote(path("f7.png")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream png(path("f7.png"), std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST_F(SimulateCli, BadArgumentsExitTwoWithOneLineOnStderr) {
  write("bad.yaml", "control:\n  x1:\n    k0: -1\n");
  write("notjson.jsonl", "this is not json\n");
  const std::vector<std::string> bad = {
      " simulate",                                          // no reference
      " simulate --vector 1,2",                             // two numbers
      " simulate --vector 1,2,x",                           // not a number
      " simulate --vector 1,2,3 --chain 1,2,3",             // two sources
      " simulate --vector 1,2,3 --mode wobbly",             // unknown mode
      " simulate --vector 1,2,3 --duration -1",             // negative time
      " simulate --vector 1,2,3 --config " + shell_quote(path("bad.yaml")),    // out-of-range gain
      " simulate --vector 1,2,3 --config " + shell_quote(path("missing.yaml")),  // unreadable profile
      " simulate --plan " + shell_quote(path("notjson.jsonl")),                // not JSON
      " simulate --plan " + shell_quote(path("missing.jsonl")),                // unreadable plan
  };
  for (const auto& args : bad) {
    const auto r = run_command(shell_quote(kCli) + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\nstderr: " << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << args << ": more than one line: " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace tgboa::app
