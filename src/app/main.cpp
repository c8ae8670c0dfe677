// tgboa: the command-line entry point. Wiring only: every subcommand lives in
// its own *_command.cpp and registers itself here.

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

#include "commands.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/printable.hpp"

namespace {
// One line on stderr, never empty: messages quote user input (arguments,
// keys, paths), so whatever is not printable is escaped (core::printable).
void print_error(const char* prefix, const char* what) {
  const std::string text = tgboa::core::printable(what != nullptr ? what : "");
  std::fprintf(stderr, "tgboa: %s%s\n", prefix, text.empty() ? "unknown error" : text.c_str());
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tgboa: trajectory generation based on object avoidance, in real time"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tgboa 0.1.0");
  tgboa::app::CommandRegistry registry;
  tgboa::app::add_analyze_command(app, registry);
  tgboa::app::add_simulate_command(app, registry);
  tgboa::app::add_live_command(app, registry);
  tgboa::app::add_replay_command(app, registry);
  tgboa::app::add_send_command(app, registry);
  tgboa::app::add_params_command(app, registry);
  tgboa::app::add_bench_command(app, registry);
  tgboa::app::add_demo_command(app, registry);
  tgboa::app::add_sitl_command(app, registry);
  tgboa::app::add_keygen_command(app, registry);
  // Further subcommands register here.

  // CLI11 reports a mistyped command as "A subcommand is required"; name it.
  const auto subs = app.get_subcommands([](const CLI::App*) { return true; });
  const bool known = argc > 1 && std::any_of(subs.begin(), subs.end(), [&](const CLI::App* s) { return s->get_name() == argv[1]; });
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::string names;
    for (const CLI::App* sub : subs) names += (names.empty() ? "" : ", ") + sub->get_name();
    const std::string word = tgboa::core::printable(argv[1], tgboa::core::kQuoteMaxBytes);
    std::fprintf(stderr, "tgboa: unknown command '%s' (commands: %s)\n", word.c_str(), names.c_str());
    return tgboa::app::kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    print_error("", e.what());
    return tgboa::app::kExitUsage;
  }
  try {
    return registry.run();
  } catch (const tgboa::core::ConfigError& e) {
    print_error("", e.what());
    return tgboa::app::kExitUsage;
  } catch (const tgboa::app::UsageError& e) {
    print_error("", e.what());
    return tgboa::app::kExitUsage;
  } catch (const std::exception& e) {
    print_error("error: ", e.what());
    return tgboa::app::kExitFailure;
  }
}
