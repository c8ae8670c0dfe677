#pragma once
// Settings of a closed-loop simulation run (`tgboa simulate`, tests): the step,
// the disturbances and the acceptance band. Not part of the paper, which only
// says it used MATLAB; the defaults make a clean, undisturbed run.

#include "tgboa/core/params.hpp"

namespace tgboa::dynamics {

struct SimulationParams {
  double step_s = 0.001;
  int substeps = 1;
  core::Vec3Param wind_force_n{0.0, 0.0, 0.0};
  double model_mass_scale = 1.0;
  core::Vec3Param initial_position_m{0.0, 0.0, 0.0};
  double settle_tolerance_m = 0.05;

  template <class V>
  void visit(V& v) {
    v.real("step_s", step_s, {1e-5, 0.1}, "s", "Control period and integration step (1 kHz)");
    v.integer("substeps", substeps, {1, 1000}, "",
              "RK4 steps per control step; the inputs are held over the control step (zero-order hold)");
    v.vec3("wind_force_n", wind_force_n, {-1000.0, 1000.0}, "N, world FLU",
           "Constant external force on the simulated vehicle (disturbance the controller does not know)");
    v.real("model_mass_scale", model_mass_scale, {0.1, 10.0}, "",
           "Simulated mass = this x vehicle.mass_kg; the controller keeps vehicle.mass_kg (model mismatch)");
    v.vec3("initial_position_m", initial_position_m, {-1e6, 1e6}, "m, world FLU",
           "Where the vehicle hovers at t = 0 (paper: P_c = origin)");
    v.real("settle_tolerance_m", settle_tolerance_m, {1e-6, 100.0}, "m",
           "A waypoint counts as settled once the position error stays below this until the next one");
  }
  void validate() const {}
};

}  // namespace tgboa::dynamics
