// `tgboa demo --sweep` and `tgboa demo-merge` as processes, on tiny worlds:
// one sweep of two profiles x two cells flown whole, then as two shards
// (separate processes: the lock-step flights must be deterministic) whose
// merge must equal the whole sweep.json byte for byte, with its heat maps;
// and the bad specs, each a one-line error with exit code 2 before anything
// flies.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/run_process.hpp"

namespace {

using tgboa::testing::run_command;
using tgboa::testing::shell_quote;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class DemoSweep : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tgboa::testing::make_temp_dir("demo_sweep");
    // Short worlds: a flight is a few hundred frames.
    std::ofstream(dir_ + "/near.yaml") << "world:\n  distance_m: 8\n";
    std::ofstream(dir_ + "/wide.yaml") << "world:\n  distance_m: 8\nvision:\n  safety_margin_px: 8\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // The tgboa command line of the sweep, with more arguments.
  std::string sweep(const std::string& more) const {
    return std::string(TGBOA_CLI_PATH) + " demo --profile " + shell_quote(dir_ + "/near.yaml") + " --profile " +
           shell_quote(dir_ + "/wide.yaml") + " --sweep world.density_per_100m2=0,6 --seed 3 --quiet " + more;
  }

  std::string dir_;
};

TEST_F(DemoSweep, MergedShardsEqualTheWholeSweepByteForByte) {
  const auto whole = run_command(sweep("--out " + shell_quote(dir_ + "/whole")));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find("profile near"), std::string::npos) << whole.out;
  EXPECT_NE(whole.out.find("profile wide (the demo profile with vision.safety_margin_px=8, world.distance_m=8.0)"),
            std::string::npos)
      << whole.out;
  for (int i = 0; i < 2; ++i) {
    const auto shard = run_command(sweep("--out " + shell_quote(dir_ + "/shards") + " --shard " + std::to_string(i) + "/2"));
    ASSERT_EQ(shard.exit_code, 0) << shard.err;
  }
  const std::string merge_cmd = std::string(TGBOA_CLI_PATH) + " demo-merge --out " + shell_quote(dir_ + "/merged") +
                                " " + shell_quote(dir_ + "/shards/sweep-shard-1-of-2.json") + " " +
                                shell_quote(dir_ + "/shards/sweep-shard-0-of-2.json");
  const auto merged = run_command(merge_cmd);
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(merged.out, whole.out.substr(0, whole.out.rfind("outputs in ")) +
                            merged.out.substr(merged.out.rfind("outputs in ")));  // the same table
  const std::string a = slurp(dir_ + "/whole/sweep.json");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == slurp(dir_ + "/merged/sweep.json")) << "the merged sweep.json differs from the whole sweep's";

  const nlohmann::json j = nlohmann::json::parse(a);
  EXPECT_EQ(j["format"], "tgboa-demo-sweep");
  const nlohmann::json& spec = j["spec"];
  EXPECT_EQ(spec["axes"][0]["key"], "world.density_per_100m2");
  EXPECT_EQ(spec["axes"][0]["values"], (nlohmann::json{"0", "6"}));
  ASSERT_EQ(spec["profiles"].size(), 2u);
  EXPECT_EQ(spec["profiles"][0]["name"], "near");
  EXPECT_EQ(spec["profiles"][1]["changed"]["vision.safety_margin_px"], 8);
  EXPECT_EQ(spec["profiles"][1]["changed"]["world.distance_m"], 8.0);
  EXPECT_EQ(spec["seeds"], (nlohmann::json{3, 3}));
  ASSERT_EQ(j["results"].size(), 2u);
  ASSERT_EQ(j["results"][1]["cells"].size(), 2u);
  EXPECT_EQ(j["results"][1]["cells"][1]["values"], (nlohmann::json{"6"}));
  ASSERT_EQ(j["flights"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const nlohmann::json& f = j["flights"][i];
    EXPECT_EQ(f["index"], i);
    EXPECT_EQ(f["seed"], 3);
    EXPECT_EQ(f["profile"], i < 2 ? "near" : "wide");
    EXPECT_TRUE(f.contains("cause"));
    EXPECT_TRUE(f["flight"].contains("collided_obstacle"));
    EXPECT_TRUE(f["baseline"].contains("success"));
    EXPECT_GT(f["regions"]["frames"].get<int>(), 100);
  }
  // The same world in every cell's flights of one seed; more obstacles in the denser cell.
  EXPECT_EQ(j["flights"][0]["obstacles"], 0);
  EXPECT_GT(j["flights"][1]["obstacles"].get<int>(), 0);
  EXPECT_EQ(j["flights"][1]["world"], j["flights"][3]["world"]);
  EXPECT_EQ(a.find("latency"), std::string::npos);  // nothing of the wall clock
  for (const char* d : {"/whole", "/merged"}) {
    for (const char* p : {"/heatmap-near.png", "/heatmap-wide.png"}) {
      const cv::Mat img = cv::imread(dir_ + d + p);
      EXPECT_FALSE(img.empty()) << d << p;
    }
  }
  const std::string shard0 = slurp(dir_ + "/shards/sweep-shard-0-of-2.json");
  EXPECT_NE(shard0.find("\"index\": 2"), std::string::npos);
  EXPECT_EQ(shard0.find("\"index\": 1,"), std::string::npos);
}

