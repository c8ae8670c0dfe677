#pragma once
// The vehicle port (pipeline/vehicle.hpp) over MAVLink 2: tgboa as a
// companion computer's avoidance process, telling a real autopilot (PX4 in
// OFFBOARD, ArduPilot in GUIDED) where to go. docs/mavlink.md is the user's
// guide; this header is the contract.
//
// In: the vehicle state the autopilot reports (LOCAL_POSITION_NED with
// ATTITUDE, or ODOMETRY), converted once to the pipeline's FLU frames
// (frames.hpp), published on the feedback edge (so the plan thread aims at
// the goal from the measured pose) and kept in a short pose history; its
// HEARTBEAT (type, autopilot, armed, mode). Frames from any other system or
// component are counted and ignored.
//
// Out: HEARTBEAT (MAV_TYPE_ONBOARD_CONTROLLER, MAV_AUTOPILOT_INVALID) at
// heartbeat_rate_hz; SET_POSITION_TARGET_LOCAL_NED streamed from the start
// at setpoint_rate_hz and also at once for every new plan (PlanFollower);
// OBSTACLE_DISTANCE of the newest frame at obstacle_rate_hz.
//
// Failsafes (each an event in the JSONL and the summary):
// - camera stale (no plan for pipeline.stale_timeout_ms) -> hold where the
//   vehicle is, then "failsafe" after failsafe_timeout_ms (still a hold:
//   landing is the autopilot's own failsafe, COM_OBL_RC_ACT / FS_OPTIONS);
// - no vehicle state for link_timeout_s -> vehicle_link lost: no new motion,
//   hold setpoints at the last known pose keep streaming;
// - not in OFFBOARD/GUIDED, or not armed -> hold setpoints at the reported
//   pose (PX4 only enters OFFBOARD while it already receives setpoints).
// The link never arms or switches mode by itself unless mavlink.engage.
//
// Signing (mavlink.key_file set; docs/mavlink.md): the key is read at
// construction (core::ConfigError, before anything is sent), every frame
// sent is signed by one Signer (link id mavlink.link_id) that the send
// thread and the receive thread's SigningVerifier share (its timestamp is
// one atomic), and only frames signed with the key and newer than their
// stream's last are delivered. An unsigned HEARTBEAT, let through only with
// mavlink.accept_unsigned_heartbeat, shows that the autopilot is there
// (AutopilotStatus::present) and changes nothing that is believed: not its
// mode, its arming, or whether it was heard.
//
// Threading: construct, report() and describe() on the main thread; fly()
// on the control stage's thread, which alone sends; fly() starts and joins
// the link's receive thread, which alone parses and publishes the state;
// progress_note() and feedback() from any thread. Nothing allocates per
// frame or per message after fly() started.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "tgboa/autopilot/mavlink_params.hpp"
#include "tgboa/autopilot/plan_follower.hpp"
#include "tgboa/autopilot/pose_history.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/mavlink/signing.hpp"
#include "tgboa/pipeline/pipeline.hpp"
#include "tgboa/pipeline/realtime.hpp"
#include "tgboa/pipeline/vehicle.hpp"

namespace tgboa::autopilot {

class MavlinkVehicle final : public pipeline::Vehicle {
 public:
  // link: opened by the caller (so a bad URL fails before anything starts).
  // config: the run's camera, vision grid, plan distance, reference speed
  // and the pipeline's stale/failsafe timeouts. Throws core::ConfigError
  // ("mavlink.key_file") for a key file that cannot be used.
  MavlinkVehicle(std::unique_ptr<mavlink::Link> link, std::string url, const MavlinkParams& params,
                 const pipeline::PipelineConfig& config);
  ~MavlinkVehicle() override;

  void fly(pipeline::PlanInbox& inbox, pipeline::TelemetryWriter::Producer* telemetry) override;
  void report(pipeline::ControlStats& stats) const override;
  [[nodiscard]] std::string describe() const override;
  [[nodiscard]] std::string progress_note() const override;
  // Any thread: the attitude in the state history at t_ns (interpolated;
  // the oldest or newest state outside it), the latest feedback before any
  // state came.
  [[nodiscard]] Eigen::Vector2d roll_pitch_at(std::int64_t t_ns) const override;

