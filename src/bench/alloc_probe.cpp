#include "tgboa/bench/alloc_probe.hpp"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <vector>

namespace tgboa::bench {

namespace {

// Runs argv[0] with argv (no shell) and returns its stdout; exit_status as waitpid reports it.
bool run_and_capture(const std::vector<std::string>& args, std::string& out, int& exit_status) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  int fds[2];
  if (::pipe(fds) != 0) return false;
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::dup2(fds[1], STDOUT_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0) {
      out.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fds[0]);
  while (::waitpid(pid, &exit_status, 0) < 0 && errno == EINTR) {
  }
  return true;
}

}  // namespace

nlohmann::json measure_allocations(const AllocProbeRequest& request, std::string& note) {
  const std::string& exe = request.executable;
  std::error_code ec;
  if (exe.empty() || !std::filesystem::exists(exe, ec)) {
    note = "tgboa_bench_allocs not built (cmake --build ... --target tgboa_bench_allocs)";
    return nullptr;
  }
  std::vector<std::string> args = {exe, request.video, "--warmup", std::to_string(request.warmup_frames)};
  if (!request.config.empty()) {
    args.emplace_back("--config");
    args.push_back(request.config);
  }
  std::string text;
  int status = 0;
  if (!run_and_capture(args, text, status)) {
    note = "cannot start " + exe;
    return nullptr;
  }
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (status != 0 || j.is_discarded()) {
    note = fmt::format("{} failed (status {})", exe, status);
    return nullptr;
  }
  return j;
}

}  // namespace tgboa::bench
