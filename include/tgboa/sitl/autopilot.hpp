#pragma once
// The simulated autopilot of `tgboa sitl`: what PX4 SITL is to an offboard
// computer, built from the paper's parts. MAVLink frames in (setpoints,
// commands), MAVLink frames out (heartbeat, position, attitude, odometry,
// command acks), and in between the Newton-Euler model flown at 1 kHz by the
// PI-like backstepping controller, whose reference is shaped from the
// setpoint (docs/sitl.md):
//   - velocity setpoint (type mask 3527 family): the reference velocity
//     moves towards it at most max_acceleration_m_s2, the reference position
//     is its integral, kept within leash_m of the vehicle;
//   - position setpoint (3576 family): the same shaping, aiming the
//     reference velocity at the target at min(position_speed_m_s,
//     position_gain_per_s x distance);
//   - hold (POSCTL, or OFFBOARD lost): a zero velocity setpoint, so the
//     vehicle brakes and holds where it stopped;
//   - yaw: towards the setpoint's yaw at a bounded rate, or at its yaw rate;
//     held when the mask ignores both.
//
// Modes as PX4 (simplified): armed and hovering at the start pose in POSCTL
// from t = 0 (the worlds start in the air, so there is no take-off);
// setpoints are taken always but flown only in OFFBOARD; OFFBOARD is entered
// by MAV_CMD_DO_SET_MODE (refused unless a setpoint arrived within
// offboard_entry_window_s) or, with auto_offboard, by itself; no setpoint for
// offboard_loss_s leaves OFFBOARD for POSCTL.
//
// Frames: MAVLink's NED/FRD at the edge, FLU inside, converted only through
// tgboa/autopilot/frames.hpp.
//
// A plain single-threaded class, apart from the threads that time it
// (sitl_runner.cpp): construct at start-up, then call handle(), step() and
// the accessors from one thread (the physics thread). handle() and step()
// do not allocate, lock or throw; every frame they emit goes to the
// MessageSink during the call.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "tgboa/control/backstepping_controller.hpp"
#include "tgboa/control/controller_params.hpp"
#include "tgboa/control/tracking_reference.hpp"
#include "tgboa/dynamics/quadrotor_model.hpp"
#include "tgboa/dynamics/simulation_params.hpp"
#include "tgboa/dynamics/vehicle_params.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/sitl/autopilot_params.hpp"

namespace tgboa::sitl {

// Where the autopilot's encoded frames go (a link, a test's parser). Called
// on the autopilot's thread, inside handle() and step(); must not block.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void send(const std::uint8_t* frame, std::size_t length) noexcept = 0;
};

// PX4's main modes this autopilot flies (custom_mode = main mode << 16).
enum class Mode : std::uint8_t { kPosctl, kOffboard };
[[nodiscard]] const char* to_string(Mode mode) noexcept;

// What the autopilot did with its input and output; monotonic counters.
struct AutopilotCounters {
  std::uint64_t velocity_setpoints = 0;   // accepted (in any mode)
  std::uint64_t position_setpoints = 0;   // accepted (in any mode)
  std::uint64_t rejected_setpoints = 0;   // unsupported frame or type mask, non-finite field
  std::uint64_t commands = 0;             // COMMAND_LONG addressed to us
  std::array<std::uint64_t, 5> command_results{};  // by MAV_RESULT 0..4 (accepted .. failed)
  std::uint64_t offboard_entries = 0;     // by command or auto_offboard
  std::uint64_t auto_offboard_entries = 0;
  std::uint64_t offboard_losses = 0;      // OFFBOARD left for want of setpoints
  std::uint64_t frames_for_other_systems = 0;  // target_system/component neither ours nor 0
  std::uint64_t frames_ignored = 0;       // messages this autopilot does not act on (peer heartbeats, ...)
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t positions_sent = 0;
  std::uint64_t attitudes_sent = 0;
  std::uint64_t odometry_sent = 0;
  std::uint64_t acks_sent = 0;
  std::uint64_t steps = 0;
};

