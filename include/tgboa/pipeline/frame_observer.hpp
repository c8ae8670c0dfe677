#pragma once
// An in-process reader of the per-frame records (the JSONL's lines as
// values), a part of the pipeline graph: tgboa bench collects its latencies
// with one instead of reading its own JSONL back.
//
// Threading: on_frame() is called on the plan thread, once per decided frame
// in frame order, right after the record was queued for telemetry. It is on
// the hot path: it must not block and should not allocate in steady state
// (reserve up front). It may throw: the run then fails with stage "plan".

#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::pipeline {

class FrameObserver {
 public:
  virtual ~FrameObserver() = default;
  virtual void on_frame(const FrameRecord& record) = 0;
};

}  // namespace tgboa::pipeline
