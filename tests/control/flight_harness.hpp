#pragma once
// A closed loop for tests: flight::ClosedLoop (reference queue -> controller
// -> model) flown by flight::fly_plans, the loop `tgboa simulate` uses, with
// its metrics. Header-only test helper.

#include <Eigen/Core>
#include <vector>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/control/tracking_metrics.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/flight/fly.hpp"
#include "tgboa/plan/reference_queue.hpp"

namespace tgboa::testing {

struct FlightSetup {
  dynamics::VehicleParams vehicle;           // what the controller believes
  dynamics::VehicleParams simulated;         // what is simulated
  control::ControllerParams control;
  plan::ReferenceParams reference;
  double step_s = 0.001;
  int substeps = 1;
  Eigen::Vector3d wind_force_n = Eigen::Vector3d::Zero();
  double tolerance_m = 0.05;
};

struct FlightResult {
  control::TrackingMetrics metrics{0.05};
  dynamics::State final_state;
  std::vector<Eigen::Vector3d> positions;  // every `record_every` steps
  bool finite = true;
};

// Flies the plans one after the other, each starting from where the vehicle
// is when the previous one ends; then keeps hovering until duration_s.
inline FlightResult fly(const FlightSetup& setup, const std::vector<plan::ReferencePlan>& plans, double duration_s,
                        int record_every = 0) {
  dynamics::SimulationParams simulation;
  simulation.step_s = setup.step_s;
  simulation.substeps = setup.substeps;
  simulation.wind_force_n = {setup.wind_force_n.x(), setup.wind_force_n.y(), setup.wind_force_n.z()};
  simulation.settle_tolerance_m = setup.tolerance_m;
  flight::ClosedLoop loop(setup.vehicle, setup.simulated, simulation, setup.control, setup.reference);
  FlightResult result;
  result.metrics = control::TrackingMetrics(setup.tolerance_m);

  const long long steps = flight::steps_for(duration_s, setup.step_s);
  const flight::Flown flown = flight::fly_plans(loop, plans, steps, [&](const flight::Step& s) {
    if (!s.finite()) return;
    result.metrics.update(s.t_s + setup.step_s, setup.step_s, s.loop->state().position_m(),
                          s.loop->state().euler_rad(), s.result->reference, s.result->status.saturated);
    if (record_every > 0 && s.index % record_every == 0) result.positions.push_back(s.loop->state().position_m());
  });
  result.finite = flown.end != flight::FlyEnd::kDiverged;
  result.metrics.finish(static_cast<double>(steps) * setup.step_s);
  result.final_state = loop.state();
  return result;
}

}  // namespace tgboa::testing
