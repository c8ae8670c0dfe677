#pragma once
// How a plan becomes a reference for the controller (paper section 3.1).
// The waypoint count and the hold time are plan::PlanParams.waypoint_count
// and hold_s; these settings choose between the paper's held points and a
// smooth, time-parametrised alternative, and the constant-speed cruise
// the closed-loop demo flies (replanned often, so it never stops between plans).

#include <array>

#include "tgboa/core/params.hpp"

namespace tgboa::plan {

enum class ReferenceMode {
  kSteps,   // the paper: each point P_c + (i/n) v held for hold_s, no feed-forward
  kSmooth,  // minimum-jerk moves between the same points, with velocity and acceleration feed-forward
  kCruise,  // the whole vector at a constant cruise speed, blended in from the current velocity (closed-loop flight)
};

inline constexpr std::array<core::Choice<ReferenceMode>, 3> kReferenceModeChoices{{
    {"steps", ReferenceMode::kSteps},
    {"smooth", ReferenceMode::kSmooth},
    {"cruise", ReferenceMode::kCruise},
}};

struct ReferenceParams {
  ReferenceMode mode = ReferenceMode::kSteps;
  double move_s = 3.0;
  double yaw_rad = 0.0;
  double cruise_speed_m_s = 2.0;
  double cruise_blend_s = 1.0;

  template <class V>
  void visit(V& v) {
    v.choice("mode", mode, kReferenceModeChoices,
             "steps: hold each waypoint (paper); smooth: minimum-jerk moves with velocity/acceleration feed-forward");
    v.real("move_s", move_s, {0.01, 3600.0}, "s",
           "smooth mode: duration of the minimum-jerk move to each waypoint, the rest of plan.hold_s holds it "
           "(capped at plan.hold_s)");
    v.real("cruise_speed_m_s", cruise_speed_m_s, {0.05, 20.0}, "m/s",
           "cruise mode: speed along the selected vector");
    v.real("cruise_blend_s", cruise_blend_s, {0.05, 30.0}, "s",
           "cruise mode: minimum-jerk blend from the current velocity to cruise speed, and from cruise speed to rest "
           "at the end of the vector");
    v.real("yaw_rad", yaw_rad, {-3.2, 3.2}, "rad", "Yaw reference psi_ref, constant (the paper keeps yaw at 0)");
  }
  void validate() const {}
};

}  // namespace tgboa::plan
