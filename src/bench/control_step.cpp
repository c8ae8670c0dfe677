#include "tgboa/bench/control_step.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/plan/reference_plan.hpp"

namespace tgboa::bench {

double control_step_us(std::uint64_t steps) {
  flight::ClosedLoop loop(dynamics::VehicleParams{}, dynamics::SimulationParams{}, control::ControllerParams{},
                          plan::ReferenceParams{});
  loop.start_plan(plan::ReferencePlan::from_vector(Eigen::Vector3d(10.0, 2.4, 0.613), 5, 5.0, 7));
  for (int i = 0; i < 1000; ++i) loop.step();  // warm up
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (std::uint64_t i = 0; i < steps; ++i) sink += loop.step().control.u[0];
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!std::isfinite(sink) || loop.diverged()) throw std::runtime_error("control step benchmark diverged");
  return s * 1e6 / static_cast<double>(steps);
}

}  // namespace tgboa::bench
