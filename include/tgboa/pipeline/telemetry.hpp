#pragma once
// Telemetry records: fixed-size values that stage threads enqueue (never
// block, never allocate: a full queue drops the record and counts it) and
// the writer thread turns into JSONL, CSV, histograms and the summary.

#include <array>
#include <cstdint>
#include <variant>

#include "tgboa/flight/control_csv.hpp"
#include "tgboa/pipeline/frame_slot.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::pipeline {

// One per frame that reached the planner; written by the plan thread only,
// so the JSONL order is the frame order.
struct FrameRecord {
  std::uint64_t seq = 0;
  std::int64_t pts_ns = 0;
  int width_px = 0;
  int height_px = 0;
  int threshold = 0;
  int objects = 0;
  int region_count = 0;
  std::array<std::uint64_t, vision::kMaxRegions / 64> free_bits{};
  int selected = 0;  // the selector's choice for this frame alone (0: none free)
  int flown = 0;     // the region the controller is told to fly after hysteresis (0: hold)
  bool switched = false;
  FrameTimes t;
  bool has_capture_time = false;
  std::int64_t capture_unix_ns = 0;  // sender's capture time (RFC 6051), when stamped
  std::int64_t capture_to_plan_ns = 0;
};

// kEscaping: no region free for escape_after_s, climbing to look again;
// kFailsafe: the link has been silent for failsafe_timeout_ms (hold or land).
enum class FlightMode : std::uint8_t { kWaiting, kFlying, kHolding, kStale, kEscaping, kFailsafe };
[[nodiscard]] const char* to_string(FlightMode mode) noexcept;

// One every PipelineParams::control_record_every control steps; written by
// the control thread only. It is the controller CSV's row itself (one schema,
// flight/control_csv.hpp); its mode is to_string(FlightMode), a static string.
using ControlRecord = flight::ControlCsvRow;

// Discrete controller events (replans, stale, resumed), for the summary.
struct EventRecord {
  // kLinkLost / kLinkOk: the vehicle state from a real autopilot stopped /
  // came back; kEngaged / kDisengaged: the autopilot entered / left the mode
  // in which it follows tgboa's setpoints (OFFBOARD, GUIDED).
  enum class Kind : std::uint8_t {
    kReplan, kHold, kStale, kResumed, kDiverged, kEscape, kFailsafe, kLinkLost, kLinkOk, kEngaged, kDisengaged
  } kind = Kind::kReplan;
  double t_s = 0.0;
  std::uint64_t seq = 0;
  int region = 0;
  std::array<double, 3> p_m{};
};
[[nodiscard]] const char* to_string(EventRecord::Kind kind) noexcept;

// One per setpoint a vehicle link sent to a real autopilot (local NED, as on
// the wire), with the frame whose plan made it; written by the vehicle's thread.
struct SetpointRecord {
  double t_s = 0.0;             // since the vehicle started flying
  bool has_plan = false;
  std::uint64_t plan_seq = 0;   // the frame whose plan this setpoint follows
  bool fresh_plan = false;      // sent because that plan just arrived (else the periodic stream)
  bool hold = false;            // a position hold, not the plan's motion
  std::uint16_t type_mask = 0;
  std::array<float, 3> p_ned_m{};
  std::array<float, 3> v_ned_m_s{};
  float yaw_rad = 0.0f;
  int region = 0;
  FlightMode mode = FlightMode::kWaiting;
};
using TelemetryRecord = std::variant<FrameRecord, ControlRecord, EventRecord, SetpointRecord>;

}  // namespace tgboa::pipeline
