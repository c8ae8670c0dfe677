#pragma once
// The vehicle's recent poses, stamped when they arrived, so a plan made from
// a frame is placed where the vehicle was when the frame was captured, not
// where it is when the plan is ready: the camera's latency (capture, encode,
// network, decode, vision) then leaves the geometry. Interpolated linearly
// in position and along the shorter arc in yaw.
//
// Not thread-safe: the owner serialises add() and at(). Fixed capacity, no
// allocation after construction.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "tgboa/autopilot/frames.hpp"

namespace tgboa::autopilot {

// A pose in the pipeline's frames (world FLU, yaw about z up).
struct Pose {
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC when it was received
  Eigen::Vector3d p_world_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();  // roll, pitch, yaw (FLU)
  [[nodiscard]] double yaw_rad() const noexcept { return euler_rad.z(); }
};

class PoseHistory {
 public:
  static constexpr std::size_t kCapacity = 512;

  // Poses arrive in time order; one older than the newest is ignored.
  void add(const Pose& pose) noexcept {
    if (count_ > 0 && pose.t_ns < newest().t_ns) return;
    poses_[head_] = pose;
    head_ = (head_ + 1) % kCapacity;
    if (count_ < kCapacity) ++count_;
  }

  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }
  [[nodiscard]] std::size_t size() const noexcept { return count_; }
  [[nodiscard]] const Pose& newest() const noexcept { return poses_[(head_ + kCapacity - 1) % kCapacity]; }
  [[nodiscard]] const Pose& oldest() const noexcept { return poses_[(head_ + kCapacity - count_) % kCapacity]; }

  // The pose at t_ns; outside the history the nearest end. clamped is set
  // only for a time older than the history (the pose is then not known):
  // a time after the newest pose is the usual case of a frame newer than
  // the last state, and the newest pose is the best one known. Call only
  // when !empty().
  [[nodiscard]] Pose at(std::int64_t t_ns, bool* clamped = nullptr) const noexcept {
    if (clamped != nullptr) *clamped = false;
    if (t_ns >= newest().t_ns) return newest();
    if (t_ns <= oldest().t_ns) {
      if (clamped != nullptr && t_ns < oldest().t_ns) *clamped = true;
      return oldest();
    }
    // Binary search for the last pose at or before t_ns (index 0 = oldest).
    std::size_t lo = 0, hi = count_ - 1;
    while (hi - lo > 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (nth(mid).t_ns <= t_ns) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    const Pose& a = nth(lo);
    const Pose& b = nth(hi);
    const double span = static_cast<double>(b.t_ns - a.t_ns);
    const double f = span > 0 ? static_cast<double>(t_ns - a.t_ns) / span : 0.0;
    Pose out;
    out.t_ns = t_ns;
    out.p_world_m = a.p_world_m + f * (b.p_world_m - a.p_world_m);
    out.v_world_m_s = a.v_world_m_s + f * (b.v_world_m_s - a.v_world_m_s);
    Eigen::Vector3d d = b.euler_rad - a.euler_rad;
    for (int i = 0; i < 3; ++i) d[i] = wrap_pi(d[i]);
    out.euler_rad = a.euler_rad + f * d;
    for (int i = 0; i < 3; ++i) out.euler_rad[i] = wrap_pi(out.euler_rad[i]);
    return out;
  }

 private:
  [[nodiscard]] const Pose& nth(std::size_t i) const noexcept {
    return poses_[(head_ + kCapacity - count_ + i) % kCapacity];
  }
  std::array<Pose, kCapacity> poses_{};
  std::size_t head_ = 0;
  std::size_t count_ = 0;
};

}  // namespace tgboa::autopilot
