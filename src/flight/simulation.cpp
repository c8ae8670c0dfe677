#include "tgboa/flight/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/flight/control_csv.hpp"
#include "tgboa/flight/fly.hpp"

namespace tgboa::flight {

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json number_or_null(double value) {
  if (std::isfinite(value)) return value;
  return nullptr;
}

std::array<double, 3> arr(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

nlohmann::json plan_json(const plan::ReferencePlan& p, double start_s) {
  nlohmann::json j;
  j["kind"] = p.kind == plan::ReferencePlan::Kind::kHold ? "hold" : "trajectory";
  j["start_s"] = start_s;
  if (p.kind == plan::ReferencePlan::Kind::kTrajectory) {
    j["region"] = p.region;
    j["vector_m"] = vec_json(p.vector_m);
    j["waypoint_count"] = p.waypoint_count;
    j["hold_s"] = p.hold_s;
  }
  return j;
}

SimulationReport simulate(const SimulationSettings& settings) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  const dynamics::SimulationParams& sim = settings.simulation;
  if (!(settings.duration_s > 0.0)) throw std::invalid_argument("simulate: the duration must be positive");

  std::optional<ControlCsvFile> csv;
  if (!settings.csv_path.empty()) csv.emplace(settings.csv_path);

  // The same reference -> controller -> model loop the pipeline's control
  // thread flies, stepped here as fast as it goes.
  ClosedLoop loop(settings.vehicle, sim, settings.control, settings.reference);
  SimulationReport report;
  report.metrics = control::TrackingMetrics(sim.settle_tolerance_m);
  report.step_s = sim.step_s;
  report.steps = steps_for(settings.duration_s, sim.step_s);
  report.plans.reserve(settings.plans.size());

  const plan::ReferencePlan* current = nullptr;
  auto last_end = Clock::now();
  const Flown flown = fly_plans(loop, settings.plans, report.steps, [&](const Step& s) {
    const auto now = Clock::now();
    report.sim_wall_s += std::chrono::duration<double>(now - last_end).count();
    const ClosedLoop::StepResult& r = *s.result;
    if (s.plan_started >= 0) {
      current = &settings.plans[static_cast<std::size_t>(s.plan_started)];
      report.plans.push_back({*current, s.t_s, s.before->position_m()});
    }
    if (csv) {
      ControlCsvRow row;
      row.t_s = s.t_s;
      row.p_m = arr(s.before->position_m());
      row.euler_rad = arr(s.before->euler_rad());
      row.p_ref_m = arr(r.reference.position_m);
      row.psi_ref_rad = r.reference.yaw_rad;
      row.u = {r.control.u[0], r.control.u[1], r.control.u[2], r.control.u[3]};
      const Eigen::Vector4d& w = s.loop->model().rotor_speeds_rad_s();
      row.w_rad_s = {w[0], w[1], w[2], w[3]};
      const bool flying = current != nullptr && current->kind == plan::ReferencePlan::Kind::kTrajectory &&
                          s.t_s < s.loop->reference_end_s();
      row.region = current != nullptr ? current->region : 0;
      row.mode = flying ? "flying" : "holding";
      csv->row(row);
    }
    if (s.finite()) {
      // t_s + step_s, not loop time: the same double the figures were always computed from.
      report.metrics.update(s.t_s + sim.step_s, sim.step_s, s.loop->state().position_m(), s.loop->state().euler_rad(),
                            r.reference, r.status.saturated);
    }
    last_end = Clock::now();
  });
  report.diverged = flown.end == FlyEnd::kDiverged;
  report.end_s = report.diverged ? flown.diverged_at_s : static_cast<double>(report.steps) * sim.step_s;
  report.metrics.finish(report.end_s);
  report.final_position_m = loop.state().position_m();
  if (csv) csv->close();
  report.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  return report;
}

nlohmann::json report_json(const SimulationReport& report) {
  const control::TrackingMetrics& metrics = report.metrics;
  nlohmann::json plans = nlohmann::json::array();
  for (const auto& p : report.plans) {
    plans.push_back(plan_json(p.plan, p.start_s));
    plans.back()["origin_m"] = vec_json(p.origin_m);
  }
  nlohmann::json waypoints = nlohmann::json::array();
  double worst_settling_s = 0.0;
  bool all_settled = true;
  for (int i = 0; i < metrics.waypoint_count(); ++i) {
    const auto& w = metrics.waypoint(i);
    if (w.index < 0) continue;  // hovering with no plan
    const bool settled = !std::isnan(w.settling_s);
    all_settled = all_settled && settled;
    if (settled) worst_settling_s = std::max(worst_settling_s, w.settling_s);
    waypoints.push_back({{"index", w.index},
                         {"target_m", vec_json(w.target_m)},
                         {"start_s", w.start_s},
                         {"end_s", w.end_s},
                         {"settled", settled},
                         {"settling_s", number_or_null(w.settling_s)},
                         {"overshoot_m", w.overshoot_m},
                         {"overshoot_percent", w.step_m > 0.0 ? 100.0 * w.overshoot_m / w.step_m : 0.0},
                         {"steady_state_error_m", w.steady_state_error_m}});
  }
  nlohmann::json j;
  j["plans"] = plans;
  j["simulated_s"] = report.end_s;
  j["steps"] = report.steps;
  j["step_s"] = report.step_s;
  j["tolerance_m"] = metrics.tolerance_m();
  j["all_settled"] = all_settled;
  j["worst_settling_s"] = waypoints.empty() ? nlohmann::json(nullptr) : nlohmann::json(worst_settling_s);
  j["waypoints"] = std::move(waypoints);
  j["rms_error_m"] = metrics.rms_error_m();
  j["peak_tilt_rad"] = metrics.peak_tilt_rad();
  j["peak_tilt_deg"] = metrics.peak_tilt_rad() * kRadToDeg;
  j["saturation_s"] = metrics.saturation_s();
  j["final_position_m"] = vec_json(report.final_position_m);
  j["wall_s"] = report.wall_s;
  j["sim_wall_s"] = report.sim_wall_s;
  j["sim_s_per_wall_s"] =
      report.sim_wall_s > 0.0 ? nlohmann::json(report.end_s / report.sim_wall_s) : nlohmann::json(nullptr);
  return j;
}

}  // namespace tgboa::flight
