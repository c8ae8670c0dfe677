#pragma once
// The MAVLink common messages tgboa speaks, as plain values, and their wire
// layout (MAVLink 2: base fields sorted by type size, largest first, stable in
// XML order; extension fields after them in XML order). Units and frames are
// the specification's (NED/FRD, radians, metres, little endian on the wire);
// conversion to the pipeline's FLU frames is in tgboa/autopilot/frames.hpp.
//
// encode(): writes the full payload (base + extensions) into `payload`
// (at least kMaxLength bytes) and returns kMaxLength; the framer truncates
// trailing zeros. decode(): reads a payload already zero-filled to kMaxLength
// (the parser does that), so a truncated payload or one without extensions
// decodes as zeros. Neither allocates nor throws. Any thread.
#include <array>
#include <cstddef>
#include <cstdint>

namespace tgboa::mavlink {

// What the framer and the parser need of a message id.
struct MessageInfo {
  std::uint32_t id = 0;
  std::uint8_t crc_extra = 0;
  std::uint8_t min_length = 0;  // the base fields (MAVLink 1 length)
  std::uint8_t max_length = 0;  // base + extensions
  const char* name = "";
};

// nullptr for an id this codec does not know.
[[nodiscard]] const MessageInfo* find_message(std::uint32_t id) noexcept;

// MAV_TYPE, MAV_AUTOPILOT, MAV_MODE_FLAG, MAV_STATE, MAV_FRAME, MAV_CMD,
// MAV_RESULT, MAV_DISTANCE_SENSOR values used here.
namespace mav {
inline constexpr std::uint8_t kTypeQuadrotor = 2;
inline constexpr std::uint8_t kTypeOnboardController = 18;
inline constexpr std::uint8_t kAutopilotGeneric = 0;
inline constexpr std::uint8_t kAutopilotArdupilotMega = 3;
inline constexpr std::uint8_t kAutopilotInvalid = 8;
inline constexpr std::uint8_t kAutopilotPx4 = 12;
inline constexpr std::uint8_t kModeFlagCustomModeEnabled = 1;
inline constexpr std::uint8_t kModeFlagGuidedEnabled = 8;
inline constexpr std::uint8_t kModeFlagStabilizeEnabled = 16;
inline constexpr std::uint8_t kModeFlagSafetyArmed = 128;
inline constexpr std::uint8_t kStateStandby = 3;
inline constexpr std::uint8_t kStateActive = 4;
inline constexpr std::uint8_t kFrameLocalNed = 1;
inline constexpr std::uint8_t kFrameBodyNed = 8;
inline constexpr std::uint8_t kFrameBodyFrd = 12;
inline constexpr std::uint16_t kCmdDoSetMode = 176;
inline constexpr std::uint16_t kCmdComponentArmDisarm = 400;
inline constexpr std::uint8_t kResultAccepted = 0;
inline constexpr std::uint8_t kResultTemporarilyRejected = 1;
inline constexpr std::uint8_t kResultDenied = 2;
inline constexpr std::uint8_t kResultUnsupported = 3;
inline constexpr std::uint8_t kResultFailed = 4;
inline constexpr std::uint8_t kDistanceSensorUnknown = 4;
// PX4's custom_mode: main mode in bits 16..23; OFFBOARD is main mode 6,
// POSCTL 3 (px4_custom_mode.h).
inline constexpr std::uint32_t kPx4MainModeShift = 16;
inline constexpr std::uint32_t kPx4MainModePosctl = 3;
inline constexpr std::uint32_t kPx4MainModeOffboard = 6;
// ArduCopter's custom_mode: GUIDED is 4, LOITER 5.
inline constexpr std::uint32_t kCopterModeGuided = 4;
inline constexpr std::uint32_t kCopterModeLoiter = 5;
}  // namespace mav

struct Heartbeat {  // HEARTBEAT (0)
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr std::size_t kMaxLength = 9;
  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = 3;
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static Heartbeat decode(const std::uint8_t* payload) noexcept;
};

struct Attitude {  // ATTITUDE (30): FRD body relative to NED
  static constexpr std::uint32_t kId = 30;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::size_t kMaxLength = 28;
  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;                 // rad
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static Attitude decode(const std::uint8_t* payload) noexcept;
};

struct LocalPositionNed {  // LOCAL_POSITION_NED (32)
  static constexpr std::uint32_t kId = 32;
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr std::size_t kMaxLength = 28;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;     // m
  float vx = 0, vy = 0, vz = 0;  // m/s
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static LocalPositionNed decode(const std::uint8_t* payload) noexcept;
};

struct SetPositionTargetLocalNed {  // SET_POSITION_TARGET_LOCAL_NED (84)
  static constexpr std::uint32_t kId = 84;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::size_t kMaxLength = 53;
  // POSITION_TARGET_TYPEMASK bits: a set bit means "ignore this field".
  static constexpr std::uint16_t kIgnoreX = 1, kIgnoreY = 2, kIgnoreZ = 4;
  static constexpr std::uint16_t kIgnoreVx = 8, kIgnoreVy = 16, kIgnoreVz = 32;
  static constexpr std::uint16_t kIgnoreAx = 64, kIgnoreAy = 128, kIgnoreAz = 256;
  static constexpr std::uint16_t kForceSet = 512, kIgnoreYaw = 1024, kIgnoreYawRate = 2048;
  // Velocity + yaw (2503 = 0b1001_1100_0111: position, acceleration, yaw rate ignored).
  static constexpr std::uint16_t kVelocityYaw = kIgnoreX | kIgnoreY | kIgnoreZ | kIgnoreAx | kIgnoreAy | kIgnoreAz |
                                                kIgnoreYawRate;
  // Position + yaw (2552 = 0b1001_1111_1000: velocity, acceleration, yaw rate ignored).
  static constexpr std::uint16_t kPositionYaw = kIgnoreVx | kIgnoreVy | kIgnoreVz | kIgnoreAx | kIgnoreAy |
                                                kIgnoreAz | kIgnoreYawRate;
  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;        // m
  float vx = 0, vy = 0, vz = 0;     // m/s
  float afx = 0, afy = 0, afz = 0;  // m/s^2
  float yaw = 0, yaw_rate = 0;      // rad, rad/s
  std::uint16_t type_mask = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t coordinate_frame = mav::kFrameLocalNed;
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static SetPositionTargetLocalNed decode(const std::uint8_t* payload) noexcept;
};

struct ObstacleDistance {  // OBSTACLE_DISTANCE (330)
  static constexpr std::uint32_t kId = 330;
  static constexpr std::uint8_t kCrcExtra = 23;
  static constexpr std::size_t kMaxLength = 167;
  static constexpr std::size_t kCells = 72;
  static constexpr std::uint16_t kUnknown = 65535;  // no sensor coverage in this cell
  std::uint64_t time_usec = 0;
  std::array<std::uint16_t, kCells> distances{};  // cm; max_distance + 1: free; kUnknown: not seen
  std::uint16_t min_distance = 0;                 // cm
  std::uint16_t max_distance = 0;                 // cm
  std::uint8_t sensor_type = mav::kDistanceSensorUnknown;
  std::uint8_t increment = 0;  // deg (integer; 0 when increment_f is used)
  // Extensions.
  float increment_f = 0;   // deg
  float angle_offset = 0;  // deg: the angle of cell 0 from forward, positive clockwise (right)
  std::uint8_t frame = 0;  // MAV_FRAME (12: BODY_FRD)
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static ObstacleDistance decode(const std::uint8_t* payload) noexcept;
};

struct Odometry {  // ODOMETRY (331)
  static constexpr std::uint32_t kId = 331;
  static constexpr std::uint8_t kCrcExtra = 91;
  static constexpr std::size_t kMaxLength = 233;
  std::uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;                    // m, in frame_id
  std::array<float, 4> q{1, 0, 0, 0};           // w, x, y, z: child frame relative to frame_id
  float vx = 0, vy = 0, vz = 0;                 // m/s, in child_frame_id
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21> pose_covariance{};      // NaN in [0]: unknown
  std::array<float, 21> velocity_covariance{};
  std::uint8_t frame_id = mav::kFrameLocalNed;
  std::uint8_t child_frame_id = mav::kFrameBodyFrd;
  // Extensions.
  std::uint8_t reset_counter = 0;
  std::uint8_t estimator_type = 0;
  std::int8_t quality = 0;
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static Odometry decode(const std::uint8_t* payload) noexcept;
};

struct CommandLong {  // COMMAND_LONG (76)
  static constexpr std::uint32_t kId = 76;
  static constexpr std::uint8_t kCrcExtra = 152;
  static constexpr std::size_t kMaxLength = 33;
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  std::uint16_t command = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static CommandLong decode(const std::uint8_t* payload) noexcept;
};

struct CommandAck {  // COMMAND_ACK (77)
  static constexpr std::uint32_t kId = 77;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::size_t kMaxLength = 10;
  std::uint16_t command = 0;
  std::uint8_t result = 0;
  // Extensions.
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::size_t encode(std::uint8_t* payload) const noexcept;
  static CommandAck decode(const std::uint8_t* payload) noexcept;
};

}  // namespace tgboa::mavlink
