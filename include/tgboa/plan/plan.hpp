#pragma once
// The planner's output for one frame: fly the straight trajectory to the
// chosen free region, or hold (hover in place) when no region is free.
// A fixed-size value: it is what the plan stage puts in the controller's
// mailbox.

#include "tgboa/plan/line_trajectory.hpp"

namespace tgboa::plan {

enum class PlanKind { kGo, kHold };

// Why a plan came out as it did; printed by the CLI and kept in telemetry.
enum class SelectionReason {
  kPolicy,          // lowest cost among free regions
  kForced,          // --select K and R_K was free
  kForcedBlocked,   // --select K but R_K was blocked: hold rather than fly into it
  kNoFreeRegion,    // every region blocked: hold
};

struct Plan {
  PlanKind kind = PlanKind::kHold;
  SelectionReason reason = SelectionReason::kNoFreeRegion;
  int selected_index = -1;  // region index (id - 1), -1 when holding
  double cost = 0.0;        // selector cost of the chosen region
  LineTrajectory trajectory;  // valid when kind == kGo

  [[nodiscard]] int selected_id() const noexcept { return selected_index + 1; }
};

[[nodiscard]] const char* to_string(SelectionReason reason) noexcept;

}  // namespace tgboa::plan
