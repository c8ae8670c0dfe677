// The message layer against common.xml: CRC_EXTRA and the wire layout
// computed here from the XML field lists (the generator's rules, not the
// structs), frames from an independent implementation, round trips,
// truncation and zero-fill.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"

namespace tgboa::mavlink {
namespace {

// ---- The XML definitions (common.xml, fields in XML order) ----

struct XmlField {
  std::string_view type;  // as in the XML
  std::string_view name;
  std::size_t array_length = 0;  // 0: not an array
  bool extension = false;        // after <extensions/>
};

struct XmlMessage {
  std::string_view name;
  std::uint32_t id;
  std::vector<XmlField> fields;
};

const std::vector<XmlMessage>& xml_messages() {
  static const std::vector<XmlMessage> kAll = {
      {"HEARTBEAT", 0,
       {{"uint8_t", "type"}, {"uint8_t", "autopilot"}, {"uint8_t", "base_mode"}, {"uint32_t", "custom_mode"},
        {"uint8_t", "system_status"}, {"uint8_t_mavlink_version", "mavlink_version"}}},
      {"ATTITUDE", 30,
       {{"uint32_t", "time_boot_ms"}, {"float", "roll"}, {"float", "pitch"}, {"float", "yaw"},
        {"float", "rollspeed"}, {"float", "pitchspeed"}, {"float", "yawspeed"}}},
      {"LOCAL_POSITION_NED", 32,
       {{"uint32_t", "time_boot_ms"}, {"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "vx"},
        {"float", "vy"}, {"float", "vz"}}},
      {"SET_POSITION_TARGET_LOCAL_NED", 84,
       {{"uint32_t", "time_boot_ms"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"},
        {"uint8_t", "coordinate_frame"}, {"uint16_t", "type_mask"}, {"float", "x"}, {"float", "y"},
        {"float", "z"}, {"float", "vx"}, {"float", "vy"}, {"float", "vz"}, {"float", "afx"}, {"float", "afy"},
        {"float", "afz"}, {"float", "yaw"}, {"float", "yaw_rate"}}},
      {"OBSTACLE_DISTANCE", 330,
       {{"uint64_t", "time_usec"}, {"uint8_t", "sensor_type"}, {"uint16_t", "distances", 72},
        {"uint8_t", "increment"}, {"uint16_t", "min_distance"}, {"uint16_t", "max_distance"},
        {"float", "increment_f", 0, true}, {"float", "angle_offset", 0, true}, {"uint8_t", "frame", 0, true}}},
      {"ODOMETRY", 331,
       {{"uint64_t", "time_usec"}, {"uint8_t", "frame_id"}, {"uint8_t", "child_frame_id"}, {"float", "x"},
        {"float", "y"}, {"float", "z"}, {"float", "q", 4}, {"float", "vx"}, {"float", "vy"}, {"float", "vz"},
        {"float", "rollspeed"}, {"float", "pitchspeed"}, {"float", "yawspeed"}, {"float", "pose_covariance", 21},
        {"float", "velocity_covariance", 21}, {"uint8_t", "reset_counter", 0, true},
        {"uint8_t", "estimator_type", 0, true}, {"int8_t", "quality", 0, true}}},
      {"COMMAND_LONG", 76,
       {{"uint8_t", "target_system"}, {"uint8_t", "target_component"}, {"uint16_t", "command"},
        {"uint8_t", "confirmation"}, {"float", "param1"}, {"float", "param2"}, {"float", "param3"},
        {"float", "param4"}, {"float", "param5"}, {"float", "param6"}, {"float", "param7"}}},
      {"COMMAND_ACK", 77,
       {{"uint16_t", "command"}, {"uint8_t", "result"}, {"uint8_t", "progress", 0, true},
        {"int32_t", "result_param2", 0, true}, {"uint8_t", "target_system", 0, true},
        {"uint8_t", "target_component", 0, true}}},
  };
  return kAll;
}

// The generator's view of a type: HEARTBEAT's magic mavlink_version type is
// a uint8_t.
std::string_view wire_type(std::string_view xml_type) {
  return xml_type == "uint8_t_mavlink_version" ? std::string_view("uint8_t") : xml_type;
}

std::size_t type_size(std::string_view xml_type) {
  const std::string_view t = wire_type(xml_type);
  if (t == "uint64_t" || t == "int64_t" || t == "double") return 8;
  if (t == "uint32_t" || t == "int32_t" || t == "float") return 4;
  if (t == "uint16_t" || t == "int16_t") return 2;
  return 1;
}

// Wire order: base fields stably sorted by type size, largest first, then
// the extensions as written.
std::vector<XmlField> wire_order(const XmlMessage& m) {
  std::vector<XmlField> base;
  std::vector<XmlField> ext;
  for (const XmlField& f : m.fields) (f.extension ? ext : base).push_back(f);
  std::vector<XmlField> out;
  for (std::size_t size : {8U, 4U, 2U, 1U}) {
    for (const XmlField& f : base) {
      if (type_size(f.type) == size) out.push_back(f);
    }
  }
  out.insert(out.end(), ext.begin(), ext.end());
  return out;
}

std::uint8_t crc_extra_of(const XmlMessage& m) {
  std::uint16_t crc = 0xFFFF;
  auto add = [&crc](std::string_view s) {
    for (char c : s) crc = crc_accumulate(static_cast<std::uint8_t>(c), crc);
  };
  add(m.name);
  add(" ");
  for (const XmlField& f : wire_order(m)) {
    if (f.extension) continue;
    add(wire_type(f.type));
    add(" ");
    add(f.name);
    add(" ");
    if (f.array_length != 0) crc = crc_accumulate(static_cast<std::uint8_t>(f.array_length), crc);
  }
  return static_cast<std::uint8_t>((crc & 0xFF) ^ (crc >> 8));
}

struct Layout {
  std::size_t min_length = 0;
  std::size_t max_length = 0;
  std::vector<std::pair<std::string_view, std::size_t>> offsets;
  std::size_t at(std::string_view name) const {
    for (const auto& [n, o] : offsets) {
      if (n == name) return o;
    }
    ADD_FAILURE() << "no field " << name;
    return 0;
  }
};

Layout layout_of(std::string_view message) {
  Layout l;
  for (const XmlMessage& m : xml_messages()) {
    if (m.name != message) continue;
    std::size_t offset = 0;
    for (const XmlField& f : wire_order(m)) {
      l.offsets.emplace_back(f.name, offset);
      offset += type_size(f.type) * (f.array_length == 0 ? 1 : f.array_length);
      if (!f.extension) l.min_length = offset;
    }
    l.max_length = offset;
  }
  return l;
}

// Little-endian reads of a payload, independent of the codec's helpers.
template <class T>
T le(const std::uint8_t* p, std::size_t at) {
  using U = std::conditional_t<sizeof(T) == 8, std::uint64_t,
                               std::conditional_t<sizeof(T) == 4, std::uint32_t,
                                                  std::conditional_t<sizeof(T) == 2, std::uint16_t, std::uint8_t>>>;
  U v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v = static_cast<U>(v | (static_cast<U>(p[at + i]) << (8 * i)));
  return std::bit_cast<T>(v);
}

bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

template <class M>
std::array<std::uint8_t, kMaxPayloadLength> payload_of(const M& m) {
  std::array<std::uint8_t, kMaxPayloadLength> p{};
  EXPECT_EQ(m.encode(p.data()), M::kMaxLength);
  return p;
}

// ---- CRC ----

TEST(MavlinkCrc, Mcrf4xxCheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16_mcrf4xx(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0x6F91);
}

TEST(MavlinkCrc, AccumulateContinuesAnEarlierCrc) {
  const std::uint8_t bytes[] = {1, 2, 3, 4, 5};
  EXPECT_EQ(crc16_mcrf4xx(bytes + 2, 3, crc16_mcrf4xx(bytes, 2)), crc16_mcrf4xx(bytes, 5));
}

template <class M>
void expect_info(const XmlMessage& xml) {
  const Layout l = layout_of(xml.name);
  const std::uint8_t expected = crc_extra_of(xml);
  EXPECT_EQ(M::kId, xml.id) << xml.name;
  EXPECT_EQ(M::kCrcExtra, expected) << xml.name;
  EXPECT_EQ(M::kMaxLength, l.max_length) << xml.name;
  const MessageInfo* info = find_message(xml.id);
  ASSERT_NE(info, nullptr) << xml.name;
  EXPECT_EQ(info->id, xml.id);
  EXPECT_EQ(info->crc_extra, expected) << xml.name;
  EXPECT_EQ(info->min_length, l.min_length) << xml.name;
  EXPECT_EQ(info->max_length, l.max_length) << xml.name;
  EXPECT_EQ(std::string_view(info->name), xml.name);
}

TEST(MavlinkMessages, CrcExtraAndLengthsFollowFromTheXml) {
  // Expected values as published in the generated C headers, to catch a
  // mistake in the field lists above as well.
  EXPECT_EQ(crc_extra_of(xml_messages()[0]), 50);
  EXPECT_EQ(crc_extra_of(xml_messages()[4]), 23);
  EXPECT_EQ(crc_extra_of(xml_messages()[5]), 91);
  for (const XmlMessage& m : xml_messages()) {
    switch (m.id) {
      case Heartbeat::kId: expect_info<Heartbeat>(m); break;
      case Attitude::kId: expect_info<Attitude>(m); break;
      case LocalPositionNed::kId: expect_info<LocalPositionNed>(m); break;
      case SetPositionTargetLocalNed::kId: expect_info<SetPositionTargetLocalNed>(m); break;
      case ObstacleDistance::kId: expect_info<ObstacleDistance>(m); break;
      case Odometry::kId: expect_info<Odometry>(m); break;
      case CommandLong::kId: expect_info<CommandLong>(m); break;
      case CommandAck::kId: expect_info<CommandAck>(m); break;
      default: ADD_FAILURE() << m.name;
    }
  }
  EXPECT_EQ(layout_of("OBSTACLE_DISTANCE").min_length, 158U);
  EXPECT_EQ(layout_of("ODOMETRY").min_length, 230U);
  EXPECT_EQ(layout_of("COMMAND_ACK").min_length, 3U);
  EXPECT_EQ(find_message(1), nullptr);
  EXPECT_EQ(find_message(0xFFFFFF), nullptr);
}

// ---- Sample values (exact in float, every field distinct from zero) ----

Heartbeat sample_heartbeat() {
  Heartbeat m;
  m.type = mav::kTypeQuadrotor;
  m.autopilot = mav::kAutopilotPx4;
  m.base_mode = mav::kModeFlagSafetyArmed | mav::kModeFlagCustomModeEnabled | mav::kModeFlagGuidedEnabled;
  m.custom_mode = mav::kPx4MainModeOffboard << mav::kPx4MainModeShift;
  m.system_status = mav::kStateActive;
  m.mavlink_version = 3;
  return m;
}
Attitude sample_attitude() {
  Attitude m;
  m.time_boot_ms = 123456;
  m.roll = 0.5F;
  m.pitch = -0.25F;
  m.yaw = 3.0F;
  m.rollspeed = 0.125F;
  m.pitchspeed = -2.5F;
  m.yawspeed = 1.0F;
  return m;
}
LocalPositionNed sample_local_position() {
  LocalPositionNed m;
  m.time_boot_ms = 987654;
  m.x = 1.5F;
  m.y = -2.25F;
  m.z = -10.0F;
  m.vx = 0.75F;
  m.vy = -0.5F;
  m.vz = 0.0625F;
  return m;
}
SetPositionTargetLocalNed sample_set_position_target() {
  SetPositionTargetLocalNed m;
  m.time_boot_ms = 4242;
  m.target_system = 1;
  m.target_component = 1;
  m.coordinate_frame = mav::kFrameLocalNed;
  m.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
  m.vx = 1.25F;
  m.vy = -0.75F;
  m.vz = 0.5F;
  m.yaw = 1.5F;
  return m;
}
ObstacleDistance sample_obstacle_distance() {
  ObstacleDistance m;
  m.time_usec = 1234567890123ULL;
  m.sensor_type = mav::kDistanceSensorUnknown;
  for (std::size_t i = 0; i < ObstacleDistance::kCells; ++i) {
    m.distances[i] = i < 8 ? static_cast<std::uint16_t>(100 + 25 * i) : (i < 64 ? 501 : ObstacleDistance::kUnknown);
  }
  m.increment = 0;
  m.min_distance = 20;
  m.max_distance = 500;
  m.increment_f = 2.5F;
  m.angle_offset = -90.0F;
  m.frame = mav::kFrameBodyFrd;
  return m;
}
Odometry sample_odometry() {
  Odometry m;
  m.time_usec = 5000000001ULL;
  m.frame_id = mav::kFrameLocalNed;
  m.child_frame_id = mav::kFrameBodyFrd;
  m.x = 1.0F;
  m.y = 2.0F;
  m.z = -3.0F;
  m.q = {1.0F, 0.0F, 0.0F, 0.5F};
  m.vx = 0.25F;
  m.vy = -0.25F;
  m.vz = 0.125F;
  m.rollspeed = 0.01171875F;
  m.pitchspeed = -0.5F;
  m.yawspeed = 0.75F;
  m.pose_covariance.fill(0.0F);
  m.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  m.velocity_covariance.fill(0.0F);
  m.velocity_covariance[0] = 0.5F;
  m.velocity_covariance[20] = 0.25F;
  m.reset_counter = 3;
  m.estimator_type = 6;
  m.quality = -1;
  return m;
}
CommandLong sample_command_long() {
  CommandLong m;
  m.target_system = 1;
  m.target_component = 1;
  m.command = mav::kCmdComponentArmDisarm;
  m.confirmation = 0;
  m.param1 = 1.0F;
  return m;
}
CommandAck sample_command_ack_full() {
  CommandAck m;
  m.command = mav::kCmdDoSetMode;
  m.result = mav::kResultFailed;
  m.progress = 50;
  m.result_param2 = -7;
  m.target_system = 255;
  m.target_component = 190;
  return m;
}

// ---- Frames from an independent implementation ----
// node-mavlink 2.3.0 with mavlink-mappings 1.0.21 (generated from common.xml),
// MavLinkProtocolV2(sysid 1, compid 191).serialize(message, seq) with the
// sample values above (COMMAND_ACK base: command 176, result 2; the signed
// one is in codec_test.cpp).
// HEARTBEAT seq 0
constexpr std::array<std::uint8_t, 21> kHeartbeatFrame{{
    0xfd, 0x09, 0x00, 0x00, 0x00, 0x01, 0xbf, 0x00, 0x00, 0x00, 0x00, 0x00, 0x06, 0x00, 0x02, 0x0c,
    0x89, 0x04, 0x03, 0xb2, 0x60,
}};
// ATTITUDE seq 1
constexpr std::array<std::uint8_t, 40> kAttitudeFrame{{
    0xfd, 0x1c, 0x00, 0x00, 0x01, 0x01, 0xbf, 0x1e, 0x00, 0x00, 0x40, 0xe2, 0x01, 0x00, 0x00, 0x00,
    0x00, 0x3f, 0x00, 0x00, 0x80, 0xbe, 0x00, 0x00, 0x40, 0x40, 0x00, 0x00, 0x00, 0x3e, 0x00, 0x00,
    0x20, 0xc0, 0x00, 0x00, 0x80, 0x3f, 0xfb, 0x52,
}};
// LOCAL_POSITION_NED seq 2
constexpr std::array<std::uint8_t, 40> kLocalPositionNedFrame{{
    0xfd, 0x1c, 0x00, 0x00, 0x02, 0x01, 0xbf, 0x20, 0x00, 0x00, 0x06, 0x12, 0x0f, 0x00, 0x00, 0x00,
    0xc0, 0x3f, 0x00, 0x00, 0x10, 0xc0, 0x00, 0x00, 0x20, 0xc1, 0x00, 0x00, 0x40, 0x3f, 0x00, 0x00,
    0x00, 0xbf, 0x00, 0x00, 0x80, 0x3d, 0x2a, 0x65,
}};
// SET_POSITION_TARGET_LOCAL_NED seq 3
constexpr std::array<std::uint8_t, 65> kSetPositionTargetFrame{{
    0xfd, 0x35, 0x00, 0x00, 0x03, 0x01, 0xbf, 0x54, 0x00, 0x00, 0x92, 0x10, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xa0, 0x3f, 0x00, 0x00,
    0x40, 0xbf, 0x00, 0x00, 0x00, 0x3f, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0xc0, 0x3f, 0x00, 0x00, 0x00, 0x00, 0xc7, 0x09, 0x01, 0x01, 0x01, 0x64,
    0x15,
}};
// OBSTACLE_DISTANCE seq 4
constexpr std::array<std::uint8_t, 179> kObstacleDistanceFrame{{
    0xfd, 0xa7, 0x00, 0x00, 0x04, 0x01, 0xbf, 0x4a, 0x01, 0x00, 0xcb, 0x04, 0xfb, 0x71, 0x1f, 0x01,
    0x00, 0x00, 0x64, 0x00, 0x7d, 0x00, 0x96, 0x00, 0xaf, 0x00, 0xc8, 0x00, 0xe1, 0x00, 0xfa, 0x00,
    0x13, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01, 0xf5, 0x01,
    0xf5, 0x01, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff,
    0xff, 0xff, 0x14, 0x00, 0xf4, 0x01, 0x04, 0x00, 0x00, 0x00, 0x20, 0x40, 0x00, 0x00, 0xb4, 0xc2,
    0x0c, 0x21, 0xce,
}};
// ODOMETRY seq 5
constexpr std::array<std::uint8_t, 245> kOdometryFrame{{
    0xfd, 0xe9, 0x00, 0x00, 0x05, 0x01, 0xbf, 0x4b, 0x01, 0x00, 0x01, 0xf2, 0x05, 0x2a, 0x01, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x40, 0xc0, 0x00, 0x00,
    0x80, 0x3f, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3f, 0x00, 0x00,
    0x80, 0x3e, 0x00, 0x00, 0x80, 0xbe, 0x00, 0x00, 0x00, 0x3e, 0x00, 0x00, 0x40, 0x3c, 0x00, 0x00,
    0x00, 0xbf, 0x00, 0x00, 0x40, 0x3f, 0x00, 0x00, 0xc0, 0x7f, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3f, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3e, 0x01, 0x0c,
    0x03, 0x06, 0xff, 0xca, 0x06,
}};
// COMMAND_LONG seq 6
constexpr std::array<std::uint8_t, 44> kCommandLongFrame{{
    0xfd, 0x20, 0x00, 0x00, 0x06, 0x01, 0xbf, 0x4c, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3f, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x90, 0x01, 0x01, 0x01, 0xf1, 0xe7,
}};
// COMMAND_ACK no extensions seq 7
constexpr std::array<std::uint8_t, 15> kCommandAckBaseFrame{{
    0xfd, 0x03, 0x00, 0x00, 0x07, 0x01, 0xbf, 0x4d, 0x00, 0x00, 0xb0, 0x00, 0x02, 0xa9, 0xe7,
}};
// COMMAND_ACK with extensions seq 8
constexpr std::array<std::uint8_t, 22> kCommandAckFullFrame{{
    0xfd, 0x0a, 0x00, 0x00, 0x08, 0x01, 0xbf, 0x4d, 0x00, 0x00, 0xb0, 0x00, 0x04, 0x32, 0xf9, 0xff,
    0xff, 0xff, 0xff, 0xbe, 0xa0, 0xe6,
}};
template <class M, std::size_t N>
void expect_known_frame(const M& m, const std::array<std::uint8_t, N>& expected, std::uint8_t seq) {
  Encoder enc(1, 191);
  for (std::uint8_t i = 0; i < seq; ++i) {
    std::array<std::uint8_t, kMaxFrameLength> scratch{};
    (void)enc.frame(0, 0, nullptr, 0, scratch);
  }
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::size_t n = enc.encode(m, out);
  ASSERT_EQ(n, N) << M::kId;
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), out.begin())) << M::kId;

