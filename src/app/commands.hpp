#pragma once
// How subcommands plug into main(): each add_*_command() declares its flags on
// the CLI11 app and hands the registry the function to run once parsing
// succeeded. Exit codes: 0 success, 1 runtime failure, 2 bad input (arguments,
// settings, unreadable files).

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace tgboa::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Bad arguments or unreadable inputs found after parsing; main() prints the
// message on one line and exits with kExitUsage.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class CommandRegistry {
 public:
  void add(CLI::App* sub, std::function<int()> run) { entries_.push_back({sub, std::move(run)}); }
  // Runs the subcommand that was given on the command line.
  int run() const {
    for (const auto& e : entries_) {
      if (e.sub->parsed()) return e.run();
    }
    throw UsageError("no subcommand given (try --help)");
  }

 private:
  struct Entry {
    CLI::App* sub;
    std::function<int()> run;
  };
  std::vector<Entry> entries_;
};

void add_analyze_command(CLI::App& app, CommandRegistry& registry);
void add_simulate_command(CLI::App& app, CommandRegistry& registry);
void add_params_command(CLI::App& app, CommandRegistry& registry);
void add_live_command(CLI::App& app, CommandRegistry& registry);
void add_replay_command(CLI::App& app, CommandRegistry& registry);
void add_send_command(CLI::App& app, CommandRegistry& registry);
void add_bench_command(CLI::App& app, CommandRegistry& registry);
void add_demo_command(CLI::App& app, CommandRegistry& registry);
void add_sitl_command(CLI::App& app, CommandRegistry& registry);
void add_keygen_command(CLI::App& app, CommandRegistry& registry);

}  // namespace tgboa::app
