#include "tgboa/sitl/autopilot.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "tgboa/autopilot/frames.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/mavlink/messages.hpp"

namespace tgboa::sitl {

namespace {

using mavlink::SetPositionTargetLocalNed;
namespace mav = mavlink::mav;

constexpr std::uint16_t kPositionBits =
    SetPositionTargetLocalNed::kIgnoreX | SetPositionTargetLocalNed::kIgnoreY | SetPositionTargetLocalNed::kIgnoreZ;
constexpr std::uint16_t kVelocityBits =
    SetPositionTargetLocalNed::kIgnoreVx | SetPositionTargetLocalNed::kIgnoreVy | SetPositionTargetLocalNed::kIgnoreVz;

bool finite3(float a, float b, float c) noexcept { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

// A velocity within the controller's own limits: asking for more than it
// will command would only wind the reference up against the leash.
Eigen::Vector3d limit_velocity(Eigen::Vector3d v, const control::ControllerParams& c) noexcept {
  const double horizontal = std::hypot(v.x(), v.y());
  if (horizontal > c.max_horizontal_speed_m_s) {
    const double scale = c.max_horizontal_speed_m_s / horizontal;
    v.x() *= scale;
    v.y() *= scale;
  }
  v.z() = std::clamp(v.z(), -c.max_vertical_speed_m_s, c.max_vertical_speed_m_s);
  return v;
}

}  // namespace

const char* to_string(Mode mode) noexcept {
  switch (mode) {
    case Mode::kPosctl:
      return "POSCTL";
    case Mode::kOffboard:
      return "OFFBOARD";
  }
  return "?";
}

Autopilot::Autopilot(const Config& config, MessageSink& sink)
    : params_((config.autopilot.validate(), config.autopilot)),
      control_params_(config.control),
      simulation_(config.simulation),
      step_s_(config.simulation.step_s),
      model_(flight::simulated_vehicle(config.vehicle, config.simulation)),
      controller_(config.vehicle, config.control, config.simulation.step_s),
      sink_(&sink),
      encoder_(static_cast<std::uint8_t>(config.autopilot.sysid), static_cast<std::uint8_t>(config.autopilot.compid)) {
  dynamics::State s = dynamics::State::at_rest(config.start_world_m);
  s.vec[dynamics::State::kEuler + 2] = config.start_yaw_rad;
  model_.reset(s);
  model_.set_external_force(Eigen::Vector3d(simulation_.wind_force_n[0], simulation_.wind_force_n[1],
                                            simulation_.wind_force_n[2]));
  controller_.reset();
  encoder_.set_signer(config.signer);
  reference_.position_m = config.start_world_m;
  reference_.target_m = config.start_world_m;
  reference_.yaw_rad = config.start_yaw_rad;
}

std::uint32_t Autopilot::custom_mode() const noexcept {
  const std::uint32_t main = mode_ == Mode::kOffboard ? mav::kPx4MainModeOffboard : mav::kPx4MainModePosctl;
  return main << mav::kPx4MainModeShift;
}

bool Autopilot::addressed(std::uint8_t target_system, std::uint8_t target_component) const noexcept {
  return (target_system == 0 || target_system == encoder_.sysid()) &&
         (target_component == 0 || target_component == encoder_.compid());
}

bool Autopilot::setpoints_fresh(double window_s) const noexcept {
  return has_setpoint_ && time_s() - last_setpoint_s_ <= window_s;
}

void Autopilot::handle(const mavlink::Frame& frame) noexcept {
  if (frame.is<SetPositionTargetLocalNed>()) {
    on_setpoint(frame);
  } else if (frame.is<mavlink::CommandLong>()) {
    on_command(frame);
  } else {
    ++counters_.frames_ignored;
  }
}

void Autopilot::on_setpoint(const mavlink::Frame& frame) noexcept {
  const auto sp = frame.as<SetPositionTargetLocalNed>();
  if (!addressed(sp.target_system, sp.target_component)) {
    ++counters_.frames_for_other_systems;
    return;
  }
  Setpoint next;
  const std::uint16_t mask = sp.type_mask;
  const std::uint16_t position_ignored = mask & kPositionBits;
  const std::uint16_t velocity_ignored = mask & kVelocityBits;
  bool ok = sp.coordinate_frame == mav::kFrameLocalNed;
  // Only whole vectors: PX4's partial masks (altitude only, ...) have no
  // counterpart in a reference that is one 3-D point.
  if (ok && position_ignored == 0) {
    next.target = Target::kPosition;
    ok = finite3(sp.x, sp.y, sp.z);
    next.value_world = autopilot::ned_to_flu(Eigen::Vector3d(sp.x, sp.y, sp.z));
  } else if (ok && position_ignored == kPositionBits && velocity_ignored == 0) {
    next.target = Target::kVelocity;
    ok = finite3(sp.vx, sp.vy, sp.vz);
    next.value_world = limit_velocity(autopilot::ned_to_flu(Eigen::Vector3d(sp.vx, sp.vy, sp.vz)), control_params_);
  } else {
    ok = false;
  }
  if (ok && (mask & SetPositionTargetLocalNed::kIgnoreYaw) == 0) {
    next.yaw = YawTarget::kAngle;
    ok = std::isfinite(sp.yaw);
    next.yaw_rad = autopilot::euler_ned_to_flu(Eigen::Vector3d(0.0, 0.0, sp.yaw)).z();
  } else if (ok && (mask & SetPositionTargetLocalNed::kIgnoreYawRate) == 0) {
    next.yaw = YawTarget::kRate;
    ok = std::isfinite(sp.yaw_rate);
    // A rate about down is minus the rate about up.
    next.yaw_rate_rad_s = -static_cast<double>(sp.yaw_rate);
  }
  if (!ok) {
    ++counters_.rejected_setpoints;
    return;
  }
  if (next.target == Target::kPosition) {
    ++counters_.position_setpoints;
  } else {
    ++counters_.velocity_setpoints;
  }
  if (!setpoints_fresh(params_.offboard_entry_window_s)) stream_start_s_ = time_s();
  setpoint_ = next;
  has_setpoint_ = true;
  last_setpoint_s_ = time_s();
}

std::uint8_t Autopilot::set_mode(float base_mode, float main_mode) noexcept {
  if (!std::isfinite(base_mode) || !std::isfinite(main_mode)) return mav::kResultDenied;
  const long base = std::lround(base_mode);
  // Base-mode-only requests (MAV_MODE_AUTO_ARMED, ...) name no PX4 mode this
  // autopilot flies.
  if ((base & mav::kModeFlagCustomModeEnabled) == 0) return mav::kResultUnsupported;
  const long main = std::lround(main_mode);
  if (main == static_cast<long>(mav::kPx4MainModeOffboard)) {
    posctl_commanded_ = false;
    if (mode_ == Mode::kOffboard) return mav::kResultAccepted;
    // PX4 refuses OFFBOARD until setpoints stream, so the vehicle never
    // enters it with nothing to fly.
    if (!setpoints_fresh(params_.offboard_entry_window_s)) return mav::kResultTemporarilyRejected;
    enter_offboard(false);
    return mav::kResultAccepted;
  }
  if (main == static_cast<long>(mav::kPx4MainModePosctl)) {
    mode_ = Mode::kPosctl;
    posctl_commanded_ = true;
    return mav::kResultAccepted;
  }
  return mav::kResultUnsupported;
}

void Autopilot::on_command(const mavlink::Frame& frame) noexcept {
  const auto c = frame.as<mavlink::CommandLong>();
  if (!addressed(c.target_system, c.target_component)) {
    ++counters_.frames_for_other_systems;
    return;
  }
  ++counters_.commands;
  std::uint8_t result = mav::kResultUnsupported;
  switch (c.command) {
    case mav::kCmdDoSetMode:
      result = set_mode(c.param1, c.param2);
      break;
    case mav::kCmdComponentArmDisarm:
      // Always armed and airborne: arming is already done, and disarming in
      // the air would drop the vehicle (PX4 denies it without the force flag;
      // this autopilot denies it always).
      result = c.param1 == 1.0f ? mav::kResultAccepted : mav::kResultDenied;
      break;
    default:
      break;
  }
  ++counters_.command_results[std::min<std::size_t>(result, counters_.command_results.size() - 1)];
  mavlink::CommandAck ack;
  ack.command = c.command;
  ack.result = result;
  ack.target_system = frame.sysid;
  ack.target_component = frame.compid;
  send(ack);
  ++counters_.acks_sent;
}

void Autopilot::enter_offboard(bool automatic) noexcept {
  mode_ = Mode::kOffboard;
  ++counters_.offboard_entries;
  if (automatic) ++counters_.auto_offboard_entries;
}

void Autopilot::supervise() noexcept {
  const double t = time_s();
  if (mode_ == Mode::kOffboard && !setpoints_fresh(params_.offboard_loss_s)) {
    mode_ = Mode::kPosctl;
    ++counters_.offboard_losses;
  }
  if (params_.auto_offboard && mode_ == Mode::kPosctl && !posctl_commanded_ &&
      setpoints_fresh(params_.offboard_entry_window_s) && t - stream_start_s_ >= params_.auto_offboard_after_s) {
    enter_offboard(true);
  }
}

void Autopilot::update_reference() noexcept {
  const double dt = step_s_;
  const Eigen::Vector3d p = model_.state().position_m();
  const bool flying_setpoint = mode_ == Mode::kOffboard && has_setpoint_;
  const Target target = flying_setpoint ? setpoint_.target : Target::kHold;
  const YawTarget yaw = flying_setpoint ? setpoint_.yaw : YawTarget::kHold;

  // Hold is a zero velocity: the vehicle brakes at the shaping's rate and
  // stays where it stopped, as PX4's position hold does.
  Eigen::Vector3d v_goal = Eigen::Vector3d::Zero();
  if (target == Target::kVelocity) {
    v_goal = setpoint_.value_world;
    reference_.target_m = p;
  } else if (target == Target::kPosition) {
    const Eigen::Vector3d to_target = setpoint_.value_world - reference_.position_m;
    const double distance_m = to_target.norm();
    if (distance_m > 1e-9) {
      const double speed = std::min(params_.position_speed_m_s, params_.position_gain_per_s * distance_m);
      v_goal = limit_velocity(to_target * (speed / distance_m), control_params_);
    }
    reference_.target_m = setpoint_.value_world;
  } else {
    reference_.target_m = reference_.position_m;
  }

  const Eigen::Vector3d v_old = reference_.velocity_m_s;
  Eigen::Vector3d dv = v_goal - v_old;
  const double max_dv = params_.max_acceleration_m_s2 * dt;
  const double dv_norm = dv.norm();
  if (dv_norm > max_dv) dv *= max_dv / dv_norm;
  const Eigen::Vector3d v_new = v_old + dv;
  reference_.acceleration_m_s2 = dv / dt;
  reference_.velocity_m_s = v_new;
  reference_.position_m += 0.5 * (v_old + v_new) * dt;
  // The leash: a reference that ran away from a lagging vehicle would make
  // the controller sprint to catch up once it can.
  const Eigen::Vector3d lead = reference_.position_m - p;
  const double lead_m = lead.norm();
  if (lead_m > params_.leash_m) reference_.position_m = p + lead * (params_.leash_m / lead_m);

  double rate = 0.0;
  if (yaw == YawTarget::kAngle) {
    const double error = autopilot::wrap_pi(setpoint_.yaw_rad - reference_.yaw_rad);
    rate = std::clamp(params_.yaw_gain_per_s * error, -params_.max_yaw_rate_rad_s, params_.max_yaw_rate_rad_s);
  } else if (yaw == YawTarget::kRate) {
    rate = std::clamp(setpoint_.yaw_rate_rad_s, -params_.max_yaw_rate_rad_s, params_.max_yaw_rate_rad_s);
  }
  reference_.yaw_rad = autopilot::wrap_pi(reference_.yaw_rad + rate * dt);
  reference_.yaw_rate_rad_s = rate;
  reference_.yaw_accel_rad_s2 = 0.0;
}

void Autopilot::step() noexcept {
  emit_due();
  supervise();
  update_reference();
  // The paper's controller solves (14) for pitch and roll dividing by
  // cos(psi): exact near psi = 0 (the paper keeps yaw at 0), a rotating
  // roll/pitch limit cycle near psi = +/-90 degrees. It is therefore run in
  // the heading frame, the world turned by the reference yaw about z, where
  // the vehicle's yaw is its (small) yaw error. Roll, pitch and the body
  // rates are the same in both frames; the controller itself is unchanged.
  const Eigen::Matrix3d R_heading_world =
      Eigen::AngleAxisd(-reference_.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  dynamics::State heading_state = model_.state();
  heading_state.vec.segment<3>(dynamics::State::kPosition) = R_heading_world * model_.state().position_m();
  heading_state.vec.segment<3>(dynamics::State::kVelocity) = R_heading_world * model_.state().velocity_m_s();
  heading_state.vec[dynamics::State::kEuler + 2] = autopilot::wrap_pi(model_.state().yaw_rad() - reference_.yaw_rad);
  control::TrackingReference heading_reference = reference_;
  heading_reference.position_m = R_heading_world * reference_.position_m;
  heading_reference.velocity_m_s = R_heading_world * reference_.velocity_m_s;
  heading_reference.acceleration_m_s2 = R_heading_world * reference_.acceleration_m_s2;
  heading_reference.target_m = R_heading_world * reference_.target_m;
  heading_reference.yaw_rad = 0.0;
  const control::BacksteppingController::Output out =
      controller_.compute(heading_state, heading_reference, model_.relative_rotor_speed_rad_s(), saturated_);
  saturated_ = model_.step(out.u, step_s_, simulation_.substeps).saturated;
  ++steps_;
  ++counters_.steps;
}

bool Autopilot::due(double rate_hz, std::int64_t& last_count) const noexcept {
  // The n-th message of a stream is due at n / rate: exact rates over any
  // whole second whatever the step (no rounding of the period to steps).
  const auto count = static_cast<std::int64_t>(std::floor(time_s() * rate_hz + 1e-6));
  if (count == last_count) return false;
  last_count = count;
  return true;
}

void Autopilot::emit_due() noexcept {
  if (due(params_.heartbeat_rate_hz, heartbeat_count_)) emit_heartbeat();
  if (due(params_.position_rate_hz, position_count_)) emit_position();
  if (due(params_.attitude_rate_hz, attitude_count_)) emit_attitude();
  if (due(params_.odometry_rate_hz, odometry_count_)) emit_odometry();
}

template <class M>
void Autopilot::send(const M& message) noexcept {
  const std::size_t n = encoder_.encode(message, out_);
  sink_->send(out_.data(), n);
}

namespace {

std::uint32_t time_boot_ms(double t_s) noexcept { return static_cast<std::uint32_t>(std::llround(t_s * 1e3)); }

}  // namespace

void Autopilot::emit_heartbeat() noexcept {
  mavlink::Heartbeat hb;
  hb.custom_mode = custom_mode();
  hb.type = mav::kTypeQuadrotor;
  hb.autopilot = mav::kAutopilotPx4;
  hb.base_mode = static_cast<std::uint8_t>(mav::kModeFlagCustomModeEnabled | (armed_ ? mav::kModeFlagSafetyArmed : 0));
  hb.system_status = mav::kStateActive;
  send(hb);
  ++counters_.heartbeats_sent;
}

void Autopilot::emit_position() noexcept {
  const dynamics::State& s = model_.state();
  const Eigen::Vector3d p = autopilot::flu_to_ned(s.position_m());
  const Eigen::Vector3d v = autopilot::flu_to_ned(s.velocity_m_s());
  mavlink::LocalPositionNed m;
  m.time_boot_ms = time_boot_ms(time_s());
  m.x = static_cast<float>(p.x());
  m.y = static_cast<float>(p.y());
  m.z = static_cast<float>(p.z());
  m.vx = static_cast<float>(v.x());
  m.vy = static_cast<float>(v.y());
  m.vz = static_cast<float>(v.z());
  send(m);
  ++counters_.positions_sent;
}

void Autopilot::emit_attitude() noexcept {
  const dynamics::State& s = model_.state();
  const Eigen::Vector3d rpy = autopilot::euler_flu_to_ned(s.euler_rad());
  // The paper's small-angle model: its body rates are the Euler rates.
  const Eigen::Vector3d rates = autopilot::flu_to_frd(s.rates_rad_s());
  mavlink::Attitude m;
  m.time_boot_ms = time_boot_ms(time_s());
  m.roll = static_cast<float>(autopilot::wrap_pi(rpy.x()));
  m.pitch = static_cast<float>(autopilot::wrap_pi(rpy.y()));
  m.yaw = static_cast<float>(autopilot::wrap_pi(rpy.z()));
  m.rollspeed = static_cast<float>(rates.x());
  m.pitchspeed = static_cast<float>(rates.y());
  m.yawspeed = static_cast<float>(rates.z());
  send(m);
  ++counters_.attitudes_sent;
}

void Autopilot::emit_odometry() noexcept {
  const dynamics::State& s = model_.state();
  const Eigen::Vector3d p = autopilot::flu_to_ned(s.position_m());
  const Eigen::Vector3d v_ned = autopilot::flu_to_ned(s.velocity_m_s());
  const Eigen::Quaterniond q_ned_frd = autopilot::quaternion_from_euler(autopilot::euler_flu_to_ned(s.euler_rad()));
  // The spec puts the velocity in child_frame_id: body FRD.
  const Eigen::Vector3d v_frd = q_ned_frd.conjugate() * v_ned;
  const Eigen::Vector3d rates = autopilot::flu_to_frd(s.rates_rad_s());
  mavlink::Odometry m;
  m.time_usec = static_cast<std::uint64_t>(std::llround(time_s() * 1e6));
  m.x = static_cast<float>(p.x());
  m.y = static_cast<float>(p.y());
  m.z = static_cast<float>(p.z());
  m.q = autopilot::to_mavlink_quaternion(q_ned_frd);
  m.vx = static_cast<float>(v_frd.x());
  m.vy = static_cast<float>(v_frd.y());
  m.vz = static_cast<float>(v_frd.z());
  m.rollspeed = static_cast<float>(rates.x());
  m.pitchspeed = static_cast<float>(rates.y());
  m.yawspeed = static_cast<float>(rates.z());
  m.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  m.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  m.frame_id = mav::kFrameLocalNed;
  m.child_frame_id = mav::kFrameBodyFrd;
  send(m);
  ++counters_.odometry_sent;
}

}  // namespace tgboa::sitl
