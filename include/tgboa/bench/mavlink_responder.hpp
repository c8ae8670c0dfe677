#pragma once
// A stand-in autopilot for `tgboa bench`'s MAVLink run: it answers on a
// udpin link as PX4 would while the vehicle hovers in OFFBOARD (HEARTBEAT at
// 10 Hz, LOCAL_POSITION_NED and ATTITUDE at 50 Hz, a fixed pose), so the
// pipeline's MAVLink vehicle engages and every plan becomes a setpoint on
// the wire. It only counts what it receives: the latency is measured by the
// vehicle (arrival -> setpoint handed to the socket), not here.
//
// Threading: constructed and stopped on the caller's thread; it runs one
// thread of its own in between.
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "tgboa/mavlink/link.hpp"

namespace tgboa::bench {

class MavlinkResponder {
 public:
  // Binds udpin://127.0.0.1:port (throws std::runtime_error when it cannot).
  explicit MavlinkResponder(int port);
  ~MavlinkResponder();
  MavlinkResponder(const MavlinkResponder&) = delete;
  MavlinkResponder& operator=(const MavlinkResponder&) = delete;

  void stop();
  [[nodiscard]] std::uint64_t setpoints_received() const noexcept { return setpoints_.load(); }
  [[nodiscard]] std::uint64_t bad_crc() const noexcept { return bad_crc_.load(); }

 private:
  void run();
  std::unique_ptr<mavlink::Link> link_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> setpoints_{0};
  std::atomic<std::uint64_t> bad_crc_{0};
  std::thread thread_;
};

}  // namespace tgboa::bench
