#pragma once
// Real-time scheduling for a vehicle's own loop: the simulated vehicle's
// 1 kHz controller, the MAVLink vehicle's setpoint stream. Either misses a
// deadline the outside world holds it to (the physics' period; PX4 leaves
// OFFBOARD after 0.5 s without a setpoint) when a normal-priority thread
// shares its core with other work, a build or an encoder among them.
//
// Threading: call on the thread to be made real-time, before it starts any
// thread of its own (those inherit SCHED_FIFO, glibc's default).

#include <string>

#include "tgboa/pipeline/pipeline_params.hpp"

namespace tgboa::pipeline {

struct RealtimeScheduling {
  bool sched_fifo = false;     // the calling thread runs SCHED_FIFO at params.realtime_priority
  bool memory_locked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  std::string note;            // what was not permitted, and why; "" when all asked for was granted
};

// SCHED_FIFO at params.realtime_priority (0: not asked) and, with
// params.lock_memory, mlockall, each where the process is permitted; what is
// refused is reported, never thrown: the run goes on at normal priority.
[[nodiscard]] RealtimeScheduling enter_realtime(const PipelineParams& params);

}  // namespace tgboa::pipeline
