#pragma once
// Runs a command line through /bin/sh for CLI tests and captures its exit
// code, stdout and stderr (through temporary files: no pipes to deadlock on).

#include <string>

namespace tgboa::testing {

struct ProcessResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

[[nodiscard]] ProcessResult run_command(const std::string& command_line);

// Single-quotes a string for /bin/sh.
[[nodiscard]] std::string shell_quote(const std::string& s);

// A fresh empty directory under the build tree's temp area, removed by the caller.
[[nodiscard]] std::string make_temp_dir(const std::string& tag);

}  // namespace tgboa::testing
