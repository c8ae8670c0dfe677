#pragma once
// The closed loop the control thread runs at 1 kHz: reference queue ->
// PI-like backstepping controller -> Newton-Euler model (RK4). The controller
// uses the vehicle it believes in; the model simulates the one configured in
// SimulationParams (mass mismatch, wind), so integral action is exercised.
//
// A plain single-threaded class: construct at start-up, then call everything
// from one thread (the control thread). step(), start_plan() and hold_here()
// do not allocate, lock or throw.

#include <Eigen/Core>

#include "tgboa/control/backstepping_controller.hpp"
#include "tgboa/control/controller_params.hpp"
#include "tgboa/dynamics/quadrotor_model.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/plan/reference_queue.hpp"

namespace tgboa::flight {

class ClosedLoop {
 public:
  struct StepResult {
    control::TrackingReference reference;
    control::BacksteppingController::Output control;
    dynamics::QuadrotorModel::StepStatus status;
  };

  ClosedLoop(const dynamics::VehicleParams& vehicle, const dynamics::SimulationParams& simulation,
             const control::ControllerParams& controller, const plan::ReferenceParams& reference);
  // The same with the simulated vehicle given in full (not only its mass
  // scaled): what the model flies may differ from what the controller
  // believes in any parameter (tests of robustness). simulation.model_mass_scale
  // is not applied.
  ClosedLoop(const dynamics::VehicleParams& vehicle, const dynamics::VehicleParams& simulated,
             const dynamics::SimulationParams& simulation, const control::ControllerParams& controller,
             const plan::ReferenceParams& reference);

  // Back to t = 0, hovering at the configured initial position.
  void reset() noexcept;

  // Replaces the reference by `plan`, flown from the current time and state.
  void start_plan(const plan::ReferencePlan& plan) noexcept;
  // Hover where the vehicle is now.
  void hold_here() noexcept;
  // Descend vertically to z = 0 (one minimum-jerk move at speed_m_s on
  // average, from the current velocity) and stay there.
  void land(double speed_m_s) noexcept;

  // Advances one control step (step_s).
  StepResult step() noexcept;

  [[nodiscard]] double time_s() const noexcept { return static_cast<double>(steps_) * step_s_; }
  [[nodiscard]] double step_s() const noexcept { return step_s_; }
  [[nodiscard]] const dynamics::State& state() const noexcept { return model_.state(); }
  [[nodiscard]] const dynamics::QuadrotorModel& model() const noexcept { return model_; }
  // When the queued reference ends (after that it holds its last point).
  [[nodiscard]] double reference_end_s() const noexcept { return queue_.end_s(); }
  [[nodiscard]] bool diverged() const noexcept { return model_.diverged(); }

 private:
  dynamics::SimulationParams simulation_;
  plan::ReferenceParams reference_params_;
  dynamics::QuadrotorModel model_;
  control::BacksteppingController controller_;
  plan::ReferenceQueue queue_;
  double step_s_;
  long long steps_ = 0;
  bool saturated_ = false;
  Eigen::Vector3d last_acceleration_m_s2_ = Eigen::Vector3d::Zero();
};

// The simulated vehicle of a run: the believed one with the mass scaled.
[[nodiscard]] dynamics::VehicleParams simulated_vehicle(const dynamics::VehicleParams& vehicle,
                                                        const dynamics::SimulationParams& simulation) noexcept;

}  // namespace tgboa::flight
