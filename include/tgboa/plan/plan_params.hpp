#pragma once
// Settings of the camera model and of trajectory generation (paper 2.3).

#include <cmath>
#include <limits>

#include "tgboa/core/params.hpp"

namespace tgboa::plan {

inline constexpr int kMaxWaypoints = 32;

struct CameraParams {
  double fx_px = 1000.0;
  double fy_px = 979.59;
  double cx_px = std::numeric_limits<double>::quiet_NaN();  // NaN: image centre W/2
  double cy_px = std::numeric_limits<double>::quiet_NaN();  // NaN: image centre H/2

  template <class V>
  void visit(V& v) {
    v.real("fx_px", fx_px, {1.0, 1e6}, "px", "Focal length along u; 1000 reproduces Tables 3-5");
    v.real("fy_px", fy_px, {1.0, 1e6}, "px", "Focal length along v; 979.59 reproduces Tables 3-5");
    v.real_or_auto("cx_px", cx_px, {-1e6, 1e6}, "px", "Principal point u; auto = W/2");
    v.real_or_auto("cy_px", cy_px, {-1e6, 1e6}, "px", "Principal point v; auto = H/2");
  }
  void validate() const {}

  [[nodiscard]] double cx_for(int width_px) const noexcept { return std::isnan(cx_px) ? width_px / 2.0 : cx_px; }
  [[nodiscard]] double cy_for(int height_px) const noexcept { return std::isnan(cy_px) ? height_px / 2.0 : cy_px; }
};

struct PlanParams {
  double distance_m = 10.0;
  core::Vec3Param goal_direction{1.0, 0.0, 0.0};
  double clearance_weight_rad = 0.05;
  double hysteresis_rad = 0.05;
  int waypoint_count = 5;
  double hold_s = 5.0;

  template <class V>
  void visit(V& v) {
    v.real("distance_m", distance_m, {0.1, 1000.0}, "m",
           "Distance d from the drone to the plane of region centres (x_k of Tables 3-5)");
    v.vec3("goal_direction", goal_direction, {-1e6, 1e6}, "body FLU",
           "Direction to the goal in the body frame; the selector prefers regions closest to it");
    v.real("clearance_weight_rad", clearance_weight_rad, {0.0, 10.0}, "rad",
           "Cost added for a region whose neighbours are all blocked (scaled by the blocked fraction)");
    v.real("hysteresis_rad", hysteresis_rad, {0.0, 10.0}, "rad",
           "Cost bonus of the region currently flown, so near-ties do not flip the choice");
    v.integer("waypoint_count", waypoint_count, {1, kMaxWaypoints}, "",
              "Points P_c + (i/n) v_k the reference is discretised into (paper: 5)");
    v.real("hold_s", hold_s, {0.01, 3600.0}, "s", "Time each waypoint is held (paper: 5 s)");
  }
  void validate() const {
    const double n = std::sqrt(goal_direction[0] * goal_direction[0] + goal_direction[1] * goal_direction[1] +
                               goal_direction[2] * goal_direction[2]);
    if (!(n > 1e-9)) throw core::ConfigError("plan.goal_direction", "must not be the zero vector");
  }
};

}  // namespace tgboa::plan
