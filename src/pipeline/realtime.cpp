#include "tgboa/pipeline/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace tgboa::pipeline {

RealtimeScheduling enter_realtime(const PipelineParams& params) {
  RealtimeScheduling r;
  if (params.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.note += std::string("mlockall not permitted (") + std::strerror(errno) + ")";
    }
  }
  if (params.realtime_priority > 0) {
    sched_param sp{};
    sp.sched_priority = params.realtime_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      r.sched_fifo = true;
    } else {
      r.note += std::string(r.note.empty() ? "" : "; ") + "SCHED_FIFO not permitted (" + std::strerror(rc) + ")";
    }
  }
  return r;
}

}  // namespace tgboa::pipeline
