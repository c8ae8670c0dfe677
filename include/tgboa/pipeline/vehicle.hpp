#pragma once
// The vehicle port: the one interface the control stage flies. The plan
// thread puts the newest plan for every frame into a latest-value mailbox;
// the control stage's thread hands that mailbox (as a PlanInbox) to its
// Vehicle, which turns plans into motion and reports the vehicle's state on
// its VehicleFeedback (the feedback edge, vehicle_feedback.hpp), read by the
// plan thread (aiming at a goal) and by a closed-loop frame source.
//
// Implementations: SimulatedVehicle (simulated_vehicle.hpp: the 1 kHz
// PI-like backstepping controller on the Newton-Euler model, live or
// lock-step); a vehicle driving a real autopilot reports the pose the
// autopilot measures and sends it setpoints.
//
// Failure: fly() may throw; the pipeline keeps the first exception of any
// stage, stops the run and names the stage ("vehicle") in the summary.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/dynamics/state.hpp"
#include "tgboa/pipeline/plan_message.hpp"
#include "tgboa/pipeline/realtime.hpp"
#include "tgboa/pipeline/telemetry_writer.hpp"
#include "tgboa/pipeline/vehicle_feedback.hpp"

namespace tgboa::pipeline {

// What a vehicle that talks to a real autopilot reports of its link (the
// summary's "vehicle_link" section); absent for the simulated vehicle.
struct VehicleLinkReport {
  bool present = false;
  std::string url;
  std::string autopilot;       // "PX4", "ArduPilot", ... from its HEARTBEAT; "" when never heard
  std::string final_state;     // "never" (no state received), "ok", "lost"
  std::string final_autopilot_mode;  // e.g. "OFFBOARD", "POSCTL", "GUIDED"
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t setpoints_sent = 0;
  std::uint64_t hold_setpoints_sent = 0;   // of setpoints_sent: position hold (not engaged, stale, lost)
  std::uint64_t obstacle_messages_sent = 0;
  std::uint64_t commands_sent = 0;         // arm / mode (only with mavlink.engage)
  std::uint64_t command_acks = 0;
  std::uint64_t send_errors = 0;
  std::uint64_t heartbeats_received = 0;
  std::uint64_t states_received = 0;       // LOCAL_POSITION_NED, ATTITUDE, ODOMETRY accepted
  std::uint64_t foreign_frames = 0;        // from a system/component that is not the autopilot
  std::uint64_t ignored_frames = 0;        // from the autopilot, of a kind or frame tgboa does not use
  std::uint64_t link_losses = 0;           // times vehicle state stopped for link_timeout_s
  double max_state_gap_s = 0.0;            // longest silence of the vehicle state once it started
  std::uint64_t plans_while_lost = 0;      // plans not flown: no vehicle state
  std::uint64_t plans_not_engaged = 0;     // plans not flown: autopilot not in OFFBOARD/GUIDED
  std::uint64_t capture_pose_clamped = 0;  // capture time older than the pose history: its oldest pose used
  // Parser counters of the link (codec.hpp ParserStats).
  std::uint64_t rx_bytes = 0, rx_frames = 0, rx_garbage_bytes = 0, rx_bad_crc = 0, rx_unknown_id = 0,
                rx_truncated = 0, rx_v1_frames = 0, rx_signed_dropped = 0, rx_bad_signature = 0,
                rx_replayed = 0, rx_unsigned_dropped = 0, rx_unknown_incompat = 0, rx_sequence_gaps = 0;
  // MAVLink 2 signing (mavlink.key_file): whether the link signs and
  // verifies, and the verifier's counters (mavlink/signing.hpp SigningStats).
  bool signing = false;
  int signing_link_id = 0;
  std::uint64_t unsigned_heartbeats = 0;  // accepted unsigned (accept_unsigned_heartbeat), never believed
  std::uint64_t signing_accepted = 0, signing_bad_signature = 0, signing_replayed = 0,
                signing_stale_new_stream = 0, signing_streams_full = 0, signing_unsigned_accepted = 0,
                signing_unsigned_rejected = 0;
  // Frame arrival (CLOCK_MONOTONIC at the decoder) -> its plan's setpoint handed to the link.
  core::LatencyHistogram arrival_to_setpoint;
};

// What a vehicle reports of a run (the summary's "control" section).
struct ControlStats {
  core::LatencyHistogram wake_lateness;  // live only
  std::uint64_t overruns = 0;            // wake-ups later than one period
  std::uint64_t steps = 0;
  std::uint64_t plans_received = 0;
  std::uint64_t plans_superseded = 0;    // drained but replaced by a newer one in the same take
  std::uint64_t stale_periods = 0;
  std::uint64_t failsafe_activations = 0;
  std::uint64_t escapes = 0;
  bool landed_by_failsafe = false;
  std::uint64_t replans = 0;
  std::uint64_t saturated_steps = 0;
  double peak_tilt_rad = 0.0;
  double simulated_s = 0.0;
  RealtimeScheduling scheduling;  // what the vehicle's own loop was granted (live only)
  dynamics::State final_state;
  std::string final_mode;
  int final_region = 0;
  bool diverged = false;
  VehicleLinkReport link;
};

// The plan -> vehicle edge as the vehicle sees it: the mailbox and the
// run's stop flag. Vehicle (control) thread only; nothing allocates.
class PlanInbox {
 public:
  PlanInbox(core::SpscRing<PlanMessage>& mailbox, const std::atomic<bool>& abort) noexcept
      : mailbox_(mailbox), abort_(abort) {}

