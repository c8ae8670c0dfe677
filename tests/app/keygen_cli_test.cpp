// `tgboa keygen` as a process: the key files it writes are the ones
// --srtp-key and --mavlink-key read (mode 0600, hex, the suite's length),
// and it never replaces a key by accident.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "support/run_process.hpp"
#include "tgboa/core/key_file.hpp"

namespace tgboa::app {
namespace {

namespace fs = std::filesystem;
using tgboa::testing::run_command;
using tgboa::testing::shell_quote;

const std::string kCli = TGBOA_CLI_PATH;

class KeygenCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tgboa_keygen_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(KeygenCli, WritesKeysOfEachKindAndSuiteWithModeSixHundred) {
  struct Case {
    std::string args;
    std::size_t bytes;
  };
  const Case cases[] = {{"mavlink", 32},
                        {"srtp", 30},
                        {"srtp --cipher aes-256-icm", 46},
                        {"srtp --cipher aes-128-gcm", 28},
                        {"srtp --cipher aes-256-gcm", 44}};
  int i = 0;
  for (const auto& c : cases) {
    const std::string file = (dir_ / ("k" + std::to_string(i++))).string();
    const auto r = run_command(shell_quote(kCli) + " keygen " + c.args + " " + shell_quote(file));
    ASSERT_EQ(r.exit_code, 0) << c.args << ": " << r.err;
    struct stat st {};
    ASSERT_EQ(::stat(file.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, 0600U) << c.args;
    EXPECT_EQ(fs::file_size(file), 2 * c.bytes + 1) << c.args;
    EXPECT_EQ(core::read_key_file(file, c.bytes, "k").size(), c.bytes) << c.args;
  }
}

TEST_F(KeygenCli, RefusesToReplaceAKeyWithOneLineUnlessForced) {
  const std::string file = (dir_ / "mav.key").string();
  ASSERT_EQ(run_command(shell_quote(kCli) + " keygen mavlink " + shell_quote(file)).exit_code, 0);
  const auto first = core::read_key_file(file, 32, "k");
  const auto again = run_command(shell_quote(kCli) + " keygen mavlink " + shell_quote(file));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("refusing to replace"), std::string::npos) << again.err;
  EXPECT_EQ(again.err.find('\n'), again.err.size() - 1) << again.err;
  EXPECT_EQ(core::read_key_file(file, 32, "k"), first);
  ASSERT_EQ(run_command(shell_quote(kCli) + " keygen mavlink --force " + shell_quote(file)).exit_code, 0);
  EXPECT_NE(core::read_key_file(file, 32, "k"), first);
}

TEST_F(KeygenCli, BadKindOrCipherIsAUsageError) {
  const std::string file = (dir_ / "x.key").string();
  EXPECT_EQ(run_command(shell_quote(kCli) + " keygen ssh " + shell_quote(file)).exit_code, 2);
  EXPECT_EQ(run_command(shell_quote(kCli) + " keygen srtp --cipher des " + shell_quote(file)).exit_code, 2);
  EXPECT_FALSE(fs::exists(file));
}

}  // namespace
}  // namespace tgboa::app
