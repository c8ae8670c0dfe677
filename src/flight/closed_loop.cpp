#include "tgboa/flight/closed_loop.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::flight {

dynamics::VehicleParams simulated_vehicle(const dynamics::VehicleParams& vehicle,
                                          const dynamics::SimulationParams& simulation) noexcept {
  dynamics::VehicleParams simulated = vehicle;
  simulated.mass_kg = vehicle.mass_kg * simulation.model_mass_scale;
  return simulated;
}

ClosedLoop::ClosedLoop(const dynamics::VehicleParams& vehicle, const dynamics::SimulationParams& simulation,
                       const control::ControllerParams& controller, const plan::ReferenceParams& reference)
    : ClosedLoop(vehicle, simulated_vehicle(vehicle, simulation), simulation, controller, reference) {}

ClosedLoop::ClosedLoop(const dynamics::VehicleParams& vehicle, const dynamics::VehicleParams& simulated,
                       const dynamics::SimulationParams& simulation, const control::ControllerParams& controller,
                       const plan::ReferenceParams& reference)
    : simulation_(simulation),
      reference_params_(reference),
      model_(simulated),
      controller_(vehicle, controller, simulation.step_s),
      queue_(reference),
      step_s_(simulation.step_s) {
  reset();
}

void ClosedLoop::reset() noexcept {
  const Eigen::Vector3d p0(simulation_.initial_position_m[0], simulation_.initial_position_m[1],
                           simulation_.initial_position_m[2]);
  dynamics::State s = dynamics::State::at_rest(p0);
  s.vec[dynamics::State::kEuler + 2] = reference_params_.yaw_rad;
  model_.reset(s);
  model_.set_external_force(Eigen::Vector3d(simulation_.wind_force_n[0], simulation_.wind_force_n[1],
                                            simulation_.wind_force_n[2]));
  controller_.reset();
  queue_.hold_at(p0);
  steps_ = 0;
  saturated_ = false;
  last_acceleration_m_s2_.setZero();
}

void ClosedLoop::start_plan(const plan::ReferencePlan& plan) noexcept {
  plan::ReferenceQueue::Start start;
  start.position_m = model_.state().position_m();
  start.velocity_m_s = model_.state().velocity_m_s();
  start.acceleration_m_s2 = last_acceleration_m_s2_;
  start.yaw_rad = model_.state().yaw_rad();
  queue_.start_plan(plan, time_s(), start);
}

void ClosedLoop::hold_here() noexcept { queue_.hold_at(model_.state().position_m()); }

void ClosedLoop::land(double speed_m_s) noexcept {
  const Eigen::Vector3d p = model_.state().position_m();
  const Eigen::Vector3d ground(p.x(), p.y(), 0.0);
  queue_.hold_at(p);
  const double height_m = std::abs(p.z());
  if (height_m < 1e-3 || !(speed_m_s > 0.0)) return;
  const double duration_s = std::max(1.0, height_m / speed_m_s);
  plan::ReferenceSegment descent =
      plan::ReferenceSegment::min_jerk(p, model_.state().velocity_m_s(), last_acceleration_m_s2_, ground,
                                       Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), time_s(), duration_s);
  descent.target_m = ground;
  descent.yaw_rad = reference_params_.yaw_rad;
  queue_.push(descent);
}

ClosedLoop::StepResult ClosedLoop::step() noexcept {
  StepResult r;
  const double t = time_s();
  r.reference = queue_.sample(t);
  const Eigen::Vector3d v_before = model_.state().velocity_m_s();
  r.control = controller_.compute(model_.state(), r.reference, model_.relative_rotor_speed_rad_s(), saturated_);
  r.status = model_.step(r.control.u, step_s_, simulation_.substeps);
  saturated_ = r.status.saturated;
  last_acceleration_m_s2_ = (model_.state().velocity_m_s() - v_before) / step_s_;
  ++steps_;
  return r;
}

}  // namespace tgboa::flight
