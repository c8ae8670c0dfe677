#pragma once
// The one loop that steps a flight::ClosedLoop off-line (as fast as it goes):
// `tgboa simulate`, the no-avoidance baseline of `tgboa demo`, the control
// tests. The real-time control thread (pipeline::ControlLoop) paces its own
// steps and does not use this.
//
//   flight::fly_for(loop, steps, [&](const flight::Step& s) { ...; return true; });
//   flight::fly_plans(loop, plans, steps, on_step);   // plans one after another
//
// on_step is called after every step, with the state before it and the
// step's result; it returns true to go on, false to stop after this step
// (or returns void: never stops). A step whose state became non-finite is
// passed to on_step too (s.result.status.finite == false), then the flight
// ends with FlyEnd::kDiverged.
//
// Single-threaded: the caller's thread, which owns `loop`. fly_for and
// fly_plans do not allocate, lock or throw (on_step may).

#include <cmath>
#include <cstddef>
#include <span>
#include <type_traits>
#include <utility>

#include "tgboa/dynamics/state.hpp"
#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/plan/reference_plan.hpp"

namespace tgboa::flight {

// One control step, as on_step sees it.
struct Step {
  long long index = 0;                          // 0, 1, ... within this fly_* call
  double t_s = 0.0;                             // loop time at the start of the step
  const dynamics::State* before = nullptr;      // the state at t_s
  const ClosedLoop::StepResult* result = nullptr;
  const ClosedLoop* loop = nullptr;             // after the step: loop->time_s() == t_s + step_s
  int plan_started = -1;                        // fly_plans: the plan started at t_s, or -1

  [[nodiscard]] double end_s() const noexcept { return loop->time_s(); }
  [[nodiscard]] bool finite() const noexcept { return result->status.finite; }
};

enum class FlyEnd {
  kSteps,     // all the steps asked for were flown
  kStopped,   // on_step returned false
  kDiverged,  // the state became non-finite (the last step passed to on_step)
};

struct Flown {
  long long steps = 0;  // steps taken
  FlyEnd end = FlyEnd::kSteps;
  double diverged_at_s = 0.0;  // kDiverged: t_s of the step that diverged
};

// ceil(duration_s / step_s), ignoring rounding error below 1e-9 step:
// 2 s at 1 ms is 2000 steps.
[[nodiscard]] inline long long steps_for(double duration_s, double step_s) noexcept {
  return static_cast<long long>(std::ceil(duration_s / step_s - 1e-9));
}

namespace detail {
template <class OnStep>
bool call_on_step(OnStep& on_step, const Step& s) {
  if constexpr (std::is_void_v<std::invoke_result_t<OnStep&, const Step&>>) {
    on_step(s);
    return true;
  } else {
    return static_cast<bool>(on_step(s));
  }
}
}  // namespace detail

// Plans flown one after the other, each from where the vehicle is when the
// previous one ends (Figure 12's chain); after the last, its end is held.
// At most one plan starts per step, so a hold plan (0 s long) is replaced
// by the next one a step later.
class PlanChain {
 public:
  explicit PlanChain(std::span<const plan::ReferencePlan> plans) noexcept : plans_(plans) {}

  // Starts the next plan on `loop` if it is due at loop.time_s(); returns its
  // index, or -1.
  int start_due(ClosedLoop& loop) noexcept {
    if (next_ >= plans_.size() || loop.time_s() < next_s_ - 1e-9) return -1;
    loop.start_plan(plans_[next_]);
    next_s_ = loop.time_s() + plans_[next_].duration_s();
    return static_cast<int>(next_++);
  }
  [[nodiscard]] std::size_t started() const noexcept { return next_; }

 private:
  std::span<const plan::ReferencePlan> plans_;
  std::size_t next_ = 0;
  double next_s_ = 0.0;
};

namespace detail {
template <class OnStep>
Flown fly(ClosedLoop& loop, long long steps, PlanChain* chain, OnStep& on_step) {
  Flown flown;
  for (long long i = 0; i < steps; ++i) {
    Step s;
    s.index = i;
    s.t_s = loop.time_s();
    if (chain != nullptr) s.plan_started = chain->start_due(loop);
    const dynamics::State before = loop.state();
    const ClosedLoop::StepResult r = loop.step();
    s.before = &before;
    s.result = &r;
    s.loop = &loop;
    ++flown.steps;
    const bool go_on = call_on_step(on_step, s);
    if (!r.status.finite) {
      flown.end = FlyEnd::kDiverged;
      flown.diverged_at_s = s.t_s;
      return flown;
    }
    if (!go_on) {
      flown.end = FlyEnd::kStopped;
      return flown;
    }
  }
  return flown;
}
}  // namespace detail

// Steps `loop` `steps` times on its current reference.
template <class OnStep>
Flown fly_for(ClosedLoop& loop, long long steps, OnStep&& on_step) {
  return detail::fly(loop, steps, nullptr, on_step);
}

// Steps `loop` `steps` times, starting `plans` one after the other (the
// first at once).
template <class OnStep>
Flown fly_plans(ClosedLoop& loop, std::span<const plan::ReferencePlan> plans, long long steps, OnStep&& on_step) {
  PlanChain chain(plans);
  return detail::fly(loop, steps, &chain, on_step);
}

}  // namespace tgboa::flight
