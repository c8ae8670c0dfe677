// Runs the real `tgboa params --config FILE` on every input of the profile
// fuzzer's corpus: a profile is either accepted (exit 0, the JSON settings,
// nothing on stderr) or rejected with exactly one non-empty line of printable
// ASCII naming the problem and exit 2. The corpus holds the input that once
// printed "tgboa: " and nothing more (a NUL-led key cut the message short).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "support/run_process.hpp"

namespace tgboa::app {
namespace {

using tgboa::testing::run_command;
using tgboa::testing::shell_quote;

const std::string kCli = TGBOA_CLI_PATH;
const std::filesystem::path kCorpus = std::filesystem::path(TGBOA_SOURCE_DIR) / "tests/fuzz/corpus/profile";
constexpr int kExitUsage = 2;

// "" if `err` is one line "tgboa: <non-empty printable text>\n", else what is wrong with it.
std::string one_line_problem(const std::string& err) {
  if (err.empty()) return "nothing on stderr";
  if (err.back() != '\n') return "no newline at the end";
  const std::string line = err.substr(0, err.size() - 1);
  if (line.find('\n') != std::string::npos) return "more than one line";
  for (const char c : line) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) return "unprintable byte " + std::to_string(u);
  }
  const std::string prefix = "tgboa: ";
  if (line.rfind(prefix, 0) != 0) return "does not start with 'tgboa: '";
  if (line.size() == prefix.size()) return "empty message";
  return "";
}

TEST(ParamsCli, NulLedKeyFromTheFuzzerIsNamedOnOneLine) {
  const auto file = kCorpus / "regression-nul-in-key-empty-message.yaml";
  ASSERT_TRUE(std::filesystem::exists(file));
  const auto r = run_command(shell_quote(kCli) + " params --config " + shell_quote(file.string()));
  EXPECT_EQ(r.exit_code, kExitUsage) << r.err;
  EXPECT_EQ(one_line_problem(r.err), "") << r.err;
  EXPECT_NE(r.err.find("\\x00\\x00\\x00c"), std::string::npos) << r.err;  // the key, escaped
  EXPECT_NE(r.err.find("unknown key"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(ParamsCli, EveryCorpusProfileIsAcceptedOrRejectedWithOneLine) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(kCorpus)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 5u);
  int rejected = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    const auto r = run_command(shell_quote(kCli) + " params --config " + shell_quote(f.string()));
    if (r.exit_code == 0) {
      EXPECT_TRUE(r.err.empty()) << r.err;
      EXPECT_EQ(r.out.rfind("{", 0), 0u) << r.out;
    } else {
      ++rejected;
      EXPECT_EQ(r.exit_code, kExitUsage) << r.err;
      EXPECT_EQ(one_line_problem(r.err), "") << r.err;
    }
  }
  EXPECT_GE(rejected, 1);
}

TEST(ParamsCli, PathWithControlCharactersIsEscaped) {
  const auto r = run_command(shell_quote(kCli) + " params --config " + shell_quote("/nonexistent/a\nb\x1b[2J.yaml"));
  EXPECT_EQ(r.exit_code, kExitUsage) << r.err;
  EXPECT_EQ(one_line_problem(r.err), "") << r.err;
  EXPECT_NE(r.err.find("/nonexistent/a\\nb\\x1b[2J.yaml"), std::string::npos) << r.err;
}

TEST(ParamsCli, UnknownCommandIsQuotedPrintably) {
  const auto r = run_command(shell_quote(kCli) + " " + shell_quote("par\x01ms\n"));
  EXPECT_EQ(r.exit_code, kExitUsage) << r.err;
  EXPECT_EQ(one_line_problem(r.err), "") << r.err;
  EXPECT_NE(r.err.find("par\\x01ms\\n"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace tgboa::app
