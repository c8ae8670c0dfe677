#pragma once
// The simulated vehicle: the vehicle port (vehicle.hpp) implemented by the
// paper's PI-like backstepping controller flying the Newton-Euler model
// (flight::ClosedLoop, driven by ControlLoop), stepped
// - live: on absolute control_rate_hz deadlines (clock_nanosleep
//   TIMER_ABSTIME), SCHED_FIFO and mlockall where permitted; simulated time is
//   wall time since start, with the stale-link hold and the failsafe;
// - lock-step: each plan is applied at its frame's PTS (relative to the first
//   frame) after the physics was stepped up to that instant; no clock is read,
//   so the flight is a pure function of the frames.
//
// Threading: construct and report() on the main thread; fly() on the control
// stage's thread; feedback() from any thread. fly() allocates nothing per
// step or per plan.

#include <optional>
#include <string>

#include "tgboa/control/controller_params.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/pipeline/control_loop.hpp"
#include "tgboa/pipeline/pipeline_params.hpp"
#include "tgboa/pipeline/vehicle.hpp"
#include "tgboa/plan/reference_params.hpp"

namespace tgboa::pipeline {

struct PipelineConfig;

class SimulatedVehicle final : public Vehicle {
 public:
  SimulatedVehicle(const dynamics::VehicleParams& vehicle, const dynamics::SimulationParams& simulation,
                   const control::ControllerParams& control, const plan::ReferenceParams& reference,
                   const PipelineParams& pipeline, bool lock_step);
  // The vehicle the settings of a run describe (its vehicle, simulation,
  // control, reference, pipeline and lock_step).
  explicit SimulatedVehicle(const PipelineConfig& config);

  void fly(PlanInbox& inbox, TelemetryWriter::Producer* telemetry) override;
  void report(ControlStats& stats) const override;
  [[nodiscard]] std::string describe() const override;

 private:
  void fly_live(PlanInbox& inbox, ControlLoop& loop);
  void fly_lock_step(PlanInbox& inbox, ControlLoop& loop);
  [[nodiscard]] VehicleSnapshot snapshot(const ControlLoop& loop) const noexcept;

  PipelineParams pipeline_;
  bool lock_step_;
  flight::ClosedLoop closed_loop_;
  std::optional<ControlLoop> loop_;  // made by fly(), which knows the telemetry
  ControlStats stats_;
};

}  // namespace tgboa::pipeline