  Parser parser;
  int delivered = 0;
  parser.feed(expected.data(), expected.size(), [&](const Frame& f) {
    ++delivered;
    EXPECT_TRUE(f.is<M>());
    EXPECT_EQ(f.seq, seq);
    EXPECT_EQ(f.sysid, 1);
    EXPECT_EQ(f.compid, 191);
    EXPECT_EQ(f.payload_length, expected[1]);
    // Decoding then encoding gives the independent payload back, zero-filled.
    const auto again = payload_of(f.as<M>());
    EXPECT_TRUE(std::equal(again.begin(), again.begin() + M::kMaxLength, f.payload.begin())) << M::kId;
    EXPECT_TRUE(std::equal(expected.begin() + kHeaderLength, expected.begin() + kHeaderLength + expected[1],
                           again.begin()));
  });
  EXPECT_EQ(delivered, 1) << M::kId;
}

TEST(MavlinkMessages, FramesMatchAnIndependentEncoder) {
  expect_known_frame(sample_heartbeat(), kHeartbeatFrame, 0);
  expect_known_frame(sample_attitude(), kAttitudeFrame, 1);
  expect_known_frame(sample_local_position(), kLocalPositionNedFrame, 2);
  expect_known_frame(sample_set_position_target(), kSetPositionTargetFrame, 3);
  expect_known_frame(sample_obstacle_distance(), kObstacleDistanceFrame, 4);
  expect_known_frame(sample_odometry(), kOdometryFrame, 5);
  expect_known_frame(sample_command_long(), kCommandLongFrame, 6);
  CommandAck base;
  base.command = mav::kCmdDoSetMode;
  base.result = mav::kResultDenied;
  expect_known_frame(base, kCommandAckBaseFrame, 7);
  expect_known_frame(sample_command_ack_full(), kCommandAckFullFrame, 8);
}

// ---- The wire layout, field by field, from the XML offsets ----

TEST(MavlinkMessages, HeartbeatLayout) {
  const Heartbeat m = sample_heartbeat();
  const auto p = payload_of(m);
  const Layout l = layout_of("HEARTBEAT");
  EXPECT_EQ(le<std::uint32_t>(p.data(), l.at("custom_mode")), m.custom_mode);
  EXPECT_EQ(p[l.at("type")], m.type);
  EXPECT_EQ(p[l.at("autopilot")], m.autopilot);
  EXPECT_EQ(p[l.at("base_mode")], m.base_mode);
  EXPECT_EQ(p[l.at("system_status")], m.system_status);
  EXPECT_EQ(p[l.at("mavlink_version")], m.mavlink_version);
}

TEST(MavlinkMessages, AttitudeAndLocalPositionLayout) {
  const Attitude a = sample_attitude();
  const auto pa = payload_of(a);
  const Layout la = layout_of("ATTITUDE");
  EXPECT_EQ(le<std::uint32_t>(pa.data(), la.at("time_boot_ms")), a.time_boot_ms);
  EXPECT_EQ(le<float>(pa.data(), la.at("roll")), a.roll);
  EXPECT_EQ(le<float>(pa.data(), la.at("pitch")), a.pitch);
  EXPECT_EQ(le<float>(pa.data(), la.at("yaw")), a.yaw);
  EXPECT_EQ(le<float>(pa.data(), la.at("rollspeed")), a.rollspeed);
  EXPECT_EQ(le<float>(pa.data(), la.at("pitchspeed")), a.pitchspeed);
  EXPECT_EQ(le<float>(pa.data(), la.at("yawspeed")), a.yawspeed);

  const LocalPositionNed n = sample_local_position();
  const auto pn = payload_of(n);
  const Layout ln = layout_of("LOCAL_POSITION_NED");
  EXPECT_EQ(le<std::uint32_t>(pn.data(), ln.at("time_boot_ms")), n.time_boot_ms);
  EXPECT_EQ(le<float>(pn.data(), ln.at("x")), n.x);
  EXPECT_EQ(le<float>(pn.data(), ln.at("y")), n.y);
  EXPECT_EQ(le<float>(pn.data(), ln.at("z")), n.z);
  EXPECT_EQ(le<float>(pn.data(), ln.at("vx")), n.vx);
  EXPECT_EQ(le<float>(pn.data(), ln.at("vy")), n.vy);
  EXPECT_EQ(le<float>(pn.data(), ln.at("vz")), n.vz);
}

TEST(MavlinkMessages, SetPositionTargetLayout) {
  SetPositionTargetLocalNed m = sample_set_position_target();
  m.x = 1.0F;
  m.y = 2.0F;
  m.z = 3.0F;
  m.afx = 4.0F;
  m.afy = 5.0F;
  m.afz = 6.0F;
  m.yaw_rate = 7.0F;
  m.target_system = 9;
  m.target_component = 10;
  m.coordinate_frame = mav::kFrameBodyNed;
  const auto p = payload_of(m);
  const Layout l = layout_of("SET_POSITION_TARGET_LOCAL_NED");
  EXPECT_EQ(le<std::uint32_t>(p.data(), l.at("time_boot_ms")), m.time_boot_ms);
  EXPECT_EQ(le<float>(p.data(), l.at("x")), m.x);
  EXPECT_EQ(le<float>(p.data(), l.at("y")), m.y);
  EXPECT_EQ(le<float>(p.data(), l.at("z")), m.z);
  EXPECT_EQ(le<float>(p.data(), l.at("vx")), m.vx);
  EXPECT_EQ(le<float>(p.data(), l.at("vy")), m.vy);
  EXPECT_EQ(le<float>(p.data(), l.at("vz")), m.vz);
  EXPECT_EQ(le<float>(p.data(), l.at("afx")), m.afx);
  EXPECT_EQ(le<float>(p.data(), l.at("afy")), m.afy);
  EXPECT_EQ(le<float>(p.data(), l.at("afz")), m.afz);
  EXPECT_EQ(le<float>(p.data(), l.at("yaw")), m.yaw);
  EXPECT_EQ(le<float>(p.data(), l.at("yaw_rate")), m.yaw_rate);
  EXPECT_EQ(le<std::uint16_t>(p.data(), l.at("type_mask")), m.type_mask);
  EXPECT_EQ(p[l.at("target_system")], m.target_system);
  EXPECT_EQ(p[l.at("target_component")], m.target_component);
  EXPECT_EQ(p[l.at("coordinate_frame")], m.coordinate_frame);
}

TEST(MavlinkMessages, ObstacleDistanceLayout) {
  const ObstacleDistance m = sample_obstacle_distance();
  const auto p = payload_of(m);
  const Layout l = layout_of("OBSTACLE_DISTANCE");
  EXPECT_EQ(le<std::uint64_t>(p.data(), l.at("time_usec")), m.time_usec);
  for (std::size_t i = 0; i < ObstacleDistance::kCells; ++i) {
    EXPECT_EQ(le<std::uint16_t>(p.data(), l.at("distances") + 2 * i), m.distances[i]) << i;
  }
  EXPECT_EQ(le<std::uint16_t>(p.data(), l.at("min_distance")), m.min_distance);
  EXPECT_EQ(le<std::uint16_t>(p.data(), l.at("max_distance")), m.max_distance);
  EXPECT_EQ(p[l.at("sensor_type")], m.sensor_type);
  EXPECT_EQ(p[l.at("increment")], m.increment);
  EXPECT_EQ(le<float>(p.data(), l.at("increment_f")), m.increment_f);
  EXPECT_EQ(le<float>(p.data(), l.at("angle_offset")), m.angle_offset);
  EXPECT_EQ(p[l.at("frame")], m.frame);
}

TEST(MavlinkMessages, OdometryLayout) {
  const Odometry m = sample_odometry();
  const auto p = payload_of(m);
  const Layout l = layout_of("ODOMETRY");
  EXPECT_EQ(le<std::uint64_t>(p.data(), l.at("time_usec")), m.time_usec);
  EXPECT_EQ(le<float>(p.data(), l.at("x")), m.x);
  EXPECT_EQ(le<float>(p.data(), l.at("y")), m.y);
  EXPECT_EQ(le<float>(p.data(), l.at("z")), m.z);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(le<float>(p.data(), l.at("q") + 4 * i), m.q[i]);
  EXPECT_EQ(le<float>(p.data(), l.at("vx")), m.vx);
  EXPECT_EQ(le<float>(p.data(), l.at("vy")), m.vy);
  EXPECT_EQ(le<float>(p.data(), l.at("vz")), m.vz);
  EXPECT_EQ(le<float>(p.data(), l.at("rollspeed")), m.rollspeed);
  EXPECT_EQ(le<float>(p.data(), l.at("pitchspeed")), m.pitchspeed);
  EXPECT_EQ(le<float>(p.data(), l.at("yawspeed")), m.yawspeed);
  for (std::size_t i = 0; i < 21; ++i) {
    EXPECT_TRUE(same_bits(le<float>(p.data(), l.at("pose_covariance") + 4 * i), m.pose_covariance[i])) << i;
    EXPECT_TRUE(same_bits(le<float>(p.data(), l.at("velocity_covariance") + 4 * i), m.velocity_covariance[i])) << i;
  }
  EXPECT_EQ(p[l.at("frame_id")], m.frame_id);
  EXPECT_EQ(p[l.at("child_frame_id")], m.child_frame_id);
  EXPECT_EQ(p[l.at("reset_counter")], m.reset_counter);
  EXPECT_EQ(p[l.at("estimator_type")], m.estimator_type);
  EXPECT_EQ(le<std::int8_t>(p.data(), l.at("quality")), m.quality);
}

TEST(MavlinkMessages, CommandLayout) {
  CommandLong c = sample_command_long();
  c.param2 = 2.0F;
  c.param3 = 3.0F;
  c.param4 = 4.0F;
  c.param5 = 5.0F;
  c.param6 = 6.0F;
  c.param7 = 7.0F;
  c.confirmation = 2;
  const auto pc = payload_of(c);
  const Layout lc = layout_of("COMMAND_LONG");
  EXPECT_EQ(le<float>(pc.data(), lc.at("param1")), c.param1);
  EXPECT_EQ(le<float>(pc.data(), lc.at("param2")), c.param2);
  EXPECT_EQ(le<float>(pc.data(), lc.at("param3")), c.param3);
  EXPECT_EQ(le<float>(pc.data(), lc.at("param4")), c.param4);
  EXPECT_EQ(le<float>(pc.data(), lc.at("param5")), c.param5);
  EXPECT_EQ(le<float>(pc.data(), lc.at("param6")), c.param6);
  EXPECT_EQ(le<float>(pc.data(), lc.at("param7")), c.param7);
  EXPECT_EQ(le<std::uint16_t>(pc.data(), lc.at("command")), c.command);
  EXPECT_EQ(pc[lc.at("target_system")], c.target_system);
  EXPECT_EQ(pc[lc.at("target_component")], c.target_component);
  EXPECT_EQ(pc[lc.at("confirmation")], c.confirmation);

  const CommandAck a = sample_command_ack_full();
  const auto pa = payload_of(a);
  const Layout la = layout_of("COMMAND_ACK");
  EXPECT_EQ(la.at("result_param2"), 4U);  // extensions are not realigned
  EXPECT_EQ(le<std::uint16_t>(pa.data(), la.at("command")), a.command);
  EXPECT_EQ(pa[la.at("result")], a.result);
  EXPECT_EQ(pa[la.at("progress")], a.progress);
  EXPECT_EQ(le<std::int32_t>(pa.data(), la.at("result_param2")), a.result_param2);
  EXPECT_EQ(pa[la.at("target_system")], a.target_system);
  EXPECT_EQ(pa[la.at("target_component")], a.target_component);
}

// ---- Round trips through the framer and the parser ----

template <class M>
M round_trip(const M& m, std::size_t* wire_payload_length = nullptr) {
  Encoder enc(42, 200);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::size_t n = enc.encode(m, out);
  Parser parser;
  M got{};
  int delivered = 0;
  parser.feed(out.data(), n, [&](const Frame& f) {
    ++delivered;
    EXPECT_TRUE(f.is<M>());
    EXPECT_EQ(f.sysid, 42);
    EXPECT_EQ(f.compid, 200);
    EXPECT_EQ(f.raw_length, n);
    EXPECT_FALSE(f.is_signed);
    // Zero-filled past what was sent, to the whole payload array.
    for (std::size_t i = f.payload_length; i < f.payload.size(); ++i) EXPECT_EQ(f.payload[i], 0) << i;
    if (wire_payload_length != nullptr) *wire_payload_length = f.payload_length;
    got = f.as<M>();
  });
  EXPECT_EQ(delivered, 1);
  EXPECT_EQ(parser.stats().frames, 1U);
  EXPECT_EQ(parser.stats().frame_bytes, n);
  return got;
}

TEST(MavlinkRoundTrip, Heartbeat) {
  const Heartbeat m = sample_heartbeat();
  const Heartbeat r = round_trip(m);
  EXPECT_EQ(r.custom_mode, m.custom_mode);
  EXPECT_EQ(r.type, m.type);
  EXPECT_EQ(r.autopilot, m.autopilot);
  EXPECT_EQ(r.base_mode, m.base_mode);
  EXPECT_EQ(r.system_status, m.system_status);
  EXPECT_EQ(r.mavlink_version, m.mavlink_version);
}

TEST(MavlinkRoundTrip, AttitudeAndLocalPosition) {
  Attitude a = sample_attitude();
  a.roll = -3.14159F;
  a.yawspeed = std::numeric_limits<float>::infinity();
  const Attitude ra = round_trip(a);
  EXPECT_EQ(ra.time_boot_ms, a.time_boot_ms);
  EXPECT_EQ(ra.roll, a.roll);
  EXPECT_EQ(ra.pitch, a.pitch);
  EXPECT_EQ(ra.yaw, a.yaw);
  EXPECT_EQ(ra.rollspeed, a.rollspeed);
  EXPECT_EQ(ra.pitchspeed, a.pitchspeed);
  EXPECT_EQ(ra.yawspeed, a.yawspeed);

  LocalPositionNed n = sample_local_position();
  n.time_boot_ms = 0xFFFFFFFFU;
  n.vz = -1e-30F;
  const LocalPositionNed rn = round_trip(n);
  EXPECT_EQ(rn.time_boot_ms, n.time_boot_ms);
  EXPECT_EQ(rn.x, n.x);
  EXPECT_EQ(rn.y, n.y);
  EXPECT_EQ(rn.z, n.z);
  EXPECT_EQ(rn.vx, n.vx);
  EXPECT_EQ(rn.vy, n.vy);
  EXPECT_EQ(rn.vz, n.vz);
}

TEST(MavlinkRoundTrip, SetPositionTarget) {
  SetPositionTargetLocalNed m = sample_set_position_target();
  m.type_mask = SetPositionTargetLocalNed::kPositionYaw;
  m.x = 10.5F;
  m.y = -3.25F;
  m.z = -2.0F;
  m.afz = 0.1F;
  m.yaw_rate = -0.2F;
  m.coordinate_frame = mav::kFrameBodyFrd;
  const SetPositionTargetLocalNed r = round_trip(m);
  EXPECT_EQ(r.time_boot_ms, m.time_boot_ms);
  EXPECT_EQ(r.x, m.x);
  EXPECT_EQ(r.y, m.y);
  EXPECT_EQ(r.z, m.z);
  EXPECT_EQ(r.vx, m.vx);
  EXPECT_EQ(r.vy, m.vy);
  EXPECT_EQ(r.vz, m.vz);
  EXPECT_EQ(r.afx, m.afx);
  EXPECT_EQ(r.afy, m.afy);
  EXPECT_EQ(r.afz, m.afz);
  EXPECT_EQ(r.yaw, m.yaw);
  EXPECT_EQ(r.yaw_rate, m.yaw_rate);
  EXPECT_EQ(r.type_mask, m.type_mask);
  EXPECT_EQ(r.target_system, m.target_system);
  EXPECT_EQ(r.target_component, m.target_component);
  EXPECT_EQ(r.coordinate_frame, m.coordinate_frame);
  EXPECT_EQ(SetPositionTargetLocalNed::kVelocityYaw, 2503);
  EXPECT_EQ(SetPositionTargetLocalNed::kPositionYaw, 2552);
}

TEST(MavlinkRoundTrip, ObstacleDistanceWithExtensions) {
  const ObstacleDistance m = sample_obstacle_distance();
  std::size_t wire = 0;
  const ObstacleDistance r = round_trip(m, &wire);
  EXPECT_EQ(wire, ObstacleDistance::kMaxLength);
  EXPECT_EQ(r.time_usec, m.time_usec);
  EXPECT_EQ(r.distances, m.distances);
  EXPECT_EQ(r.min_distance, m.min_distance);
  EXPECT_EQ(r.max_distance, m.max_distance);
  EXPECT_EQ(r.sensor_type, m.sensor_type);
  EXPECT_EQ(r.increment, m.increment);
  EXPECT_EQ(r.increment_f, m.increment_f);
  EXPECT_EQ(r.angle_offset, m.angle_offset);
  EXPECT_EQ(r.frame, m.frame);
}

TEST(MavlinkRoundTrip, OdometryWithNanCovarianceAndExtensions) {
  Odometry m = sample_odometry();
  m.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  const Odometry r = round_trip(m);
  EXPECT_EQ(r.time_usec, m.time_usec);
  EXPECT_EQ(r.x, m.x);
  EXPECT_EQ(r.y, m.y);
  EXPECT_EQ(r.z, m.z);
  EXPECT_EQ(r.q, m.q);
  EXPECT_EQ(r.vx, m.vx);
  EXPECT_EQ(r.vy, m.vy);
  EXPECT_EQ(r.vz, m.vz);
  EXPECT_EQ(r.rollspeed, m.rollspeed);
  EXPECT_EQ(r.pitchspeed, m.pitchspeed);
  EXPECT_EQ(r.yawspeed, m.yawspeed);
  EXPECT_TRUE(std::isnan(r.pose_covariance[0]));
  EXPECT_TRUE(std::isnan(r.velocity_covariance[0]));
  for (std::size_t i = 1; i < 21; ++i) {
    EXPECT_EQ(r.pose_covariance[i], m.pose_covariance[i]);
    EXPECT_EQ(r.velocity_covariance[i], m.velocity_covariance[i]);
  }
  EXPECT_EQ(r.frame_id, m.frame_id);
  EXPECT_EQ(r.child_frame_id, m.child_frame_id);
  EXPECT_EQ(r.reset_counter, m.reset_counter);
  EXPECT_EQ(r.estimator_type, m.estimator_type);
  EXPECT_EQ(r.quality, m.quality);
}

TEST(MavlinkRoundTrip, CommandLongAndAck) {
  CommandLong c = sample_command_long();
  c.command = mav::kCmdDoSetMode;
  c.param1 = static_cast<float>(mav::kModeFlagCustomModeEnabled);
  c.param2 = static_cast<float>(mav::kCopterModeGuided);
  c.param7 = -0.5F;
  c.confirmation = 3;
  const CommandLong rc = round_trip(c);
  EXPECT_EQ(rc.param1, c.param1);
  EXPECT_EQ(rc.param2, c.param2);
  EXPECT_EQ(rc.param3, c.param3);
  EXPECT_EQ(rc.param4, c.param4);
  EXPECT_EQ(rc.param5, c.param5);
  EXPECT_EQ(rc.param6, c.param6);
  EXPECT_EQ(rc.param7, c.param7);
  EXPECT_EQ(rc.command, c.command);
  EXPECT_EQ(rc.target_system, c.target_system);
  EXPECT_EQ(rc.target_component, c.target_component);
  EXPECT_EQ(rc.confirmation, c.confirmation);

  const CommandAck a = sample_command_ack_full();
  std::size_t wire = 0;
  const CommandAck ra = round_trip(a, &wire);
  EXPECT_EQ(wire, CommandAck::kMaxLength);
  EXPECT_EQ(ra.command, a.command);
  EXPECT_EQ(ra.result, a.result);
  EXPECT_EQ(ra.progress, a.progress);
  EXPECT_EQ(ra.result_param2, a.result_param2);
  EXPECT_EQ(ra.target_system, a.target_system);
  EXPECT_EQ(ra.target_component, a.target_component);
}

// ---- Truncation and zero-fill ----

TEST(MavlinkTruncation, CommandAckWithoutExtensionsIsThreeBytes) {
  CommandAck a;
  a.command = mav::kCmdComponentArmDisarm;
  a.result = mav::kResultTemporarilyRejected;
  std::size_t wire = 0;
  const CommandAck r = round_trip(a, &wire);
  EXPECT_EQ(wire, 3U);
  EXPECT_EQ(r.command, a.command);
  EXPECT_EQ(r.result, a.result);
  EXPECT_EQ(r.progress, 0);
  EXPECT_EQ(r.result_param2, 0);
  EXPECT_EQ(r.target_system, 0);
  EXPECT_EQ(r.target_component, 0);
}

TEST(MavlinkTruncation, TrailingZeroFieldsAreNotSent) {
  Heartbeat h = sample_heartbeat();
  h.system_status = 0;
  h.mavlink_version = 0;
  std::size_t wire = 0;
  const Heartbeat r = round_trip(h, &wire);
  EXPECT_EQ(wire, 7U);  // custom_mode, type, autopilot, base_mode
  EXPECT_EQ(r.base_mode, h.base_mode);
  EXPECT_EQ(r.system_status, 0);
  EXPECT_EQ(r.mavlink_version, 0);
}

TEST(MavlinkTruncation, AllZeroPayloadKeepsOneByte) {
  Heartbeat h;
  h.mavlink_version = 0;
  Encoder enc(1, 1);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::size_t n = enc.encode(h, out);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(n, kHeaderLength + 1 + kChecksumLength);
  std::size_t wire = 0;
  const Heartbeat r = round_trip(h, &wire);
  EXPECT_EQ(wire, 1U);
  EXPECT_EQ(r.custom_mode, 0U);
  // frame() with no payload at all still sends one byte.
  const std::size_t empty = enc.frame(Heartbeat::kId, Heartbeat::kCrcExtra, nullptr, 0, out);
  EXPECT_EQ(out[1], 1);
  EXPECT_EQ(out[kHeaderLength], 0);
  EXPECT_EQ(empty, kHeaderLength + 1 + kChecksumLength);
}

TEST(MavlinkTruncation, OlderSenderWithoutExtensionsDecodesZeros) {
  // A sender built before the extensions existed sends the base fields only
  // (min_length bytes), with CRC_EXTRA unchanged (extensions are not in it).
  ObstacleDistance od = sample_obstacle_distance();
  od.increment = 5;  // the last base byte, so the base is not truncated further
  std::array<std::uint8_t, kMaxPayloadLength> payload{};
  (void)od.encode(payload.data());
  Encoder enc(1, 1);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  std::size_t n = enc.frame(ObstacleDistance::kId, ObstacleDistance::kCrcExtra, payload.data(), 158, out);
  Parser parser;
  int delivered = 0;
  parser.feed(out.data(), n, [&](const Frame& f) {
    ++delivered;
    EXPECT_EQ(f.payload_length, 158);
    const ObstacleDistance r = f.as<ObstacleDistance>();
    EXPECT_EQ(r.distances, od.distances);
    EXPECT_EQ(r.increment, 5);
    EXPECT_EQ(r.increment_f, 0.0F);
    EXPECT_EQ(r.angle_offset, 0.0F);
    EXPECT_EQ(r.frame, 0);
  });

  Odometry o = sample_odometry();
  o.child_frame_id = 12;
  (void)o.encode(payload.data());
  n = enc.frame(Odometry::kId, Odometry::kCrcExtra, payload.data(), 230, out);
  parser.feed(out.data(), n, [&](const Frame& f) {
    ++delivered;
    EXPECT_EQ(f.payload_length, 230);
    const Odometry r = f.as<Odometry>();
    EXPECT_TRUE(std::isnan(r.pose_covariance[0]));
    EXPECT_EQ(r.child_frame_id, 12);
    EXPECT_EQ(r.reset_counter, 0);
    EXPECT_EQ(r.estimator_type, 0);
    EXPECT_EQ(r.quality, 0);
  });
  EXPECT_EQ(delivered, 2);
}

TEST(MavlinkMessages, DecodeReadsUnalignedPayloads) {
  // decode() takes any address: the payload of a frame in a byte stream.
  const Odometry m = sample_odometry();
  std::array<std::uint8_t, kMaxPayloadLength + 1> buffer{};
  (void)m.encode(buffer.data() + 1);
  const Odometry r = Odometry::decode(buffer.data() + 1);
  EXPECT_EQ(r.time_usec, m.time_usec);
  EXPECT_EQ(r.q, m.q);
  EXPECT_EQ(r.quality, m.quality);
}

}  // namespace
}  // namespace tgboa::mavlink
