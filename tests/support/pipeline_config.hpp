#pragma once
// The settings every threaded-pipeline test starts from: normal scheduling
// and no mlockall (tests share the machine), buffers reserved for 640x480,
// the JSONL and the controller CSV in `dir`, no progress lines.

#include <string>

#include "tgboa/pipeline/pipeline.hpp"

namespace tgboa::testing {

[[nodiscard]] inline pipeline::PipelineConfig pipeline_test_config(const std::string& dir, bool lock_step) {
  pipeline::PipelineConfig c;
  c.pipeline.realtime_priority = 0;
  c.pipeline.lock_memory = false;
  c.pipeline.max_width_px = 640;
  c.pipeline.max_height_px = 480;
  c.telemetry.jsonl_path = dir + "/frames.jsonl";
  c.telemetry.control_csv_path = dir + "/control.csv";
  c.telemetry.progress = false;
  c.lock_step = lock_step;
  return c;
}

}  // namespace tgboa::testing
