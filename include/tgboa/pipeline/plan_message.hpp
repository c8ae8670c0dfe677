#pragma once
// What the plan thread puts in the controller's mailbox for every frame.

#include <array>
#include <cstdint>

#include "tgboa/plan/reference_plan.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::pipeline {

struct PlanMessage {
  std::uint64_t seq = 0;
  std::int64_t pts_ns = 0;
  bool end_of_stream = false;  // the last message: the control thread stops after it
  int flown_region = 0;        // region id to fly (0: hold), after ReplanPolicy
  bool switched = false;       // the decision changed on this frame
  bool restart = false;        // start this trajectory now even if flown_region is unchanged (final approach)
  bool escape = false;         // no region free for escape_after_s: plan is the escape climb (flown_region 0)
  plan::ReferencePlan plan;    // trajectory to flown_region (body-frame offsets from the current position)
  // What the camera saw and when, for a vehicle that places the plan at the
  // frame's capture pose and tells the autopilot which directions are
  // blocked (the MAVLink vehicle); the simulated vehicle ignores them.
  std::int64_t arrival_ns = 0;       // CLOCK_MONOTONIC when the frame left the decoder
  bool has_capture_time = false;
  std::int64_t capture_unix_ns = 0;  // sender's capture time (RFC 6051)
  int width_px = 0;
  int height_px = 0;
  int region_count = 0;
  std::array<std::uint64_t, vision::kMaxRegions / 64> free_bits{};
};

}  // namespace tgboa::pipeline