class Autopilot {
 public:
  struct Config {
    dynamics::VehicleParams vehicle;          // what the controller believes and (mass scaled) what is flown
    dynamics::SimulationParams simulation;    // step, substeps, wind, mass scale
    control::ControllerParams control;
    AutopilotParams autopilot;
    Eigen::Vector3d start_world_m = Eigen::Vector3d::Zero();  // hovering here at t = 0 (FLU)
    double start_yaw_rad = 0.0;                               // FLU yaw (0: facing north)
    // Signs every frame the autopilot emits (nullptr: unsigned). Must
    // outlive the autopilot; it may be shared with the receiving thread's
    // SigningVerifier (its timestamp is atomic). Verifying what comes in is
    // the parser's job: handle() gets only what the verifier let through.
    mavlink::Signer* signer = nullptr;
  };

  // sink must outlive the autopilot. Throws core::ConfigError for bad settings.
  Autopilot(const Config& config, MessageSink& sink);

  // A received frame, acted on at the current simulated time if it is
  // addressed to this system (or broadcast); a COMMAND_LONG is answered with
  // a COMMAND_ACK at once.
  void handle(const mavlink::Frame& frame) noexcept;

  // Emits the telemetry due at the current time, then advances one step_s:
  // modes (offboard loss, auto offboard), reference, controller, model.
  void step() noexcept;

  [[nodiscard]] double time_s() const noexcept { return static_cast<double>(steps_) * step_s_; }
  [[nodiscard]] double step_s() const noexcept { return step_s_; }
  [[nodiscard]] Mode mode() const noexcept { return mode_; }
  [[nodiscard]] bool armed() const noexcept { return armed_; }
  [[nodiscard]] const dynamics::State& state() const noexcept { return model_.state(); }
  [[nodiscard]] bool diverged() const noexcept { return model_.diverged(); }
  [[nodiscard]] const control::TrackingReference& reference() const noexcept { return reference_; }
  [[nodiscard]] const AutopilotCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const AutopilotParams& params() const noexcept { return params_; }
  // PX4's custom_mode of the heartbeat for the current mode.
  [[nodiscard]] std::uint32_t custom_mode() const noexcept;

 private:
  enum class Target : std::uint8_t { kHold, kVelocity, kPosition };
  enum class YawTarget : std::uint8_t { kHold, kAngle, kRate };
  struct Setpoint {
    Target target = Target::kHold;
    Eigen::Vector3d value_world = Eigen::Vector3d::Zero();  // m/s or m, FLU
    YawTarget yaw = YawTarget::kHold;
    double yaw_rad = 0.0;       // FLU
    double yaw_rate_rad_s = 0.0;  // FLU
  };

  void on_setpoint(const mavlink::Frame& frame) noexcept;
  void on_command(const mavlink::Frame& frame) noexcept;
  [[nodiscard]] std::uint8_t set_mode(float base_mode, float main_mode) noexcept;
  [[nodiscard]] bool setpoints_fresh(double window_s) const noexcept;
  void enter_offboard(bool automatic) noexcept;
  void supervise() noexcept;
  void update_reference() noexcept;
  void emit_due() noexcept;
  void emit_heartbeat() noexcept;
  void emit_position() noexcept;
  void emit_attitude() noexcept;
  void emit_odometry() noexcept;
  template <class M>
  void send(const M& message) noexcept;
  [[nodiscard]] bool due(double rate_hz, std::int64_t& last_count) const noexcept;
  [[nodiscard]] bool addressed(std::uint8_t target_system, std::uint8_t target_component) const noexcept;

  AutopilotParams params_;
  control::ControllerParams control_params_;
  dynamics::SimulationParams simulation_;
  double step_s_;
  dynamics::QuadrotorModel model_;
  control::BacksteppingController controller_;
  MessageSink* sink_;
  mavlink::Encoder encoder_;
  std::array<std::uint8_t, mavlink::kMaxFrameLength> out_{};

  long long steps_ = 0;
  Mode mode_ = Mode::kPosctl;
  bool armed_ = true;
  bool posctl_commanded_ = false;  // an explicit POSCTL disables auto_offboard
  bool saturated_ = false;

  Setpoint setpoint_;              // the newest accepted one
  bool has_setpoint_ = false;
  double last_setpoint_s_ = 0.0;
  double stream_start_s_ = 0.0;    // first setpoint after a gap longer than the entry window

  control::TrackingReference reference_;

  std::int64_t heartbeat_count_ = -1;
  std::int64_t position_count_ = -1;
  std::int64_t attitude_count_ = -1;
  std::int64_t odometry_count_ = -1;

  AutopilotCounters counters_;
};

}  // namespace tgboa::sitl
