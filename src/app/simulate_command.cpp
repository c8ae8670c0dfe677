// `tgboa simulate (--vector X,Y,Z | --plan FILE | --chain V1 V2 ...) [--mode steps|smooth]
//                 [--duration S] [--config FILE] [--csv OUT.csv] [--plot OUT.png]`
// Flies the paper's controller (section 2.4) on the Newton-Euler model along
// a TGBOA reference (section 3) and reports how well it tracked: per-waypoint
// settling, overshoot and steady-state error, RMS error, peak tilt, rotor
// saturation, and the speed of the simulation itself.

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "python_tools.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/control/tracking_metrics.hpp"
#include "tgboa/core/param_docs.hpp"
#include "tgboa/flight/simulation.hpp"
#include "tgboa/plan/reference_plan.hpp"
#include "tgboa/report/input_error.hpp"
#include "tgboa/report/plan_file.hpp"

namespace tgboa::app {

namespace {

constexpr double kMaxDurationS = 1e5;

struct SimulateOptions {
  std::string vector;
  std::string plan_file;
  std::vector<std::string> chain;
  std::string mode;
  double duration_s = std::numeric_limits<double>::quiet_NaN();
  std::string config;
  std::string csv;
  std::string plot;
};

// "X,Y,Z" -> vector; UsageError naming the flag otherwise.
Eigen::Vector3d parse_vector(const std::string& text, const std::string& flag) {
  Eigen::Vector3d v;
  std::istringstream in(text);
  std::string item;
  int n = 0;
  while (std::getline(in, item, ',')) {
    if (n >= 3) break;
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && item[used] == ' ') ++used;
    if (used == 0 || used != item.size() || !std::isfinite(value) || std::abs(value) > 1e6) {
      throw UsageError(fmt::format("{}: '{}' is not a vector X,Y,Z of finite numbers in metres", flag, text));
    }
    v[n++] = value;
  }
  if (n != 3 || std::getline(in, item)) {
    throw UsageError(fmt::format("{}: '{}' is not a vector X,Y,Z (three comma-separated numbers)", flag, text));
  }
  return v;
}

// --plan FILE: the first analysis of a `tgboa analyze --json` file (report/plan_file.hpp).
plan::ReferencePlan plan_from_flag(const std::string& path, const plan::PlanParams& defaults) {
  try {
    return report::read_plan_file(path, defaults);
  } catch (const report::InputError& e) {
    throw UsageError(std::string("--plan: ") + e.what());
  }
}

void run_plot(const std::string& csv_path, const std::string& png_path, const std::string& title) {
  run_python_tool(tool_script("plot_flight.py", "TGBOA_PLOT_SCRIPT"), {csv_path, png_path, "--title", title}, "--plot");
}

int run_simulate(const SimulateOptions& opt) {
  Profile profile = load_profile(opt.config);

  const int sources = (!opt.vector.empty() ? 1 : 0) + (!opt.plan_file.empty() ? 1 : 0) + (!opt.chain.empty() ? 1 : 0);
  if (sources != 1) throw UsageError("simulate: give exactly one of --vector, --plan or --chain");
  if (!opt.mode.empty()) {
    bool known = false;
    for (const auto& c : plan::kReferenceModeChoices) {
      if (opt.mode == c.name) {
        profile.reference.mode = c.value;
        known = true;
      }
    }
    if (!known) throw UsageError("--mode: '" + opt.mode + "' is not one of: steps, smooth, cruise");
  }

  std::vector<plan::ReferencePlan> plans;
  std::string title;
  if (!opt.vector.empty()) {
    const Eigen::Vector3d v = parse_vector(opt.vector, "--vector");
    plans.push_back(plan::ReferencePlan::from_vector(v, profile.plan.waypoint_count, profile.plan.hold_s));
    title = fmt::format("f = P_c + t ({:g}, {:g}, {:g})", v.x(), v.y(), v.z());
  } else if (!opt.plan_file.empty()) {
    plans.push_back(plan_from_flag(opt.plan_file, profile.plan));
    const auto& p = plans.back();
    title = p.kind == plan::ReferencePlan::Kind::kHold
                ? std::string("hold (no free region)")
                : fmt::format("R{}: ({:g}, {:g}, {:g})", p.region, p.vector_m.x(), p.vector_m.y(), p.vector_m.z());
  } else {
    for (const auto& text : opt.chain) {
      const Eigen::Vector3d v = parse_vector(text, "--chain");
      plans.push_back(plan::ReferencePlan::from_vector(v, profile.plan.waypoint_count, profile.plan.hold_s));
      title += (title.empty() ? "chain " : " -> ") + fmt::format("({:g}, {:g}, {:g})", v.x(), v.y(), v.z());
    }
  }

  double plans_s = 0.0;
  for (const auto& p : plans) plans_s += p.duration_s();
  const double duration_s =
      std::isnan(opt.duration_s) ? (plans_s > 0.0 ? plans_s : profile.plan.waypoint_count * profile.plan.hold_s)
                                 : opt.duration_s;
  if (!(duration_s > 0.0) || duration_s > kMaxDurationS) {
    throw UsageError(fmt::format("--duration: {} is out of range (0, {}] s", duration_s, kMaxDurationS));
  }
  if (!opt.plot.empty() && opt.plot == opt.csv) throw UsageError("--plot and --csv must be different files");

  const dynamics::SimulationParams& sim = profile.simulation;
  dynamics::VehicleParams simulated = profile.vehicle;
  simulated.mass_kg *= sim.model_mass_scale;
  try {
    simulated.validate();
  } catch (const core::ConfigError& e) {
    throw core::ConfigError("simulation.model_mass_scale", std::string("the scaled vehicle is invalid: ") + e.what());
  }

  // The CSV goes to --csv, or to a temporary file when only --plot wants it.
  std::string csv_path = opt.csv;
  std::filesystem::path temp_csv;
  if (csv_path.empty() && !opt.plot.empty()) {
    temp_csv = std::filesystem::temp_directory_path() /
               fmt::format("tgboa-simulate-{}-{}.csv", static_cast<long long>(::getpid()),
                           std::chrono::steady_clock::now().time_since_epoch().count());
    csv_path = temp_csv.string();
  }
  // An unwritable --csv is a usage error, found before flying.
  if (!opt.csv.empty() && !std::ofstream(opt.csv, std::ios::binary)) {
    throw UsageError("--csv: " + opt.csv + ": cannot open for writing");
  }

  flight::SimulationSettings settings;
  settings.vehicle = profile.vehicle;
  settings.simulation = sim;
  settings.control = profile.control;
  settings.reference = profile.reference;
  settings.plans = std::move(plans);
  settings.duration_s = duration_s;
  settings.csv_path = csv_path;
  const flight::SimulationReport report = flight::simulate(settings);
  const control::TrackingMetrics& metrics = report.metrics;

  if (report.diverged) {
    if (!temp_csv.empty()) std::filesystem::remove(temp_csv);
    throw std::runtime_error(
        fmt::format("simulation diverged: the state became non-finite at t = {:.3f} s (check the gains and limits)",
                    report.end_s));
  }
  if (metrics.saturation_s() > 0.0) {
    std::fprintf(stderr,
                 "tgboa simulate: warning: the controller asked for more than the motors give (rotor speeds outside "
                 "[%g, %g] rad/s) for %.3f s, first at t = %.3f s\n",
                 simulated.rotor_speed_min_rad_s, simulated.rotor_speed_max_rad_s, metrics.saturation_s(),
                 metrics.first_saturation_s());
  }

  if (!opt.plot.empty()) run_plot(csv_path, opt.plot, title);
  if (!temp_csv.empty()) std::filesystem::remove(temp_csv);

  nlohmann::json j = flight::report_json(report);
  j["command"] = "simulate";
  for (const auto& c : plan::kReferenceModeChoices) {
    if (c.value == profile.reference.mode) j["mode"] = std::string(c.name);
  }
  j["csv"] = opt.csv.empty() ? nlohmann::json(nullptr) : nlohmann::json(opt.csv);
  j["plot"] = opt.plot.empty() ? nlohmann::json(nullptr) : nlohmann::json(opt.plot);
  j["settings"] = {{"plan", core::params_to_json(profile.plan)},
                   {"reference", core::params_to_json(profile.reference)},
                   {"vehicle", core::params_to_json(profile.vehicle)},
                   {"control", core::params_to_json(profile.control)},
                   {"simulation", core::params_to_json(profile.simulation)}};
  std::cout << j.dump() << "\n";
  std::cout.flush();
  return std::cout ? kExitOk : kExitFailure;
}

}  // namespace

void add_simulate_command(CLI::App& app, CommandRegistry& registry) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand(
      "simulate", "Fly the PI-like backstepping controller on the quadrotor model along a TGBOA reference");
  sub->add_option("--vector", opt->vector, "Trajectory vector v = X,Y,Z in metres (body FLU), flown from P_c");
  sub->add_option("--plan", opt->plan_file,
                  "A `tgboa analyze --json` output file; the first line's plan is flown (hold when none was selected)");
  sub->add_option("--chain", opt->chain,
                  "Several vectors flown one after the other, each from where the previous ended (Figure 12)");
  sub->add_option("--mode", opt->mode, "steps (the paper's held points), smooth (minimum-jerk) or cruise (constant speed); default: profile");
  sub->add_option("--duration", opt->duration_s, "Simulated seconds (default: the plans' total, 25 s per vector)");
  sub->add_option("--config", opt->config, "YAML run profile (default: built-in, = pipelines/paper.yaml)");
  sub->add_option("--csv", opt->csv, "Write one row per control step to this CSV file");
  sub->add_option("--plot", opt->plot, "Draw a Figure-7-like picture to this PNG (tools/plot_flight.py)");
  registry.add(sub, [opt] { return run_simulate(*opt); });
}

}  // namespace tgboa::app
