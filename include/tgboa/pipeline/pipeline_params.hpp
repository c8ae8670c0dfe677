#pragma once
// Settings of the threaded pipeline: buffers, the control thread, replanning
// and telemetry. Defaults aim at a 640x480, 90 fps stream on a 2-core machine.

#include <array>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/params.hpp"

namespace tgboa::pipeline {

// When the flown trajectory is replaced (ReplanPolicy).
enum class ReplanMode {
  kBlocked,  // Figure 12: keep the flown region while it is free
  kBetter,   // also switch when the selector (goal angle, clearance, hysteresis) prefers another region
};
inline constexpr std::array<core::Choice<ReplanMode>, 2> kReplanModeChoices{{
    {"blocked", ReplanMode::kBlocked},
    {"better", ReplanMode::kBetter},
}};

// What the controller does when the video link stays silent past failsafe_timeout_ms.
enum class FailsafeAction {
  kHold,  // keep hovering where the link was lost; resume when plans return
  kLand,  // descend vertically to z = 0 at land_speed_m_s and stay there (later plans are ignored)
};
inline constexpr std::array<core::Choice<FailsafeAction>, 2> kFailsafeChoices{{
    {"hold", FailsafeAction::kHold},
    {"land", FailsafeAction::kLand},
}};

struct PipelineParams {
  int pool_frames = 8;
  int max_width_px = 1280;
  int max_height_px = 720;
  double control_rate_hz = 1000.0;
  int realtime_priority = 40;
  int lock_step_stage_nice = 10;
  bool lock_memory = true;
  double stale_timeout_ms = 100.0;
  int replan_confirm_frames = 2;
  ReplanMode replan = ReplanMode::kBlocked;
  double better_dwell_s = 2.0;
  double escape_after_s = 0.0;
  double escape_climb_m = 1.5;
  double escape_backoff_m = 1.0;
  double min_altitude_m = 0.5;
  double final_approach_m = 4.0;
  double failsafe_timeout_ms = 1000.0;
  FailsafeAction failsafe = FailsafeAction::kHold;
  double land_speed_m_s = 0.5;
  int mailbox_capacity = 16;
  int telemetry_queue_capacity = 16384;
  int control_record_every = 10;
  double progress_period_s = 5.0;

  template <class V>
  void visit(V& v) {
    v.integer("pool_frames", pool_frames, {3, 256}, "frames",
              "Preallocated frame slots shared by all stages; a live frame that finds none free is dropped and counted");
    v.integer("max_width_px", max_width_px, {16, 8192}, "px", "Frame buffers are reserved for frames up to this width");
    v.integer("max_height_px", max_height_px, {16, 8192}, "px", "Frame buffers are reserved for frames up to this height");
    v.real("control_rate_hz", control_rate_hz, {50.0, 10000.0}, "Hz", "Controller and physics rate (paper model: 1 kHz)");
    v.integer("realtime_priority", realtime_priority, {0, 99}, "",
              "SCHED_FIFO priority of the vehicle's loop where permitted (the simulated 1 kHz controller; with --mavlink the setpoint stream and its receive thread); 0 keeps normal scheduling");
    v.integer("lock_step_stage_nice", lock_step_stage_nice, {0, 19}, "",
              "Lock-step runs from a file or a simulated world (tgboa replay --fast, tgboa demo): nice value of the "
              "binarize, label, correlate and plan threads, so the decoder's threads run first when both want a "
              "core; 0 keeps normal scheduling");
    v.flag("lock_memory", lock_memory, "mlockall(MCL_CURRENT | MCL_FUTURE) where permitted, so the loop never page-faults");
    v.real("stale_timeout_ms", stale_timeout_ms, {1.0, 60000.0}, "ms",
           "Live: no plan for this long -> the controller holds position and the state is reported stale");
    v.integer("replan_confirm_frames", replan_confirm_frames, {1, 1000}, "frames",
              "Consecutive frames the current target must be blocked before a new trajectory is started (hysteresis)");
    v.choice("replan", replan, kReplanModeChoices,
             "blocked: a new trajectory only when the flown region is blocked (Figure 12); better: also when the "
             "selector has preferred another region for replan_confirm_frames frames (closed-loop flight to a goal)");
    v.real("better_dwell_s", better_dwell_s, {0.0, 3600.0}, "s",
           "replan better: a free flown region is kept at least this long (stream time) before a preferred one "
           "replaces it, so a climb or turn past an obstacle is not cut short when it leaves the view");
    v.real("escape_after_s", escape_after_s, {0.0, 3600.0}, "s",
           "No region free for this long (stream time) -> climb escape_climb_m and look again; 0 holds for ever");
    v.real("escape_climb_m", escape_climb_m, {0.1, 100.0}, "m", "Height gained by one escape climb");
    v.real("escape_backoff_m", escape_backoff_m, {0.0, 100.0}, "m",
           "Distance backed off (against the camera axis) during an escape climb, so the view widens");
    v.real("min_altitude_m", min_altitude_m, {-1e6, 1e6}, "m",
           "Flying to a goal (tgboa demo): regions whose vector would end below this altitude are not flown (the "
           "camera does not see the ground)");
    v.real("final_approach_m", final_approach_m, {0.0, 1000.0}, "m",
           "Flying to a goal: this near, and with the region it is seen in free (or just behind), fly straight to it");
    v.real("failsafe_timeout_ms", failsafe_timeout_ms, {1.0, 3.6e6}, "ms",
           "Live: no plan for this long (counted from the last plan, so after stale_timeout_ms) -> failsafe");
    v.choice("failsafe", failsafe, kFailsafeChoices,
             "hold: keep hovering and resume when plans return; land: descend to z = 0 and stay landed");
    v.real("land_speed_m_s", land_speed_m_s, {0.05, 5.0}, "m/s", "Average descent speed of the land failsafe");
    v.integer("mailbox_capacity", mailbox_capacity, {2, 4096}, "plans",
              "Plan -> control mailbox; the controller drains it every step and flies the newest plan");
    v.integer("telemetry_queue_capacity", telemetry_queue_capacity, {256, 1 << 22}, "records",
              "Preallocated telemetry queue; a record that finds it full is dropped and counted, never waited for");
    v.integer("control_record_every", control_record_every, {1, 100000}, "steps",
              "One controller telemetry record (CSV row) every this many control steps");
    v.real("progress_period_s", progress_period_s, {0.1, 3600.0}, "s", "Period of the progress line on stderr");
  }
  void validate() const {
    if (failsafe_timeout_ms < stale_timeout_ms) {
      throw core::ConfigError("pipeline.failsafe_timeout_ms", "must not be shorter than pipeline.stale_timeout_ms");
    }
  }
};

}  // namespace tgboa::pipeline
