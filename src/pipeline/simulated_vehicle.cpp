#include "tgboa/pipeline/simulated_vehicle.hpp"

#include <cmath>

#include "tgboa/core/clock.hpp"
#include "tgboa/core/pacer.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/pipeline/realtime.hpp"

namespace tgboa::pipeline {

namespace {

// How long the vehicle thread waits for its inbox before it checks for stop.
constexpr auto kInboxWait = std::chrono::milliseconds(50);

VehicleSnapshot initial_snapshot(const dynamics::SimulationParams& simulation) {
  VehicleSnapshot v;
  v.p_world_m = {simulation.initial_position_m[0], simulation.initial_position_m[1], simulation.initial_position_m[2]};
  return v;
}

}  // namespace

SimulatedVehicle::SimulatedVehicle(const dynamics::VehicleParams& vehicle, const dynamics::SimulationParams& simulation,
                                   const control::ControllerParams& control, const plan::ReferenceParams& reference,
                                   const PipelineParams& pipeline, bool lock_step)
    : Vehicle(initial_snapshot(simulation)),
      pipeline_(pipeline),
      lock_step_(lock_step),
      closed_loop_(vehicle, simulation, control, reference) {}

SimulatedVehicle::SimulatedVehicle(const PipelineConfig& c)
    : SimulatedVehicle(c.vehicle, c.simulation, c.control, c.reference, c.pipeline, c.lock_step) {}

std::string SimulatedVehicle::describe() const {
  return lock_step_ ? "simulated (Newton-Euler model, lock-step)" : "simulated (Newton-Euler model, real time)";
}

VehicleSnapshot SimulatedVehicle::snapshot(const ControlLoop& loop) const noexcept {
  VehicleSnapshot v;
  v.t_s = closed_loop_.time_s();
  v.p_world_m = closed_loop_.state().position_m();
  v.v_world_m_s = closed_loop_.state().velocity_m_s();
  v.euler_rad = closed_loop_.state().euler_rad();
  v.mode = loop.mode();
  v.region = loop.flown_region();
  return v;
}

void SimulatedVehicle::fly(PlanInbox& inbox, TelemetryWriter::Producer* telemetry) {
  loop_.emplace(closed_loop_, pipeline_.control_record_every, telemetry);
  if (lock_step_) {
    fly_lock_step(inbox, *loop_);
  } else {
    fly_live(inbox, *loop_);
  }
  stats_.plans_received = inbox.received();
  stats_.plans_superseded = inbox.superseded();
}

// Simulated time is wall time since start; a late wake-up is followed by
// immediate catch-up steps (the next deadline is already due), so physics
// never drifts from real time.
void SimulatedVehicle::fly_live(PlanInbox& inbox, ControlLoop& loop) {
  stats_.scheduling = enter_realtime(pipeline_);
  core::Pacer pacer(pipeline_.control_rate_hz);
  const std::int64_t period_ns = pacer.period_ns();
  const auto stale_ns = static_cast<std::int64_t>(pipeline_.stale_timeout_ms * 1e6);
  const auto failsafe_ns = static_cast<std::int64_t>(pipeline_.failsafe_timeout_ms * 1e6);
  const bool land = pipeline_.failsafe == FailsafeAction::kLand;
  std::int64_t last_plan_ns = pacer.deadline_ns();
  bool had_plan = false;
  for (;;) {
    const std::int64_t lateness = pacer.wait_next();
    const std::int64_t now = pacer.deadline_ns() + lateness;
    stats_.wake_lateness.record_ns(lateness);
    if (lateness > period_ns) ++stats_.overruns;

    PlanMessage newest;
    if (inbox.take_newest(newest)) {
      loop.apply(newest);
      last_plan_ns = now;
      had_plan = true;
    } else if (had_plan && now - last_plan_ns > failsafe_ns && loop.mode() != FlightMode::kFailsafe) {
      loop.mark_failsafe(land, pipeline_.land_speed_m_s);
      ++stats_.failsafe_activations;
    } else if (had_plan && now - last_plan_ns > stale_ns && loop.mode() != FlightMode::kStale &&
               loop.mode() != FlightMode::kFailsafe) {
      loop.mark_stale();
      ++stats_.stale_periods;
    }
    loop.step();
    feedback().publish(snapshot(loop));
    if (inbox.ended() || inbox.aborted()) return;
  }
}

void SimulatedVehicle::fly_lock_step(PlanInbox& inbox, ControlLoop& loop) {
  bool first = true;
  std::int64_t pts0 = 0;
  const double step_s = closed_loop_.step_s();
  for (;;) {
    PlanMessage msg;
    if (!inbox.next(msg, kInboxWait)) {
      if (inbox.ended() || inbox.aborted()) return;
      continue;
    }
    if (first) {
      pts0 = msg.pts_ns;
      first = false;
    }
    const double t_frame_s = static_cast<double>(msg.pts_ns - pts0) / 1e9;
    while (closed_loop_.time_s() + 0.5 * step_s <= t_frame_s) loop.step();
    loop.apply(msg);
    VehicleSnapshot v = snapshot(loop);
    v.applied_seq = msg.seq;
    feedback().publish_applied(v);
  }
}

void SimulatedVehicle::report(ControlStats& out) const {
  out = stats_;
  if (loop_) {
    out.steps = loop_->steps();
    out.replans = loop_->replans();
    out.escapes = loop_->escapes();
    out.landed_by_failsafe = loop_->landed_by_failsafe();
    out.saturated_steps = loop_->saturated_steps();
    out.peak_tilt_rad = loop_->peak_tilt_rad();
    out.final_mode = to_string(loop_->mode());
    out.final_region = loop_->flown_region();
  } else {
    out.final_mode = to_string(FlightMode::kWaiting);
  }
  out.simulated_s = closed_loop_.time_s();
  out.final_state = closed_loop_.state();
  out.diverged = closed_loop_.diverged();
}

}  // namespace tgboa::pipeline
