#pragma once
// Runs the Python helper scripts of tools/ (the plots of `tgboa simulate
// --plot` and `tgboa bench`) through /bin/sh. Shared so every command finds
// the interpreter and the scripts the same way. Main thread only (it blocks
// until the script exits).

#include <string>
#include <vector>

namespace tgboa::app {

// Single-quotes a string for /bin/sh.
[[nodiscard]] std::string shell_quote(const std::string& s);

// $TGBOA_PYTHON if set, else /usr/bin/python3 (Debian's, where
// python3-matplotlib lives) if it exists, else python3 from PATH.
[[nodiscard]] std::string python_interpreter();

// The script `name` in the source tree's tools/ directory, or the value of
// the environment variable `override_env` when that is set (tests point it
// at a stub).
[[nodiscard]] std::string tool_script(const std::string& name, const char* override_env);

// Runs `python script args...`; throws std::runtime_error starting with
// `what` ("--plot", "bench") when the script is missing or exits non-zero.
void run_python_tool(const std::string& script, const std::vector<std::string>& args, const std::string& what);

}  // namespace tgboa::app
