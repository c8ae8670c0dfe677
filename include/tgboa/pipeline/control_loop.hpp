#pragma once
// The control thread's logic, apart from its timing: which reference to fly
// given the plans that arrive (Figure 12's replanning), the stale-link hold,
// one closed-loop step per call, and its telemetry. The thread that drives it
// (real-time 1 kHz or lock-step with frame PTS) lives in pipeline.cpp.
// Single-threaded: every call from the control thread; nothing allocates.

#include <cstdint>

#include "tgboa/flight/closed_loop.hpp"
#include "tgboa/pipeline/plan_message.hpp"
#include "tgboa/pipeline/telemetry.hpp"
#include "tgboa/pipeline/telemetry_writer.hpp"

namespace tgboa::pipeline {

class ControlLoop {
 public:
  // telemetry may be null (no records).
  ControlLoop(flight::ClosedLoop& loop, int record_every, TelemetryWriter::Producer* telemetry) noexcept
      : loop_(loop), record_every_(record_every < 1 ? 1 : record_every), telemetry_(telemetry) {}

  // A plan for frame m.seq arrived; applied at the current simulated time.
  void apply(const PlanMessage& m) noexcept;
  // No plan for longer than the stale timeout: hold position until one comes.
  void mark_stale() noexcept;
  // No plan for longer than the failsafe timeout: hold (plans resume the
  // flight) or land (descend to z = 0 and ignore every later plan).
  void mark_failsafe(bool land, double land_speed_m_s) noexcept;
  // One control step (and every record_every steps a telemetry record).
  void step() noexcept;

  [[nodiscard]] FlightMode mode() const noexcept { return mode_; }
  [[nodiscard]] int flown_region() const noexcept { return region_; }
  [[nodiscard]] std::uint64_t replans() const noexcept { return replans_; }
  [[nodiscard]] std::uint64_t escapes() const noexcept { return escapes_; }
  [[nodiscard]] bool landed_by_failsafe() const noexcept { return landing_; }
  [[nodiscard]] std::uint64_t steps() const noexcept { return steps_; }
  [[nodiscard]] std::uint64_t saturated_steps() const noexcept { return saturated_steps_; }
  [[nodiscard]] double peak_tilt_rad() const noexcept { return peak_tilt_rad_; }
  [[nodiscard]] const flight::ClosedLoop& closed_loop() const noexcept { return loop_; }

 private:
  void event(EventRecord::Kind kind, std::uint64_t seq) noexcept;

  flight::ClosedLoop& loop_;
  int record_every_;
  TelemetryWriter::Producer* telemetry_;
  FlightMode mode_ = FlightMode::kWaiting;
  int region_ = 0;
  std::uint64_t replans_ = 0;
  std::uint64_t escapes_ = 0;
  bool landing_ = false;
  std::uint64_t steps_ = 0;
  std::uint64_t saturated_steps_ = 0;
  double peak_tilt_rad_ = 0.0;
};

}  // namespace tgboa::pipeline