  // What the autopilot last said of itself (receive thread writes; any thread reads).
  struct AutopilotStatus {
    bool heard = false;        // a believed HEARTBEAT came from the target (signed, when signing)
    bool present = false;      // any HEARTBEAT from the target, believed or not (unsigned while signing)
    std::uint8_t autopilot = 0;
    std::uint8_t type = 0;
    std::uint8_t base_mode = 0;
    std::uint32_t custom_mode = 0;
    bool armed = false;
    bool engaged = false;      // in the mode that follows setpoints (OFFBOARD / GUIDED)
    bool has_state = false;
    Pose pose;                 // newest state, FLU
    std::int64_t state_ns = 0; // CLOCK_MONOTONIC of the newest state
    std::uint64_t acks = 0;
    std::uint16_t last_ack_command = 0;
    std::uint8_t last_ack_result = 0;
  };
  [[nodiscard]] AutopilotStatus status() const;

 private:
  void receive_loop();
  void handle(const mavlink::Frame& f, std::int64_t now_ns);
  void send_frame(const std::array<std::uint8_t, mavlink::kMaxFrameLength>& buf, std::size_t n);
  template <class M>
  void send(const M& m);

  std::unique_ptr<mavlink::Link> link_;
  std::string url_;
  MavlinkParams params_;
  pipeline::PipelineParams pipeline_;
  plan::CameraParams camera_;
  int grid_rows_;
  int grid_cols_;
  double planning_distance_m_;
  double cruise_speed_m_s_;

  // Signing (empty without mavlink.key_file): the signer is used by both
  // threads (atomic timestamp), the verifier by the receive thread only.
  std::unique_ptr<mavlink::Signer> signer_;
  std::unique_ptr<mavlink::SigningVerifier> verifier_;
  mavlink::Encoder encoder_;  // the vehicle thread's
  mavlink::Parser parser_;    // the receive thread's

  mutable std::mutex mutex_;  // guards status_, history_, the parser and signing counters copies
  AutopilotStatus status_;
  PoseHistory history_;
  mavlink::ParserStats parser_stats_;
  mavlink::SigningStats signing_stats_;
  std::uint64_t unsigned_heartbeats_ = 0;  // let through (accept_unsigned_heartbeat), not believed
  std::uint64_t foreign_frames_ = 0;
  std::uint64_t ignored_frames_ = 0;
  std::uint64_t heartbeats_received_ = 0;
  std::uint64_t states_received_ = 0;
  double max_state_gap_s_ = 0.0;
  std::string receive_error_;

  std::atomic<bool> stop_receiving_{false};
  std::thread receiver_;

  pipeline::VehicleLinkReport report_;
  std::uint64_t plans_received_ = 0, plans_superseded_ = 0, stale_periods_ = 0, failsafes_ = 0;
  std::uint64_t replans_ = 0, escapes_ = 0;
  std::string final_mode_ = "waiting";
  std::string final_link_ = "never";  // the link's state when fly() returned
  int final_region_ = 0;
  Pose final_pose_;
  pipeline::RealtimeScheduling realtime_;  // what fly() was granted

  // For progress_note() (any thread).
  std::atomic<int> progress_link_{0};  // 0 never, 1 ok, 2 lost
  std::atomic<bool> progress_engaged_{false};
  std::atomic<std::uint64_t> progress_setpoints_{0};
};

// Human names of an autopilot's HEARTBEAT: "PX4", "ArduPilot", ... and its
// mode ("OFFBOARD", "POSCTL", "GUIDED", "custom 0x...").
[[nodiscard]] std::string autopilot_name(std::uint8_t autopilot);
[[nodiscard]] std::string autopilot_mode_name(std::uint8_t autopilot, std::uint32_t custom_mode);
// Whether a HEARTBEAT says the autopilot follows external setpoints.
[[nodiscard]] bool follows_setpoints(std::uint8_t autopilot, std::uint32_t custom_mode) noexcept;

}  // namespace tgboa::autopilot
