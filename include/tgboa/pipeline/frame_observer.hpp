#pragma once
// An in-process reader of the per-frame records (the JSONL's lines as
// values), a part of the pipeline graph: tgboa bench collects its latencies
// with one instead of reading its own JSONL back; the ground-station view
// (view/ground_view.hpp) takes the pixels too, to annotate and stream them.
//
// Threading: both hooks are called on the plan thread, once per decided
// frame in frame order: on_frame_image() first, while the frame's slot is
// still held (so `gray` is valid only during the call: the slot goes back
// to the pool right after it), then on_frame(), right after the record was
// queued for telemetry and the slot was released. Both are on the hot path:
// they must not block and should not allocate in steady state (reserve up
// front); a time spent in on_frame_image() also keeps the slot from the
// ingest stage, so copy at most, never encode there. Either may throw: the
// run then fails with stage "plan".

#include "tgboa/core/gray_view.hpp"
#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::pipeline {

class FrameObserver {
 public:
  virtual ~FrameObserver() = default;
  // Default: the pixels are not wanted (most observers read records only).
  virtual void on_frame_image(const FrameRecord& record, const core::GrayView& gray) {
    (void)record;
    (void)gray;
  }
  virtual void on_frame(const FrameRecord& record) = 0;
};

}  // namespace tgboa::pipeline
