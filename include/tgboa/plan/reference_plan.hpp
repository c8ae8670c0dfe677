#pragma once
// One plan as the controller receives it: hover in place ("hold", when no
// region is free), or the selected vector v_k discretised into the points
// P_c + (i/n) v_k, i = 1..n (section 3.1). The points are offsets from P_c,
// the vehicle's position when the plan starts, in the level body frame (FLU,
// yaw applied when the plan starts). A fixed-size value type, so a plan can
// be passed through a latest-value mailbox without allocation.

#include <Eigen/Core>
#include <array>

#include "tgboa/plan/plan_params.hpp"

namespace tgboa::plan {

struct ReferencePlan {
  enum class Kind { kHold, kTrajectory };

  Kind kind = Kind::kHold;
  int region = 0;  // R_k of the selected region; 0 for hold
  Eigen::Vector3d vector_m = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kMaxWaypoints> waypoints_m{};
  int waypoint_count = 0;
  double hold_s = 5.0;

  [[nodiscard]] static ReferencePlan hold() noexcept { return ReferencePlan{}; }

  // The paper's discretisation of f_k = P_c + t v_k: n points (i/n) v_k.
  [[nodiscard]] static ReferencePlan from_vector(const Eigen::Vector3d& vector_m, int waypoint_count, double hold_s,
                                                 int region = 0) noexcept {
    ReferencePlan plan;
    plan.kind = Kind::kTrajectory;
    plan.region = region;
    plan.vector_m = vector_m;
    plan.waypoint_count = waypoint_count < 1 ? 1 : (waypoint_count > kMaxWaypoints ? kMaxWaypoints : waypoint_count);
    plan.hold_s = hold_s;
    for (int i = 0; i < plan.waypoint_count; ++i) {
      plan.waypoints_m[static_cast<std::size_t>(i)] = (static_cast<double>(i + 1) / plan.waypoint_count) * vector_m;
    }
    return plan;
  }

  // How long flying the plan takes (0 for hold, which lasts until replaced).
  [[nodiscard]] double duration_s() const noexcept { return kind == Kind::kHold ? 0.0 : waypoint_count * hold_s; }
};

}  // namespace tgboa::plan
