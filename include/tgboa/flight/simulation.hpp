#pragma once
// `tgboa simulate` as a library call: fly the paper's controller on the
// Newton-Euler model along one or more TGBOA references (a chain flies each
// from where the previous ended), measure how well it tracked
// (control::TrackingMetrics) and optionally write the controller CSV
// (flight/control_csv.hpp) at every control step.
//
//   flight::SimulationReport r = flight::simulate(settings);
//   nlohmann::json j = flight::report_json(r);
//
// Single-threaded, on the caller's thread; steps as fast as it goes.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/control/tracking_metrics.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/plan/reference_params.hpp"
#include "tgboa/plan/reference_plan.hpp"

namespace tgboa::flight {

struct SimulationSettings {
  dynamics::VehicleParams vehicle;        // what the controller believes (the model: scaled by simulation)
  dynamics::SimulationParams simulation;  // step, disturbances, tolerance
  control::ControllerParams control;
  plan::ReferenceParams reference;
  std::vector<plan::ReferencePlan> plans;  // flown one after the other
  double duration_s = 0.0;                 // simulated time (> 0)
  std::string csv_path;                    // controller CSV, every step; empty: none
};

struct SimulationReport {
  struct PlanStart {
    plan::ReferencePlan plan;
    double start_s = 0.0;
    Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();  // where the vehicle was when it started
  };
  std::vector<PlanStart> plans;
  control::TrackingMetrics metrics{0.05};  // finished at end_s
  long long steps = 0;         // steps asked for
  double step_s = 0.0;
  double end_s = 0.0;          // simulated time reached
  bool diverged = false;       // the state became non-finite at end_s
  Eigen::Vector3d final_position_m = Eigen::Vector3d::Zero();
  double wall_s = 0.0;         // the whole call
  double sim_wall_s = 0.0;     // the control steps alone (no CSV, no metrics)
};

// Throws std::invalid_argument for a non-positive duration and
// std::runtime_error when the CSV cannot be written. A diverged flight is
// reported (diverged, end_s), not thrown; the CSV then ends with the
// non-finite row.
[[nodiscard]] SimulationReport simulate(const SimulationSettings& settings);

// The figures of `tgboa simulate`'s JSON summary: plans, simulated_s, steps,
// step_s, tolerance_m, waypoints [...], all_settled, worst_settling_s,
// rms_error_m, peak_tilt_rad, peak_tilt_deg, saturation_s, final_position_m,
// wall_s, sim_wall_s, sim_s_per_wall_s (docs/controller.md).
[[nodiscard]] nlohmann::json report_json(const SimulationReport& report);

// {"kind": "hold"|"trajectory", "start_s", and for a trajectory "region",
// "vector_m", "waypoint_count", "hold_s"}.
[[nodiscard]] nlohmann::json plan_json(const plan::ReferencePlan& plan, double start_s);

}  // namespace tgboa::flight
