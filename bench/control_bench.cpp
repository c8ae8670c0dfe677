// One 1 kHz control step: reference sample + PI-like backstepping controller
// + RK4 step of the Newton-Euler model, hovering at a held waypoint of the
// paper's f7 reference. Target: at most 2 us per step and no allocation.
// The benchmark checks its own output: a non-finite state or a drift away
// from the waypoint is an error, not a number.

#include <benchmark/benchmark.h>

#include <cmath>

#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/control/backstepping_controller.hpp"
#include "tgboa/dynamics/quadrotor_model.hpp"
#include "tgboa/plan/reference_queue.hpp"

namespace {

using tgboa::control::BacksteppingController;
using tgboa::control::ControllerParams;
using tgboa::dynamics::QuadrotorModel;
using tgboa::dynamics::State;
using tgboa::dynamics::VehicleParams;
using tgboa::plan::ReferenceParams;
using tgboa::plan::ReferencePlan;
using tgboa::plan::ReferenceQueue;

constexpr double kStepS = 0.001;

template <tgboa::plan::ReferenceMode Mode>
void BM_ControlStep(benchmark::State& state) {
  const VehicleParams vehicle;
  QuadrotorModel model(vehicle);
  model.reset(State{});
  BacksteppingController controller(vehicle, ControllerParams{}, kStepS);
  ReferenceParams ref_params;
  ref_params.mode = Mode;
  ReferenceQueue queue(ref_params);
  // A long plan so every iteration flies (a move, then holds) and the queue
  // never runs dry: the paper's f7 vector, 5 points held for an hour each.
  queue.start_plan(ReferencePlan::from_vector(Eigen::Vector3d(10.0, 2.4, 0.613), 5, 3600.0), 0.0, {});
  const Eigen::Vector3d first_waypoint = Eigen::Vector3d(10.0, 2.4, 0.613) / 5.0;

  double t = 0.0;
  bool saturated = false;
  bool finite = true;
  const tgboa::bench::AllocCounter allocs;
  for (auto _ : state) {
    const auto ref = queue.sample(t);
    const auto out = controller.compute(model.state(), ref, model.relative_rotor_speed_rad_s(), saturated);
    const auto status = model.step(out.u, kStepS);
    saturated = status.saturated;
    finite = finite && status.finite;
    t += kStepS;
    benchmark::DoNotOptimize(model.state().vec.data());
  }
  const double allocs_per_iter = allocs.per_iteration(static_cast<std::uint64_t>(state.iterations()));
  state.counters["allocs_per_iter"] = allocs_per_iter;
  state.counters["sim_s"] = t;

  if (!finite || !model.state().vec.allFinite()) {
    state.SkipWithError("state became non-finite");
    return;
  }
  // After the first 5 s of the move the vehicle must be at the first waypoint.
  if (t > 5.0 && (model.state().position_m() - first_waypoint).norm() > 0.05) {
    state.SkipWithError("vehicle drifted away from the held waypoint");
    return;
  }
  if (allocs_per_iter != 0.0) state.SkipWithError("the control step allocated");
}

void BM_ControlStepSteps(benchmark::State& state) { BM_ControlStep<tgboa::plan::ReferenceMode::kSteps>(state); }
void BM_ControlStepSmooth(benchmark::State& state) { BM_ControlStep<tgboa::plan::ReferenceMode::kSmooth>(state); }

// Each run flies at least 10 s of simulated time so the drift check bites.
BENCHMARK(BM_ControlStepSteps)->Iterations(200000)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ControlStepSmooth)->Iterations(200000)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
