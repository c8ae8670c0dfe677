// `tgboa params [--config FILE] [--markdown]`: the effective settings as JSON
// (what a run with that profile would use), or the reference table of every
// key with default, range, unit and description (docs/configuration.md).

#include <iostream>

#include "commands.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/core/param_docs.hpp"

namespace tgboa::app {

void add_params_command(CLI::App& app, CommandRegistry& registry) {
  struct Options {
    std::string config;
    bool markdown = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("params", "Print the effective settings (JSON) or the settings reference");
  sub->add_option("--config", opt->config, "YAML run profile to load and validate");
  sub->add_flag("--markdown", opt->markdown, "Print the reference table of every key (docs/configuration.md)");
  registry.add(sub, [opt] {
    const Profile profile = load_profile(opt->config);
    if (opt->markdown) {
      core::MarkdownParamWriter writer;
      Profile copy = profile;
      copy.visit(writer);
      std::cout << writer.markdown();
    } else {
      std::cout << core::params_to_json(profile).dump(2) << "\n";
    }
    return kExitOk;
  });
}

}  // namespace tgboa::app