TEST_F(DemoSweep, MergeRefusesAnIncompleteOrDuplicatedSetOfShards) {
  // Shard 4 of 5 of the sweep's 4 flights holds none: a shard file without a flight.
  const auto shard = run_command(sweep("--out " + shell_quote(dir_ + "/shards") + " --shard 4/5"));
  ASSERT_EQ(shard.exit_code, 0) << shard.err;
  EXPECT_NE(shard.out.find("shard 4/5: 0 of the sweep's 4 flights"), std::string::npos) << shard.out;
  const std::string s4 = shell_quote(dir_ + "/shards/sweep-shard-4-of-5.json");
  const std::string merge = std::string(TGBOA_CLI_PATH) + " demo-merge --out " + shell_quote(dir_ + "/m") + " ";
  for (const auto& [args, fragment] : {std::pair{s4, "incomplete sweep: missing shards 0, 1, 2, 3 of 5 (given 4)"},
                                       std::pair{s4 + " " + s4, "are both shard 4/5"},
                                       std::pair{shell_quote(dir_ + "/near.yaml"), "not JSON"}}) {
    const auto r = run_command(merge + args);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/m/sweep.json"));
}

// The grammar's every bad form is tested on demo::parse_sweep_axis and
// parse_shard (sweep_test.cpp); here, one of each through the command, and
// what only the command knows: the profile's keys, ranges and consistency.
TEST(DemoSweepCli, BadSpecsAreOneLineErrorsExitTwoBeforeAnythingFlies) {
  const std::string cli = std::string(TGBOA_CLI_PATH) + " demo --quiet ";
  struct Case {
    const char* args;
    const char* fragment;
  };
  for (const Case& c : {Case{"--sweep foo", "--sweep 'foo': expected KEY=V1,V2"},
                        Case{"--sweep render.nonexistent=1", "render.nonexistent: unknown key"},
                        Case{"--sweep render.object_level=100,300", "render.object_level: 300 is out of range"},
                        Case{"--sweep world.density_per_100m2=2,2.0", "2 and 2.0 are the same setting"},
                        Case{"--sweep world.box_min_size_m=0.5,3", "world.box_min_size_m=3 of profile demo"},
                        Case{"--sweep render.object_level=100 --shard 2/2 --out /tmp", "I must be below N"},
                        Case{"--sweep render.object_level=100 --shard 0/2", "--shard: needs --out DIR"},
                        Case{"--sweep render.object_level=100 --transport rtp", "the direct transport only"}}) {
    const auto r = run_command(cli + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args << ": " << r.out;
  }
}

}  // namespace
