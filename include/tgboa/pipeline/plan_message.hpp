#pragma once
// What the plan thread puts in the controller's mailbox for every frame.

#include <cstdint>

#include "tgboa/plan/reference_plan.hpp"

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
};

}  // namespace tgboa::pipeline
