#include "tgboa/pipeline/control_loop.hpp"

#include <algorithm>
#include <cmath>

namespace tgboa::pipeline {

void ControlLoop::event(EventRecord::Kind kind, std::uint64_t seq) noexcept {
  if (telemetry_ == nullptr) return;
  EventRecord e;
  e.kind = kind;
  e.t_s = loop_.time_s();
  e.seq = seq;
  e.region = region_;
  const Eigen::Vector3d p = loop_.state().position_m();
  e.p_m = {p.x(), p.y(), p.z()};
  telemetry_->emit(e);
}

void ControlLoop::apply(const PlanMessage& m) noexcept {
  if (landing_) return;  // the land failsafe is final
  const bool resumed = mode_ == FlightMode::kStale || mode_ == FlightMode::kFailsafe;
  if (resumed) event(EventRecord::Kind::kResumed, m.seq);
  if (m.escape) {
    loop_.start_plan(m.plan);
    mode_ = FlightMode::kEscaping;
    region_ = 0;
    ++escapes_;
    event(EventRecord::Kind::kEscape, m.seq);
    return;
  }
  // While escaping, "nothing free" does not interrupt the climb; a free region ends it.
  if (mode_ == FlightMode::kEscaping && !resumed &&
      (m.flown_region == 0 || m.plan.kind == plan::ReferencePlan::Kind::kHold)) {
    return;
  }
  if (m.flown_region == 0 || m.plan.kind == plan::ReferencePlan::Kind::kHold) {
    if (mode_ != FlightMode::kHolding) {
      loop_.hold_here();
      mode_ = FlightMode::kHolding;
      region_ = 0;
      event(EventRecord::Kind::kHold, m.seq);
    }
    return;
  }
  // A new trajectory from the current position when the flown region
  // changes (Figure 12), when flying resumes after a hold or a stale link,
  // or when the last trajectory has been flown to its end.
  const bool finished = loop_.time_s() >= loop_.reference_end_s();
  if (m.flown_region != region_ || mode_ != FlightMode::kFlying || finished || m.restart) {
    loop_.start_plan(m.plan);
    region_ = m.flown_region;
    mode_ = FlightMode::kFlying;
    ++replans_;
    event(EventRecord::Kind::kReplan, m.seq);
  }
}

void ControlLoop::mark_stale() noexcept {
  if (mode_ == FlightMode::kStale) return;
  loop_.hold_here();
  mode_ = FlightMode::kStale;
  event(EventRecord::Kind::kStale, 0);
}

void ControlLoop::mark_failsafe(bool land, double land_speed_m_s) noexcept {
  if (mode_ == FlightMode::kFailsafe) return;
  if (land) {
    loop_.land(land_speed_m_s);
    landing_ = true;
  } else {
    loop_.hold_here();
  }
  mode_ = FlightMode::kFailsafe;
  region_ = 0;
  event(EventRecord::Kind::kFailsafe, 0);
}

void ControlLoop::step() noexcept {
  const flight::ClosedLoop::StepResult r = loop_.step();
  ++steps_;
  if (r.status.saturated) ++saturated_steps_;
  const dynamics::State& s = loop_.state();
  peak_tilt_rad_ = std::max(peak_tilt_rad_, std::max(std::abs(s.roll_rad()), std::abs(s.pitch_rad())));
  if (telemetry_ == nullptr || steps_ % static_cast<std::uint64_t>(record_every_) != 0) return;
  ControlRecord c;
  c.t_s = loop_.time_s();
  const Eigen::Vector3d p = s.position_m();
  const Eigen::Vector3d e = s.euler_rad();
  c.p_m = {p.x(), p.y(), p.z()};
  c.euler_rad = {e.x(), e.y(), e.z()};
  c.p_ref_m = {r.reference.position_m.x(), r.reference.position_m.y(), r.reference.position_m.z()};
  c.psi_ref_rad = r.reference.yaw_rad;
  c.u = {r.control.u[0], r.control.u[1], r.control.u[2], r.control.u[3]};
  const Eigen::Vector4d& w = loop_.model().rotor_speeds_rad_s();
  c.w_rad_s = {w[0], w[1], w[2], w[3]};
  c.region = region_;
  c.mode = to_string(mode_);
  telemetry_->emit(c);
}

}  // namespace tgboa::pipeline
