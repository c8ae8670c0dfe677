#pragma once
// The vehicle's state as the control thread last stepped it, for the two
// readers of a closed-loop flight: the frame source that renders what the
// camera sees from that pose (tgboa demo), and the plan thread that aims at
// the goal from where the vehicle is.
//
// Live (real-time control thread): publish() every control step, never
// blocking: if a reader holds the lock at that instant the step's state is
// skipped (the next step publishes 1 ms later). Lock-step: publish_applied()
// after the plan of frame `seq` was applied, which wakes a source waiting in
// wait_applied(seq) to render frame seq + 1 from that state, so the flight is
// a pure function of the world (a deterministic one-frame camera latency).
//
// Threading: publish*/close from the control thread (close also from the
// pipeline when it ends); latest() and wait_applied() from any thread.

#include <Eigen/Core>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::pipeline {

struct VehicleSnapshot {
  double t_s = 0.0;  // simulated time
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

  // Control thread, live: never waits.
  void publish(const VehicleSnapshot& s) noexcept {
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (lock.owns_lock()) snapshot_ = s;
  }

  // Control thread, lock-step: the plan of frame s.applied_seq was applied.
  void publish_applied(const VehicleSnapshot& s) {
    {
      std::lock_guard lock(mutex_);
      snapshot_ = s;
      snapshot_.has_applied = true;
    }
    changed_.notify_all();
  }

  // The pipeline ended: wakes and fails every wait.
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

  // Any thread: waits until the plan of frame seq was applied; false when
  // closed or after timeout (out untouched then).
  [[nodiscard]] bool wait_applied(std::uint64_t seq, std::chrono::milliseconds timeout, VehicleSnapshot& out) {
    std::unique_lock lock(mutex_);
    const bool ok = changed_.wait_for(lock, timeout, [&] {
      return closed_ || (snapshot_.has_applied && snapshot_.applied_seq >= seq);
    });
    if (!ok || closed_) return false;
    out = snapshot_;
    return true;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  VehicleSnapshot snapshot_;
  bool closed_ = false;
};

}  // namespace tgboa::pipeline
