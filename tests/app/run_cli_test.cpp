// The pipeline commands as a user runs them: real processes, real sockets
// on 127.0.0.1, real signals.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ingest/ingest_test_support.hpp"
#include "support/run_process.hpp"

namespace tgboa::app {
namespace {

using testing::run_command;
using testing::shell_quote;

const std::string kCli = shell_quote(TGBOA_CLI_PATH);

class RunCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("runcli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string dir_;
};

TEST_F(RunCli, SigintStopsLiveCleanlyWithSummaryAndCompleteJsonl) {
  const int port = ingest::testing::free_udp_port();
  const std::string jsonl = dir_ + "/f.jsonl";
  const std::string summary = dir_ + "/s.json";
  // The sender runs longer than the receiver lives; SIGINT after 2 s.
  const auto r = run_command(
      "timeout 60 sh -c '" + std::string(TGBOA_CLI_PATH) + " send --port " + std::to_string(port) +
      " --duration 6 >/dev/null 2>&1 & snd=$!; " + std::string(TGBOA_CLI_PATH) + " live --rtp " +
      std::to_string(port) + " --bind 127.0.0.1 --quiet --jsonl " + jsonl + " --summary " + summary +
      " & pid=$!; sleep 2.5; kill -INT $pid; wait $pid; rc=$?; kill $snd 2>/dev/null; wait $snd; exit $rc'");
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("latency (us)"), std::string::npos) << r.out;
  std::ifstream in(summary);
  const auto s = nlohmann::json::parse(in);
  // Under TSan the instrumented encoder manages a few frames a second.
  if (!ingest::testing::kUnderTsan) {
    EXPECT_GT(s["frames"]["processed"].get<int>(), 30);
  }
  std::ifstream lines(jsonl);
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    ASSERT_TRUE(nlohmann::json::accept(line)) << line;
    if (!nlohmann::json::parse(line).contains("event")) ++n;  // stale/failsafe event lines are not frames
  }
  EXPECT_EQ(n, s["frames"]["processed"].get<int>());  // every processed frame, no truncated last line
}

void expect_usage_error(const std::string& args, const std::string& fragment) {
  const auto r = run_command(kCli + " " + args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << args << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line expected:\n" << r.err;
}

TEST_F(RunCli, BadArgumentsAreOneLineAndExitTwo) {
  expect_usage_error("live", "--rtp");
  expect_usage_error("live --rtp 70000", "--rtp");
  expect_usage_error("live --rtp 5000 --codec vp9", "codec");
  expect_usage_error("live --rtp 5000 --jsonl /nonexistent/dir/x.jsonl", "does not exist");
  expect_usage_error("replay /nonexistent/flight.mkv", "no such file");
  expect_usage_error("replay --realtime --fast x.mkv", "fast");
  {
    std::ofstream(dir_ + "/notes.txt") << "not a video\n";
    expect_usage_error("replay " + shell_quote(dir_ + "/notes.txt"), "ingest");
  }
  {
    std::ofstream(dir_ + "/bad.yaml") << "pipeline:\n  pool_frames: 1\n";
    expect_usage_error("replay --config " + shell_quote(dir_ + "/bad.yaml") + " x.mkv", "pipeline.pool_frames");
  }
  expect_usage_error("send", "--port");
}

}  // namespace
}  // namespace tgboa::app
