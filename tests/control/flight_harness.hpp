#pragma once
// A closed loop for tests: reference queue -> controller -> model, stepped at
// the control period, with the metrics of `tgboa simulate`. Header-only test
// helper; the CLI has its own loop because it also writes CSV rows.

#include <Eigen/Core>
#include <vector>

#include "tgboa/control/backstepping_controller.hpp"
#include "tgboa/control/controller_params.hpp"
#include "tgboa/control/tracking_metrics.hpp"
#include "tgboa/dynamics/quadrotor_model.hpp"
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
  dynamics::QuadrotorModel model(setup.simulated);
  model.reset(dynamics::State{});
  model.set_external_force(setup.wind_force_n);
  control::BacksteppingController controller(setup.vehicle, setup.control, setup.step_s);
  plan::ReferenceQueue queue(setup.reference);
  queue.hold_at(Eigen::Vector3d::Zero());
  FlightResult result;
  result.metrics = control::TrackingMetrics(setup.tolerance_m);

  std::size_t next_plan = 0;
  double next_plan_s = 0.0;
  bool saturated = false;
  const long long steps = static_cast<long long>(duration_s / setup.step_s + 0.5);
  for (long long i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) * setup.step_s;
    if (next_plan < plans.size() && t >= next_plan_s - 1e-12) {
      plan::ReferenceQueue::Start start;
      start.position_m = model.state().position_m();
      start.velocity_m_s = model.state().velocity_m_s();
      queue.start_plan(plans[next_plan], t, start);
      next_plan_s = t + plans[next_plan].duration_s();
      ++next_plan;
    }
    const control::TrackingReference ref = queue.sample(t);
    const auto out = controller.compute(model.state(), ref, model.relative_rotor_speed_rad_s(), saturated);
    const auto status = model.step(out.u, setup.step_s, setup.substeps);
    if (!status.finite) {
      result.finite = false;
      break;
    }
    saturated = status.saturated;
    result.metrics.update(t + setup.step_s, setup.step_s, model.state().position_m(), model.state().euler_rad(), ref,
                          status.saturated);
    if (record_every > 0 && i % record_every == 0) result.positions.push_back(model.state().position_m());
  }
  result.metrics.finish(static_cast<double>(steps) * setup.step_s);
  result.final_state = model.state();
  return result;
}

}  // namespace tgboa::testing
