#pragma once
// Settings of the threaded pipeline: buffers, the control thread, replanning
// and telemetry. Defaults aim at a 640x480, 90 fps stream on a 2-core machine.

#include "tgboa/core/params.hpp"

namespace tgboa::pipeline {

struct PipelineParams {
  int pool_frames = 8;
  int max_width_px = 1280;
  int max_height_px = 720;
  double control_rate_hz = 1000.0;
  int realtime_priority = 40;
  bool lock_memory = true;
  double stale_timeout_ms = 100.0;
  int replan_confirm_frames = 2;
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
              "SCHED_FIFO priority of the control thread where permitted; 0 keeps normal scheduling");
    v.flag("lock_memory", lock_memory, "mlockall(MCL_CURRENT | MCL_FUTURE) where permitted, so the loop never page-faults");
    v.real("stale_timeout_ms", stale_timeout_ms, {1.0, 60000.0}, "ms",
           "Live: no plan for this long -> the controller holds position and the state is reported stale");
    v.integer("replan_confirm_frames", replan_confirm_frames, {1, 1000}, "frames",
              "Consecutive frames the current target must be blocked before a new trajectory is started (hysteresis)");
    v.integer("mailbox_capacity", mailbox_capacity, {2, 4096}, "plans",
              "Plan -> control mailbox; the controller drains it every step and flies the newest plan");
    v.integer("telemetry_queue_capacity", telemetry_queue_capacity, {256, 1 << 22}, "records",
              "Preallocated telemetry queue; a record that finds it full is dropped and counted, never waited for");
    v.integer("control_record_every", control_record_every, {1, 100000}, "steps",
              "One controller telemetry record (CSV row) every this many control steps");
    v.real("progress_period_s", progress_period_s, {0.1, 3600.0}, "s", "Period of the progress line on stderr");
  }
  void validate() const {}
};

}  // namespace tgboa::pipeline
