#pragma once
// The feedback edge of the pipeline graph: the vehicle's state as its
// vehicle (pipeline::Vehicle) last reported it, for the two readers of a
// closed-loop flight: the frame source that renders what the camera sees
// from that pose (tgboa demo), and the plan thread that aims at the goal
// from where the vehicle is.
//
// Frame identity (frame_source.hpp): the n-th frame a source delivers is
// frame seq = n - 1 everywhere downstream. In a lock-step run every
// delivered frame is *settled* exactly once: its plan was applied by the
// vehicle (publish_applied), or ingest rejected it (settle_unplanned). A
// closed-loop source that delivered n frames calls wait_settled(n) before
// rendering the next one, from the state at that instant, so the flight is a
// pure function of the world (a deterministic one-frame camera latency), and
// a frame that never reaches the vehicle cannot make it wait for ever.
//
// Live: publish() every control step, never blocking: if a reader holds the
// lock at that instant the step's state is skipped (the next step publishes
// 1 ms later). Nothing is settled in live runs; live sources do not wait.
//
// Threading: publish*() from the vehicle's (control) thread;
// settle_unplanned() from the ingest thread; close() from any thread (the
// pipeline when it ends or fails); latest(), closed(), wait_settled() from
// any thread.

#include <Eigen/Core>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::pipeline {

// The vehicle state every vehicle reports: pose, velocity, attitude, mode,
// time, in the pipeline's FLU world frame.
struct VehicleSnapshot {
  double t_s = 0.0;  // the vehicle's time (simulated time for the simulated vehicle)
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();  // roll, pitch, yaw
  FlightMode mode = FlightMode::kWaiting;
  int region = 0;                 // region flown (0: none / hold)
  std::uint64_t applied_seq = 0;  // lock-step: last frame whose plan was applied
  bool has_applied = false;
};

class VehicleFeedback {
 public:
  // The state before the first step (the initial pose), so frame 0 can be rendered.
  explicit VehicleFeedback(const VehicleSnapshot& initial) : snapshot_(initial) {}

  // Vehicle thread, live: never waits.
  void publish(const VehicleSnapshot& s) noexcept {
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (lock.owns_lock()) snapshot_ = s;
  }

  // Vehicle thread, lock-step: the plan of frame s.applied_seq was applied;
  // settles that frame.
  void publish_applied(const VehicleSnapshot& s) {
    {
      std::lock_guard lock(mutex_);
      snapshot_ = s;
      snapshot_.has_applied = true;
      ++settled_;
    }
    changed_.notify_all();
  }

  // Ingest thread, lock-step: a delivered frame that will never reach the
  // vehicle (rejected at ingest) is settled without a plan; the state stays.
  void settle_unplanned() {
    {
      std::lock_guard lock(mutex_);
      ++settled_;
    }
    changed_.notify_all();
  }

  // The pipeline ended or failed: wakes and fails every wait.
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    changed_.notify_all();
  }

  // Any thread.
  [[nodiscard]] VehicleSnapshot latest() const {
    std::lock_guard lock(mutex_);
    return snapshot_;
  }

  // Any thread: whether close() was called.
  [[nodiscard]] bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }

  // Any thread: frames settled so far (lock-step).
  [[nodiscard]] std::uint64_t settled() const {
    std::lock_guard lock(mutex_);
    return settled_;
  }

  // Any thread: waits until `frames` frames are settled, then copies the
  // state into out; false when closed or after timeout (out untouched then).
  [[nodiscard]] bool wait_settled(std::uint64_t frames, std::chrono::milliseconds timeout, VehicleSnapshot& out) {
    std::unique_lock lock(mutex_);
    const bool ok = changed_.wait_for(lock, timeout, [&] { return closed_ || settled_ >= frames; });
    if (!ok || closed_) return false;
    out = snapshot_;
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  VehicleSnapshot snapshot_;
  std::uint64_t settled_ = 0;
  bool closed_ = false;
};

}  // namespace tgboa::pipeline
