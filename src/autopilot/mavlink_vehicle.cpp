#include "tgboa/autopilot/mavlink_vehicle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <vector>

#include "tgboa/autopilot/frames.hpp"
#include "tgboa/autopilot/obstacle_cells.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/plan/camera_model.hpp"
#include "tgboa/vision/region_grid.hpp"

namespace tgboa::autopilot {

namespace mav = mavlink::mav;
using pipeline::EventRecord;
using pipeline::FlightMode;

namespace {

constexpr std::uint8_t kMavTypeGcs = 6;
constexpr std::int64_t kMaxWaitNs = 50'000'000;  // the stop flag is honoured at least this often
constexpr std::int64_t kEngageAfterNs = 1'000'000'000;  // setpoints streamed before engaging (PX4 wants a stream)
constexpr std::int64_t kEngageRetryNs = 1'000'000'000;

std::int64_t period_ns(double rate_hz) { return rate_hz > 0 ? static_cast<std::int64_t>(1e9 / rate_hz) : 0; }

}  // namespace

std::string autopilot_name(std::uint8_t autopilot) {
  switch (autopilot) {
    case mav::kAutopilotPx4: return "PX4";
    case mav::kAutopilotArdupilotMega: return "ArduPilot";
    case mav::kAutopilotGeneric: return "generic";
    case mav::kAutopilotInvalid: return "none";
    default: return fmt::format("autopilot {}", autopilot);
  }
}

std::string autopilot_mode_name(std::uint8_t autopilot, std::uint32_t custom_mode) {
  if (autopilot == mav::kAutopilotPx4) {
    switch ((custom_mode >> mav::kPx4MainModeShift) & 0xFFu) {
      case 1: return "MANUAL";
      case 2: return "ALTCTL";
      case 3: return "POSCTL";
      case 4: return "AUTO";
      case 5: return "ACRO";
      case 6: return "OFFBOARD";
      case 7: return "STABILIZED";
      default: break;
    }
  } else if (autopilot == mav::kAutopilotArdupilotMega) {
    switch (custom_mode) {
      case 0: return "STABILIZE";
      case 2: return "ALT_HOLD";
      case 3: return "AUTO";
      case 4: return "GUIDED";
      case 5: return "LOITER";
      case 6: return "RTL";
      case 9: return "LAND";
      default: break;
    }
  }
  return fmt::format("custom 0x{:x}", custom_mode);
}

bool follows_setpoints(std::uint8_t autopilot, std::uint32_t custom_mode) noexcept {
  if (autopilot == mav::kAutopilotPx4) {
    return ((custom_mode >> mav::kPx4MainModeShift) & 0xFFu) == mav::kPx4MainModeOffboard;
  }
  if (autopilot == mav::kAutopilotArdupilotMega) return custom_mode == mav::kCopterModeGuided;
  return false;
}

MavlinkVehicle::MavlinkVehicle(std::unique_ptr<mavlink::Link> link, std::string url, const MavlinkParams& params,
                               const pipeline::PipelineConfig& config)
    : pipeline::Vehicle(pipeline::VehicleSnapshot{}),
      link_(std::move(link)),
      url_(std::move(url)),
      params_(params),
      pipeline_(config.pipeline),
      camera_(config.camera),
      grid_rows_(config.vision.grid_rows),
      grid_cols_(config.vision.grid_cols),
      planning_distance_m_(config.plan.distance_m),
      cruise_speed_m_s_(config.reference.cruise_speed_m_s),
      encoder_(static_cast<std::uint8_t>(params.system_id), static_cast<std::uint8_t>(params.component_id)) {
  if (!link_) throw std::invalid_argument("MavlinkVehicle: no link");
  params_.validate();
  if (!params_.key_file.empty()) {
    std::vector<std::uint8_t> bytes =
        core::read_key_file(params_.key_file, mavlink::kSecretKeyLength, "mavlink.key_file");
    mavlink::SecretKey key{};
    if (!mavlink::take_secret_key(bytes, key)) {
      throw core::ConfigError("mavlink.key_file", "not a 32-byte MAVLink signing key");
    }
    signer_ = std::make_unique<mavlink::Signer>(key, static_cast<std::uint8_t>(params_.link_id));
    mavlink::wipe_secret_key(key);
    verifier_ = std::make_unique<mavlink::SigningVerifier>(*signer_, params_.accept_unsigned_heartbeat);
    encoder_.set_signer(signer_.get());
    parser_.set_verifier(verifier_.get());
  }
}

MavlinkVehicle::~MavlinkVehicle() {
  stop_receiving_.store(true);
  if (link_) link_->interrupt();
  if (receiver_.joinable()) receiver_.join();
}

std::string MavlinkVehicle::describe() const {
  return "MAVLink autopilot over " + link_->describe() +
         (signer_ ? fmt::format(" (signed, link id {})", params_.link_id) : std::string(" (unsigned)"));
}

MavlinkVehicle::AutopilotStatus MavlinkVehicle::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

Eigen::Vector2d MavlinkVehicle::roll_pitch_at(std::int64_t t_ns) const {
  {
    std::lock_guard lock(mutex_);
    if (!history_.empty()) {
      const Pose p = history_.at(t_ns);
      return {p.euler_rad.x(), p.euler_rad.y()};
    }
  }
  return pipeline::Vehicle::roll_pitch_at(t_ns);
}

std::string MavlinkVehicle::progress_note() const {
  const int link = progress_link_.load(std::memory_order_relaxed);
  return fmt::format("vehicle_link {}{}  setpoints {}", link == 0 ? "waiting" : (link == 1 ? "ok" : "LOST"),
                     progress_engaged_.load(std::memory_order_relaxed) ? " engaged" : "",
                     progress_setpoints_.load(std::memory_order_relaxed));
}

void MavlinkVehicle::send_frame(const std::array<std::uint8_t, mavlink::kMaxFrameLength>& buf, std::size_t n) {
  if (!link_->send(buf.data(), n)) ++report_.send_errors;
}

template <class M>
void MavlinkVehicle::send(const M& m) {
  std::array<std::uint8_t, mavlink::kMaxFrameLength> buf{};
  const std::size_t n = encoder_.encode(m, buf);
  send_frame(buf, n);
}

void MavlinkVehicle::receive_loop() {
  std::array<std::uint8_t, 4096> buf{};
  try {
    while (!stop_receiving_.load(std::memory_order_relaxed)) {
      const std::size_t n = link_->receive(buf.data(), buf.size(), std::chrono::milliseconds(50));
      if (n == 0) continue;
      const std::int64_t now = core::monotonic_ns();
      std::lock_guard lock(mutex_);
      parser_.feed(buf.data(), n, [&](const mavlink::Frame& f) { handle(f, now); });
      parser_stats_ = parser_.stats();
      if (verifier_) signing_stats_ = verifier_->stats();
    }
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    receive_error_ = e.what();
  }
}

// Receive thread, mutex_ held.
void MavlinkVehicle::handle(const mavlink::Frame& f, std::int64_t now_ns) {
  const bool own = f.sysid == params_.system_id && f.compid == params_.component_id;
  const bool from_target = (params_.target_system == 0 || f.sysid == params_.target_system) &&
                           (params_.target_component == 0 || f.compid == params_.target_component);
  if (own || !from_target) {
    ++foreign_frames_;
    return;
  }
  AutopilotStatus& st = status_;
  auto new_state = [&] {
    if (st.has_state) {
      max_state_gap_s_ = std::max(max_state_gap_s_, static_cast<double>(now_ns - st.state_ns) / 1e9);
    }
    st.has_state = true;
    st.state_ns = now_ns;
    st.pose.t_ns = now_ns;
    history_.add(st.pose);
    ++states_received_;
    pipeline::VehicleSnapshot s;
    s.t_s = static_cast<double>(now_ns) / 1e9;
    s.p_world_m = st.pose.p_world_m;
    s.v_world_m_s = st.pose.v_world_m_s;
    s.euler_rad = st.pose.euler_rad;
    feedback().publish(s);
  };
  if (f.is<mavlink::Heartbeat>()) {
    const auto hb = f.as<mavlink::Heartbeat>();
    if (hb.type == kMavTypeGcs || hb.type == mav::kTypeOnboardController || hb.autopilot == mav::kAutopilotInvalid) {
      ++foreign_frames_;  // a ground station or another companion on the autopilot's id
      return;
    }
    st.present = true;
    if (verifier_ && !f.is_signed) {
      // Let through by accept_unsigned_heartbeat: anyone can send it, so it
      // says only that something answers on the autopilot's id.
      ++unsigned_heartbeats_;
      return;
    }
    ++heartbeats_received_;
    st.heard = true;
    st.autopilot = hb.autopilot;
    st.type = hb.type;
    st.base_mode = hb.base_mode;
    st.custom_mode = hb.custom_mode;
    st.armed = (hb.base_mode & mav::kModeFlagSafetyArmed) != 0;
    st.engaged = follows_setpoints(hb.autopilot, hb.custom_mode);
  } else if (f.is<mavlink::LocalPositionNed>()) {
    const auto m = f.as<mavlink::LocalPositionNed>();
    st.pose.p_world_m = ned_to_flu({m.x, m.y, m.z});
    st.pose.v_world_m_s = ned_to_flu({m.vx, m.vy, m.vz});
    new_state();
  } else if (f.is<mavlink::Attitude>()) {
    const auto m = f.as<mavlink::Attitude>();
    st.pose.euler_rad = euler_ned_to_flu({m.roll, m.pitch, m.yaw});
  } else if (f.is<mavlink::Odometry>()) {
    const auto m = f.as<mavlink::Odometry>();
    if (m.frame_id != mav::kFrameLocalNed ||
        (m.child_frame_id != mav::kFrameBodyFrd && m.child_frame_id != mav::kFrameLocalNed)) {
      ++ignored_frames_;
      return;
    }
    const Eigen::Quaterniond q_ned_frd = from_mavlink_quaternion(m.q);
    const Eigen::Vector3d rpy_ned = euler_from_quaternion(q_ned_frd);
    Eigen::Vector3d v_ned(m.vx, m.vy, m.vz);
    if (m.child_frame_id == mav::kFrameBodyFrd) v_ned = q_ned_frd.normalized() * v_ned;
    st.pose.p_world_m = ned_to_flu({m.x, m.y, m.z});
    st.pose.v_world_m_s = ned_to_flu(v_ned);
    st.pose.euler_rad = euler_ned_to_flu(rpy_ned);
    new_state();
  } else if (f.is<mavlink::CommandAck>()) {
    const auto a = f.as<mavlink::CommandAck>();
    ++st.acks;
    st.last_ack_command = a.command;
    st.last_ack_result = a.result;
  } else {
    ++ignored_frames_;
  }
}

void MavlinkVehicle::fly(pipeline::PlanInbox& inbox, pipeline::TelemetryWriter::Producer* telemetry) {
  // The setpoint stream is what PX4 times (OFFBOARD is left after 0.5 s
  // without one), and the receive thread started next inherits the
  // priority: the vehicle state it publishes is what every setpoint is
  // computed from.
  realtime_ = pipeline::enter_realtime(pipeline_);
  stop_receiving_.store(false);
  receiver_ = std::thread([this] { receive_loop(); });
  struct JoinReceiver {
    MavlinkVehicle& v;
    ~JoinReceiver() {
      v.stop_receiving_.store(true);
      v.link_->interrupt();
      if (v.receiver_.joinable()) v.receiver_.join();
    }
  } join_receiver{*this};

  const std::int64_t t0 = core::monotonic_ns();
  auto since_start_s = [t0](std::int64_t t) { return static_cast<double>(t - t0) / 1e9; };
  PlanFollower follower(params_, cruise_speed_m_s_);
  ObstacleCellSettings cells;
  cells.increment_deg = params_.obstacle_increment_deg;
  cells.min_distance_m = params_.obstacle_min_distance_m;
  cells.planning_distance_m = planning_distance_m_;
  std::optional<vision::RegionGrid> grid;  // rebuilt only when the frame size changes

  const std::int64_t setpoint_period = period_ns(params_.setpoint_rate_hz);
  const std::int64_t heartbeat_period = period_ns(params_.heartbeat_rate_hz);
  const std::int64_t obstacle_period = period_ns(params_.obstacle_rate_hz);
  const auto stale_ns = static_cast<std::int64_t>(pipeline_.stale_timeout_ms * 1e6);
  const auto failsafe_ns = static_cast<std::int64_t>(pipeline_.failsafe_timeout_ms * 1e6);
  const auto link_timeout_ns = static_cast<std::int64_t>(params_.link_timeout_s * 1e9);
  const auto history_ns = static_cast<std::int64_t>(params_.pose_history_s * 1e9);

  std::int64_t next_setpoint = t0, next_heartbeat = t0, next_obstacle = t0 + obstacle_period;
  std::int64_t last_plan_ns = t0, next_engage = t0 + kEngageAfterNs;
  bool had_plan = false, have_frame = false, engaged_prev = false;
  int link_prev = 0;  // 0 never, 1 ok, 2 lost
  pipeline::PlanMessage frame;  // the newest plan: its free set feeds OBSTACLE_DISTANCE
  std::uint64_t last_seq = 0;
  bool has_seq = false;

  auto event = [&](EventRecord::Kind kind, std::uint64_t seq, const Pose& p, std::int64_t now) {
    if (telemetry == nullptr) return;
    EventRecord e;
    e.kind = kind;
    e.t_s = since_start_s(now);
    e.seq = seq;
    e.region = follower.region();
    e.p_m = {p.p_world_m.x(), p.p_world_m.y(), p.p_world_m.z()};
    telemetry->emit(e);
  };

  auto send_setpoint = [&](const Pose& pose, bool engaged, bool fresh, std::int64_t now, bool never) {
    mavlink::SetPositionTargetLocalNed sp = never ? follower.stop_setpoint() : follower.setpoint(pose, engaged);
    sp.time_boot_ms = static_cast<std::uint32_t>((now - t0) / 1'000'000);
    send(sp);
    const bool hold = never || follower.holding(engaged);
    ++report_.setpoints_sent;
    if (hold) ++report_.hold_setpoints_sent;
    progress_setpoints_.store(report_.setpoints_sent, std::memory_order_relaxed);
    if (telemetry != nullptr) {
      pipeline::SetpointRecord r;
      r.t_s = since_start_s(now);
      r.has_plan = has_seq;
      r.plan_seq = last_seq;
      r.fresh_plan = fresh;
      r.hold = hold;
      r.type_mask = sp.type_mask;
      r.p_ned_m = {sp.x, sp.y, sp.z};
      r.v_ned_m_s = {sp.vx, sp.vy, sp.vz};
      r.yaw_rad = sp.yaw;
      r.region = follower.region();
      r.mode = follower.mode();
      telemetry->emit(r);
    }
  };

  for (;;) {
    std::int64_t now = core::monotonic_ns();
    std::int64_t due = std::min(next_setpoint, next_heartbeat);
    if (obstacle_period > 0 && have_frame) due = std::min(due, next_obstacle);
    const std::int64_t wait_ns = std::clamp<std::int64_t>(due - now, 0, kMaxWaitNs);
    pipeline::PlanMessage m;
    const bool got = inbox.wait_newest(m, std::chrono::nanoseconds(wait_ns));
    const bool stopping = inbox.ended() || inbox.aborted();
    {
      std::lock_guard lock(mutex_);
      if (!receive_error_.empty()) throw std::runtime_error("MAVLink link " + url_ + ": " + receive_error_);
    }
    now = core::monotonic_ns();
    const AutopilotStatus st = status();
    const int link = !st.has_state ? 0 : (now - st.state_ns <= link_timeout_ns ? 1 : 2);
    const bool link_ok = link == 1;
    const Pose& pose = st.pose;
    if (link != link_prev) {
      if (link == 2) {
        ++report_.link_losses;
        follower.mark_stale(pose);  // a plan after the link returns starts from where the vehicle is
        event(EventRecord::Kind::kLinkLost, last_seq, pose, now);
      } else if (link == 1 && link_prev == 2) {
        event(EventRecord::Kind::kLinkOk, last_seq, pose, now);
      }
      link_prev = link;
      progress_link_.store(link, std::memory_order_relaxed);
    }
    const bool following = st.armed && st.engaged;
    if (following != engaged_prev && st.heard) {
      event(following ? EventRecord::Kind::kEngaged : EventRecord::Kind::kDisengaged, last_seq, pose, now);
      engaged_prev = following;
      progress_engaged_.store(following, std::memory_order_relaxed);
    }
    const bool engaged = following && link_ok;

    if (got) {
      ++plans_received_;
      frame = m;
      have_frame = true;
      last_seq = m.seq;
      has_seq = true;
      last_plan_ns = now;
      had_plan = true;
      if (!link_ok) {
        ++report_.plans_while_lost;
      } else {
        if (!following) ++report_.plans_not_engaged;
        // Where the vehicle was when the frame was captured: the sender's
        // stamp (Unix time) moved onto this host's monotonic clock, else the
        // frame's arrival.
        std::int64_t capture_ns = m.arrival_ns;
        if (m.has_capture_time) {
          const std::int64_t age_ns = core::realtime_ns() - m.capture_unix_ns;
          if (age_ns >= 0 && age_ns <= history_ns) capture_ns = now - age_ns;
        }
        bool clamped = false;
        Pose at_capture;
        {
          std::lock_guard lock(mutex_);
          at_capture = history_.at(capture_ns, &clamped);
        }
        if (clamped) ++report_.capture_pose_clamped;
        switch (follower.apply(m, at_capture, pose)) {
          case PlanFollower::Change::kReplan: event(EventRecord::Kind::kReplan, m.seq, pose, now); break;
          case PlanFollower::Change::kHold: event(EventRecord::Kind::kHold, m.seq, pose, now); break;
          case PlanFollower::Change::kEscape: event(EventRecord::Kind::kEscape, m.seq, pose, now); break;
          case PlanFollower::Change::kResumed: event(EventRecord::Kind::kResumed, m.seq, pose, now); break;
          case PlanFollower::Change::kNone: break;
        }
      }
      send_setpoint(pose, engaged, true, now, link == 0);
      report_.arrival_to_setpoint.record_ns(core::monotonic_ns() - m.arrival_ns);
      next_setpoint = now + setpoint_period;
    } else if (had_plan && now - last_plan_ns > failsafe_ns && follower.mode() != FlightMode::kFailsafe) {
      follower.mark_failsafe(pose);
      ++failsafes_;
      event(EventRecord::Kind::kFailsafe, last_seq, pose, now);
    } else if (had_plan && now - last_plan_ns > stale_ns && follower.mode() != FlightMode::kStale &&
               follower.mode() != FlightMode::kFailsafe) {
      follower.mark_stale(pose);
      ++stale_periods_;
      event(EventRecord::Kind::kStale, last_seq, pose, now);
    }
    if (now >= next_setpoint) {
      send_setpoint(pose, engaged, false, now, link == 0);
      next_setpoint += setpoint_period;
      if (next_setpoint <= now) next_setpoint = now + setpoint_period;
    }
    if (now >= next_heartbeat) {
      mavlink::Heartbeat hb;
      hb.type = mav::kTypeOnboardController;
      hb.autopilot = mav::kAutopilotInvalid;
      hb.system_status = mav::kStateActive;
      send(hb);
      ++report_.heartbeats_sent;
      next_heartbeat += heartbeat_period;
      if (next_heartbeat <= now) next_heartbeat = now + heartbeat_period;
    }
    if (obstacle_period > 0 && have_frame && now >= next_obstacle) {
      if (!grid || grid->width_px() != frame.width_px || grid->height_px() != frame.height_px) {
        grid.emplace(frame.width_px, frame.height_px, grid_rows_, grid_cols_);
      }
      const plan::CameraModel camera(camera_, frame.width_px, frame.height_px);
      const mavlink::ObstacleDistance od = obstacle_distance(
          *grid, camera, frame.free_bits.data(), frame.region_count, cells,
          static_cast<std::uint64_t>((now - t0) / 1000));
      send(od);
      ++report_.obstacle_messages_sent;
      next_obstacle += obstacle_period;
      if (next_obstacle <= now) next_obstacle = now + obstacle_period;
    }
    if (params_.engage && st.heard && link_ok && !following && now >= next_engage) {
      mavlink::CommandLong c;
      c.target_system = static_cast<std::uint8_t>(params_.target_system);
      c.target_component = static_cast<std::uint8_t>(params_.target_component);
      if (!st.armed) {
        c.command = mav::kCmdComponentArmDisarm;
        c.param1 = 1.0f;
      } else {
        c.command = mav::kCmdDoSetMode;
        c.param1 = static_cast<float>(mav::kModeFlagCustomModeEnabled);
        c.param2 = st.autopilot == mav::kAutopilotArdupilotMega ? static_cast<float>(mav::kCopterModeGuided)
                                                               : static_cast<float>(mav::kPx4MainModeOffboard);
      }
      send(c);
      ++report_.commands_sent;
      next_engage = now + kEngageRetryNs;
    }
    final_pose_ = pose;
    if (stopping) break;
  }
  plans_superseded_ = inbox.superseded();
  replans_ = follower.replans();
  escapes_ = follower.escapes();
  final_mode_ = pipeline::to_string(follower.mode());
  final_region_ = follower.region();
  final_link_ = link_prev == 0 ? "never" : (link_prev == 1 ? "ok" : "lost");
}

void MavlinkVehicle::report(pipeline::ControlStats& out) const {
  out = pipeline::ControlStats{};
  out.plans_received = plans_received_;
  out.plans_superseded = plans_superseded_;
  out.stale_periods = stale_periods_;
  out.failsafe_activations = failsafes_;
  out.replans = replans_;
  out.escapes = escapes_;
  out.final_mode = final_mode_;
  out.final_region = final_region_;
  out.scheduling = realtime_;
  out.final_state.vec.segment<3>(dynamics::State::kPosition) = final_pose_.p_world_m;
  out.final_state.vec.segment<3>(dynamics::State::kVelocity) = final_pose_.v_world_m_s;
  out.final_state.vec.segment<3>(dynamics::State::kEuler) = final_pose_.euler_rad;
  pipeline::VehicleLinkReport l = report_;
  l.present = true;
  l.url = url_;
  std::lock_guard lock(mutex_);
  l.autopilot = status_.heard ? autopilot_name(status_.autopilot) : "";
  l.final_autopilot_mode = status_.heard ? autopilot_mode_name(status_.autopilot, status_.custom_mode) : "";
  l.final_state = final_link_;
  l.heartbeats_received = heartbeats_received_;
  l.states_received = states_received_;
  l.command_acks = status_.acks;
  l.foreign_frames = foreign_frames_;
  l.ignored_frames = ignored_frames_;
  l.max_state_gap_s = max_state_gap_s_;
  const mavlink::ParserStats& p = parser_stats_;
  l.rx_bytes = p.bytes;
  l.rx_frames = p.frames;
  l.rx_garbage_bytes = p.garbage_bytes;
  l.rx_bad_crc = p.bad_crc;
  l.rx_unknown_id = p.unknown_id;
  l.rx_truncated = p.truncated;
  l.rx_v1_frames = p.v1_frames;
  l.rx_signed_dropped = p.signed_dropped;
  l.rx_bad_signature = p.bad_signature;
  l.rx_replayed = p.replayed;
  l.rx_unsigned_dropped = p.unsigned_dropped;
  l.rx_unknown_incompat = p.unknown_incompat;
  l.rx_sequence_gaps = p.sequence_gaps;
  l.signing = signer_ != nullptr;
  l.signing_link_id = params_.link_id;
  l.unsigned_heartbeats = unsigned_heartbeats_;
  const mavlink::SigningStats& g = signing_stats_;
  l.signing_accepted = g.accepted;
  l.signing_bad_signature = g.bad_signature;
  l.signing_replayed = g.replayed;
  l.signing_stale_new_stream = g.stale_new_stream;
  l.signing_streams_full = g.streams_full;
  l.signing_unsigned_accepted = g.unsigned_accepted;
  l.signing_unsigned_rejected = g.unsigned_rejected;
  out.link = l;
}

}  // namespace tgboa::autopilot
