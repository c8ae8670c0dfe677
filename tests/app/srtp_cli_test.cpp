// SRTP as a user runs it: `tgboa live --srtp-key` against `tgboa send
// --srtp-key` and against pipelines/send-loopback.sh with SRTP_KEY, real
// processes on 127.0.0.1; and the key files both refuse, each with one line
// and exit 2 before anything streams.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ingest/ingest_test_support.hpp"
#include "support/run_process.hpp"
#include "tgboa/core/key_file.hpp"

namespace tgboa::app {
namespace {

using testing::run_command;
using testing::shell_quote;

const std::string kCli = shell_quote(TGBOA_CLI_PATH);
const std::string kLoopback = shell_quote(std::string(TGBOA_SOURCE_DIR) + "/pipelines/send-loopback.sh");

class SrtpCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::make_temp_dir("srtpcli");
    key_ = dir_ + "/video.key";
    core::write_key_file(key_, 30, false, "test");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // `tgboa live <live_args>` for 3 s beside `sender` (a shell command taking
  // PORT from the environment); returns the summary.
  nlohmann::json live_beside(const std::string& sender, const std::string& live_args) {
    const int port = ingest::testing::free_udp_port();
    const std::string summary = dir_ + "/s.json";
    std::filesystem::remove(summary);
    const auto r = run_command("timeout 60 sh -c 'PORT=" + std::to_string(port) + "; " + sender +
                               " >/dev/null 2>&1 & snd=$!; " + std::string(TGBOA_CLI_PATH) + " live --rtp " +
                               std::to_string(port) + " --bind 127.0.0.1 --quiet --duration 3 " +
                               live_args + " --summary " + summary +
                               "; rc=$?; kill $snd 2>/dev/null; wait $snd; exit $rc'");
    EXPECT_EQ(r.exit_code, 0) << r.err << r.out;
    std::printf("%s", r.out.c_str());
    std::ifstream in(summary);
    if (!in.good()) return {};
    return nlohmann::json::parse(in);
  }

  std::string dir_;
  std::string key_;
};

// Of the about 270 frames of the 3 s run: most, and half that under ASan
// (its receiver drops frames for want of a slot on two shared cores).
constexpr int kDecidedAtLeast = ingest::testing::kUnderAsan ? 60 : 150;

void expect_one_line_usage_error(const std::string& command, const std::string& fragment) {
  const auto r = run_command(command);
  EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << command << "\n" << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line expected:\n" << r.err;
}

TEST_F(SrtpCli, TgboaSendWithTheKeyIsDecidedByLive) {
  const auto s = live_beside(std::string(TGBOA_CLI_PATH) + " send --port $PORT --duration 4 --srtp-key " + key_,
                             "--srtp-key " + key_);
  ASSERT_TRUE(s.contains("frames")) << s.dump();
  const auto& srtp = s["frames"]["srtp"];
  EXPECT_GT(srtp["packets"].get<int>(), 100) << srtp.dump();
  EXPECT_EQ(srtp["auth_failures"].get<int>(), 0) << srtp.dump();
  if (!ingest::testing::kUnderTsan) {
    EXPECT_GT(s["frames"]["processed"].get<int>(), kDecidedAtLeast);
  }
}

TEST_F(SrtpCli, TheLoopbackScriptWithSrtpKeyIsDecidedByLive) {
  const auto s =
      live_beside("SRTP_KEY=" + key_ + " " + kLoopback + " --port $PORT --num-buffers 400", "--srtp-key " + key_);
  ASSERT_TRUE(s.contains("frames")) << s.dump();
  const auto& srtp = s["frames"]["srtp"];
  EXPECT_GT(srtp["packets"].get<int>(), 100) << srtp.dump();
  EXPECT_EQ(srtp["auth_failures"].get<int>(), 0) << srtp.dump();
  if (!ingest::testing::kUnderTsan) {
    EXPECT_GT(s["frames"]["processed"].get<int>(), kDecidedAtLeast);
  }
}

TEST_F(SrtpCli, TheLoopbackScriptWithoutTheKeyIsNotDecided) {
  const auto s = live_beside(kLoopback + " --port $PORT --num-buffers 400", "--srtp-key " + key_);
  ASSERT_TRUE(s.contains("frames")) << s.dump();
  EXPECT_EQ(s["frames"]["processed"].get<int>(), 0);
  const auto& srtp = s["frames"]["srtp"];
  EXPECT_GT(srtp["auth_failures"].get<int>(), 100) << srtp.dump();
  EXPECT_EQ(srtp["auth_failures"].get<int>(), srtp["packets"].get<int>()) << srtp.dump();
}

TEST_F(SrtpCli, PlainRunsHaveNoSrtpInTheSummary) {
  const auto s = live_beside(std::string(TGBOA_CLI_PATH) + " send --port $PORT --duration 4", "");
  ASSERT_TRUE(s.contains("frames")) << s.dump();
  EXPECT_FALSE(s["frames"].contains("srtp")) << s["frames"].dump();
}

TEST_F(SrtpCli, BadKeyFilesAreOneLineUsageErrors) {
  const std::string live = kCli + " live --rtp " + std::to_string(ingest::testing::free_udp_port()) +
                           " --bind 127.0.0.1 --duration 1 --srtp-key ";
  const std::string open_key = dir_ + "/open.key";
  std::filesystem::copy_file(key_, open_key);
  ::chmod(open_key.c_str(), 0640);
  expect_one_line_usage_error(live + open_key, "ingest.srtp_key_file");
  const std::string world_key = dir_ + "/world.key";
  std::filesystem::copy_file(key_, world_key);
  ::chmod(world_key.c_str(), 0604);
  expect_one_line_usage_error(live + world_key, "ingest.srtp_key_file");
  const std::string short_key = dir_ + "/short.key";
  core::write_key_file(short_key, 16, false, "test");  // an AES-128 key without its salt
  expect_one_line_usage_error(live + short_key, "ingest.srtp_key_file");
  expect_one_line_usage_error(live + dir_ + "/missing.key", "ingest.srtp_key_file");
  // The same refusals from the sender script, before gst-launch starts.
  expect_one_line_usage_error("SRTP_KEY=" + open_key + " " + kLoopback + " --port 9 --num-buffers 1", "mode 640");
  expect_one_line_usage_error("SRTP_KEY=" + short_key + " " + kLoopback + " --port 9 --num-buffers 1", "hex digits");
  expect_one_line_usage_error("SRTP_KEY=" + dir_ + "/missing.key " + kLoopback + " --port 9 --num-buffers 1",
                              "no such file");
}

}  // namespace
}  // namespace tgboa::app
