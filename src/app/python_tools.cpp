#include "python_tools.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#ifndef TGBOA_TOOLS_DIR
#define TGBOA_TOOLS_DIR "tools"
#endif

namespace tgboa::app {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'') {
      out += "'\\''";
    } else {
      out += ch;
    }
  }
  return out + "'";
}

std::string python_interpreter() {
  if (const char* env = std::getenv("TGBOA_PYTHON"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  if (std::filesystem::exists("/usr/bin/python3", ec)) return "/usr/bin/python3";
  return "python3";
}

std::string tool_script(const std::string& name, const char* override_env) {
  if (override_env != nullptr) {
    if (const char* env = std::getenv(override_env); env != nullptr && *env != '\0') return env;
  }
  return std::string(TGBOA_TOOLS_DIR) + "/" + name;
}

void run_python_tool(const std::string& script, const std::vector<std::string>& args, const std::string& what) {
  if (!std::filesystem::exists(script)) throw std::runtime_error(what + ": plot script not found: " + script);
  std::string cmd = shell_quote(python_interpreter()) + " " + shell_quote(script);
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw std::runtime_error(fmt::format("{}: '{}' failed (status {})", what, cmd, rc));
}

}  // namespace tgboa::app