  // Live: takes every plan queued since the last call and keeps the newest in
  // `newest` (the others are counted as superseded). True when one was taken.
  // After the end-of-stream marker ended() is true and nothing more comes.
  bool take_newest(PlanMessage& newest) noexcept {
    bool fresh = false;
    PlanMessage m;
    while (!ended_ && mailbox_.try_pop(m)) {
      if (m.end_of_stream) {
        ended_ = true;
        break;
      }
      if (fresh) ++superseded_;
      newest = m;
      fresh = true;
      ++received_;
    }
    return fresh;
  }

  // Live, event-driven: waits up to timeout for a plan, then takes every
  // plan queued behind it and keeps the newest (the others are counted as
  // superseded). False on timeout, at the end of the stream or once aborted.
  template <class Rep, class Period>
  bool wait_newest(PlanMessage& newest, std::chrono::duration<Rep, Period> timeout) noexcept {
    if (!next(newest, timeout)) return false;
    PlanMessage later;
    if (take_newest(later)) {
      ++superseded_;  // the one next() took; take_newest counted the rest
      newest = later;
    }
    return true;
  }

  // Lock-step: the next plan in frame order, waiting up to timeout. False on
  // timeout, at the end of the stream (ended()) or once the run stops
  // (aborted(): a backlog of plans is not flown then).
  template <class Rep, class Period>
  bool next(PlanMessage& out, std::chrono::duration<Rep, Period> timeout) noexcept {
    if (ended_ || aborted() || !mailbox_.pop(out, timeout)) return false;
    if (out.end_of_stream) {
      ended_ = true;
      return false;
    }
    ++received_;
    return true;
  }

  // The plan stream ended: fly() should return.
  [[nodiscard]] bool ended() const noexcept { return ended_; }
  // The run is stopping (another stage failed, or it ended): fly() must return soon.
  [[nodiscard]] bool aborted() const noexcept { return abort_.load(std::memory_order_relaxed); }
  [[nodiscard]] std::uint64_t received() const noexcept { return received_; }
  [[nodiscard]] std::uint64_t superseded() const noexcept { return superseded_; }

 private:
  core::SpscRing<PlanMessage>& mailbox_;
  const std::atomic<bool>& abort_;
  bool ended_ = false;
  std::uint64_t received_ = 0;
  std::uint64_t superseded_ = 0;
};

class Vehicle {
 public:
  explicit Vehicle(const VehicleSnapshot& initial) : feedback_(initial) {}
  virtual ~Vehicle() = default;
  Vehicle(const Vehicle&) = delete;
  Vehicle& operator=(const Vehicle&) = delete;

  // The control stage's thread: flies the plans of `inbox` until it ended or
  // aborted, reporting the state on feedback(). telemetry may be null; it
  // takes ControlRecord and EventRecord values. May throw.
  virtual void fly(PlanInbox& inbox, TelemetryWriter::Producer* telemetry) = 0;

  // Main thread, after fly() returned (or when it never ran).
  virtual void report(ControlStats& stats) const = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
  // The telemetry writer's thread, once per progress line: a short status
  // ("vehicle_link ok OFFBOARD"); "" for none. Must be thread-safe.
  [[nodiscard]] virtual std::string progress_note() const { return {}; }

  // Any thread (the ingest stage's, for vision.horizon: attitude): the
  // vehicle's roll and pitch (rad, FLU) at t_ns (CLOCK_MONOTONIC), as well
  // as the vehicle knows them. This default is the latest state reported
  // on feedback(), whatever t_ns; a vehicle that keeps a history of its
  // states gives the one at t_ns. May throw std::system_error (a mutex).
  [[nodiscard]] virtual Eigen::Vector2d roll_pitch_at(std::int64_t t_ns) const {
    (void)t_ns;
    const VehicleSnapshot v = feedback_.latest();
    return {v.euler_rad.x(), v.euler_rad.y()};
  }

  // Any thread: the feedback edge.
  [[nodiscard]] VehicleFeedback& feedback() noexcept { return feedback_; }
  [[nodiscard]] const VehicleFeedback& feedback() const noexcept { return feedback_; }

 private:
  VehicleFeedback feedback_;
};

}  // namespace tgboa::pipeline
