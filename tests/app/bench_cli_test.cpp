// `tgboa bench` as a user runs it: the quick mode end to end (recording,
// three pipeline runs, the stock path, the allocation probe, the plot) must
// exit 0 and leave bench.json with the documented keys and the PNG. Its
// figures are not asserted: the machines are shared and noisy. Bounded by
// `timeout` so a hang fails instead of blocking CI.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/run_process.hpp"

namespace tgboa::app {
namespace {

using testing::run_command;
using testing::shell_quote;

const std::string kCli = shell_quote(TGBOA_CLI_PATH);

class BenchCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("benchcli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(BenchCli, QuickRunWritesBenchJsonAndPlot) {
  const std::string out = dir_ + "/out";  // created by the command
  const auto r = run_command("timeout 300 " + kCli + " bench --quick --out " + shell_quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("p99.9"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("26-30 ms"), std::string::npos) << r.out;

  std::ifstream in(out + "/bench.json");
  ASSERT_TRUE(in.good());
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"version", "quick", "scene", "machine", "paper_budget_ms", "paths", "ratios", "targets",
                          "control_step_us", "allocations", "sanity", "files"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["quick"].get<bool>());
  EXPECT_EQ(j["scene"]["width_px"], 640);
  EXPECT_EQ(j["scene"]["height_px"], 480);
  EXPECT_EQ(j["scene"]["fps"], 90);
  for (const char* path : {"ours_fast_replay", "ours_paced_replay", "ours_live_rtp", "stock"}) {
    ASSERT_TRUE(j["paths"].contains(path)) << path;
    const auto& p = j["paths"][path];
    for (const char* key : {"frames", "frames_per_s", "cpu_ms_per_frame", "drops", "allocs_per_frame", "latency_us"}) {
      EXPECT_TRUE(p.contains(key)) << path << "." << key;
    }
    ASSERT_TRUE(p["latency_us"].contains("total")) << path;
    for (const char* q : {"p50", "p99", "p999", "max"}) EXPECT_TRUE(p["latency_us"]["total"].contains(q)) << q;
    EXPECT_GT(p["frames"].get<int>(), 0) << path;
  }
  for (const char* stage : {"decode", "cvtcolor", "threshold", "cc", "count", "vision", "total"}) {
    EXPECT_TRUE(j["paths"]["stock"]["latency_us"].contains(stage)) << stage;
  }
  for (const char* stage : {"ingest", "binarize", "label", "correlate", "plan", "vision", "total"}) {
    EXPECT_TRUE(j["paths"]["ours_paced_replay"]["latency_us"].contains(stage)) << stage;
  }
  // Every frame of the lock-step replay was compared with the stock path, and agreed.
  EXPECT_EQ(j["sanity"]["free_set_frames_compared_fast_replay"], j["paths"]["stock"]["frames"]);
  EXPECT_EQ(j["sanity"]["free_set_mismatches_fast_replay"], 0);
  EXPECT_EQ(j["sanity"]["stock_vs_our_kernels_mismatches"], 0);

  std::ifstream png(out + "/bench.png", std::ios::binary);
  ASSERT_TRUE(png.good());
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(std::filesystem::file_size(out + "/bench.png"), 10000u);
}

TEST_F(BenchCli, BadArgumentsAreOneLineAndExitTwo) {
  for (const std::string args : {"bench --duration 0", "bench --port 70000", "bench --bogus"}) {
    const auto r = run_command(kCli + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
  const auto r = run_command(kCli + " bench --quick --out /proc/forbidden/x");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

// The counting allocator (tgboa_alloc_counter) is linked into the probe
// that `tgboa bench` runs, never into tgboa itself.
TEST(BenchCliBinaries, OnlyTheProbeCarriesTheCountingAllocator) {
  if (run_command("command -v nm").exit_code != 0) GTEST_SKIP() << "nm (binutils) is not installed";
  const std::string cli = TGBOA_CLI_PATH;
  const std::string probe = std::filesystem::path(cli).parent_path() / "tgboa_bench_allocs";
  const auto count = [](const std::string& exe) {
    // In a group: run_command's redirections (stdin /dev/null) must not reach grep.
    return run_command("{ nm -C " + shell_quote(exe) + " | grep -c 'tgboa::bench::allocation_count'; }");
  };
  const auto in_cli = count(cli);
  EXPECT_EQ(in_cli.out, "0\n") << "tgboa links the counting operator new" << in_cli.err;
  const auto in_probe = count(probe);
  EXPECT_NE(in_probe.out, "0\n") << probe << " lacks the counting allocator (or is stripped)" << in_probe.err;
}

}  // namespace
}  // namespace tgboa::app
