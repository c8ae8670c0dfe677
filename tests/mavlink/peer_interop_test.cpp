// tgboa's MAVLink 2 codec against an independent implementation: node-mavlink
// (npm, ArduPilot's organisation), pinned in tests/mavlink/peer and installed
// by tools/setup. Every message our Encoder builds must decode in
// node-mavlink with no CRC error and the same field values; every frame
// node-mavlink builds (truncated payloads, extensions set and unset) must
// parse in our Parser with the same values. Floats are compared as float32
// (both sides carry float32 on the wire). A missing peer fails the test,
// never skips it: CI installs it.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <map>
#include <atomic>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "support/run_process.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"
#include "tgboa/mavlink/signing.hpp"

namespace tgboa::mavlink {
namespace {

using nlohmann::json;
using testing::run_command;
using testing::shell_quote;

const std::string kPeerDir = std::string(TGBOA_SOURCE_DIR) + "/tests/mavlink/peer";
// Each node process is bounded; node starts in ~0.1 s, the scripts run in well under a second.
constexpr int kChildTimeoutSeconds = 60;

// Empty when node and the peer's node_modules are there, else the one line to print.
std::string peer_missing() {
  if (run_command("command -v node").exit_code != 0) {
    return "node is not installed: run tools/setup (it installs nodejs and the node-mavlink peer)";
  }
  if (!std::filesystem::exists(kPeerDir + "/node_modules/node-mavlink/package.json")) {
    return "tests/mavlink/peer/node_modules is missing: run tools/setup (npm ci of the pinned node-mavlink)";
  }
  return "";
}

testing::ProcessResult run_peer(const std::string& script, const std::string& args) {
  return run_command("timeout -k 5 " + std::to_string(kChildTimeoutSeconds) + " node " +
                     shell_quote(kPeerDir + "/" + script) + " " + args);
}

// A UDP socket on 127.0.0.1 with an ephemeral port (its address in local)
// whose receives time out after timeout_us; -1 when the OS refuses.
int bind_loopback_udp(sockaddr_in& local, long timeout_us) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return -1;
  local = sockaddr_in{};
  local.sin_family = AF_INET;
  local.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof local;
  const timeval tv{0, timeout_us};
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&local), sizeof local) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) != 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::vector<json> json_lines(const std::string& text) {
  std::vector<json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(json::parse(line));
  }
  return out;
}

// --- Our messages as JSON, with common.xml's field names. Floats are numbers
// (exact as double) or, when not finite, "NaN"/"Infinity"/"-Infinity", as the
// peer writes them.
json f32(float v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return static_cast<double>(v);
}
template <std::size_t N>
json f32(const std::array<float, N>& a) {
  json out = json::array();
  for (const float v : a) out.push_back(f32(v));
  return out;
}
template <std::size_t N>
json u16(const std::array<std::uint16_t, N>& a) {
  json out = json::array();
  for (const std::uint16_t v : a) out.push_back(v);
  return out;
}

json fields(const Heartbeat& m) {
  return {{"custom_mode", m.custom_mode}, {"type", m.type},
          {"autopilot", m.autopilot},     {"base_mode", m.base_mode},
          {"system_status", m.system_status}, {"mavlink_version", m.mavlink_version}};
}
json fields(const Attitude& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"roll", f32(m.roll)},           {"pitch", f32(m.pitch)},
          {"yaw", f32(m.yaw)},              {"rollspeed", f32(m.rollspeed)}, {"pitchspeed", f32(m.pitchspeed)},
          {"yawspeed", f32(m.yawspeed)}};
}
json fields(const LocalPositionNed& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"x", f32(m.x)},   {"y", f32(m.y)},  {"z", f32(m.z)},
          {"vx", f32(m.vx)},                {"vy", f32(m.vy)}, {"vz", f32(m.vz)}};
}
json fields(const SetPositionTargetLocalNed& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"x", f32(m.x)},     {"y", f32(m.y)},
          {"z", f32(m.z)},                  {"vx", f32(m.vx)},   {"vy", f32(m.vy)},
          {"vz", f32(m.vz)},                {"afx", f32(m.afx)}, {"afy", f32(m.afy)},
          {"afz", f32(m.afz)},              {"yaw", f32(m.yaw)}, {"yaw_rate", f32(m.yaw_rate)},
          {"type_mask", m.type_mask},       {"target_system", m.target_system},
          {"target_component", m.target_component}, {"coordinate_frame", m.coordinate_frame}};
}
json fields(const ObstacleDistance& m) {
  return {{"time_usec", m.time_usec},       {"distances", u16(m.distances)},
          {"min_distance", m.min_distance}, {"max_distance", m.max_distance},
          {"sensor_type", m.sensor_type},   {"increment", m.increment},
          {"increment_f", f32(m.increment_f)}, {"angle_offset", f32(m.angle_offset)},
          {"frame", m.frame}};
}
json fields(const Odometry& m) {
  return {{"time_usec", m.time_usec},
          {"x", f32(m.x)},
          {"y", f32(m.y)},
          {"z", f32(m.z)},
          {"q", f32(m.q)},
          {"vx", f32(m.vx)},
          {"vy", f32(m.vy)},
          {"vz", f32(m.vz)},
          {"rollspeed", f32(m.rollspeed)},
          {"pitchspeed", f32(m.pitchspeed)},
          {"yawspeed", f32(m.yawspeed)},
          {"pose_covariance", f32(m.pose_covariance)},
          {"velocity_covariance", f32(m.velocity_covariance)},
          {"frame_id", m.frame_id},
          {"child_frame_id", m.child_frame_id},
          {"reset_counter", m.reset_counter},
          {"estimator_type", m.estimator_type},
          {"quality", m.quality}};
}
json fields(const CommandLong& m) {
  return {{"param1", f32(m.param1)},  {"param2", f32(m.param2)}, {"param3", f32(m.param3)},
          {"param4", f32(m.param4)},  {"param5", f32(m.param5)}, {"param6", f32(m.param6)},
          {"param7", f32(m.param7)},  {"command", m.command},    {"target_system", m.target_system},
          {"target_component", m.target_component}, {"confirmation", m.confirmation}};
}
json fields(const CommandAck& m) {
  return {{"command", m.command},
          {"result", m.result},
          {"progress", m.progress},
          {"result_param2", m.result_param2},
          {"target_system", m.target_system},
          {"target_component", m.target_component}};
}

// Calls fn(message) with the frame decoded as its message type; false for an id not of our set.
template <class F>
bool visit(const Frame& frame, F&& fn) {
  switch (frame.msgid) {
    case Heartbeat::kId: fn(frame.as<Heartbeat>()); return true;
    case Attitude::kId: fn(frame.as<Attitude>()); return true;
    case LocalPositionNed::kId: fn(frame.as<LocalPositionNed>()); return true;
    case SetPositionTargetLocalNed::kId: fn(frame.as<SetPositionTargetLocalNed>()); return true;
    case ObstacleDistance::kId: fn(frame.as<ObstacleDistance>()); return true;
    case Odometry::kId: fn(frame.as<Odometry>()); return true;
    case CommandLong::kId: fn(frame.as<CommandLong>()); return true;
    case CommandAck::kId: fn(frame.as<CommandAck>()); return true;
    default: return false;
  }
}

float json_float(const json& j) {
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "NaN") return std::numeric_limits<float>::quiet_NaN();
    if (s == "Infinity") return std::numeric_limits<float>::infinity();
    if (s == "-Infinity") return -std::numeric_limits<float>::infinity();
    ADD_FAILURE() << "not a float: " << j;
    return 0;
  }
  return static_cast<float>(j.get<double>());
}

// The peer's value against ours; which fields are floats is ours to say
// (the peer writes 1.0 as 1).
void expect_same(const json& peer, const json& ours, const std::string& where) {
  if (ours.is_object()) {
    ASSERT_TRUE(peer.is_object()) << where << ": " << peer;
    EXPECT_EQ(peer.size(), ours.size()) << where << ": field sets differ\n peer " << peer << "\n ours " << ours;
    for (const auto& [key, value] : ours.items()) {
      ASSERT_TRUE(peer.contains(key)) << where << ": the peer has no field " << key;
      expect_same(peer[key], value, where + "." + key);
    }
    return;
  }
  if (ours.is_array()) {
    ASSERT_TRUE(peer.is_array() && peer.size() == ours.size()) << where << ": peer " << peer << ", ours " << ours;
    for (std::size_t i = 0; i < ours.size(); ++i) expect_same(peer[i], ours[i], where + "[" + std::to_string(i) + "]");
    return;
  }
  if (ours.is_number_float() || ours.is_string()) {
    ASSERT_TRUE(peer.is_number() || peer.is_string()) << where << ": " << peer;
    const float a = json_float(peer);
    const float b = json_float(ours);
    EXPECT_TRUE((std::isnan(a) && std::isnan(b)) || a == b)
        << where << ": peer " << peer << " (float32 " << a << "), ours " << ours << " (" << b << ")";
    return;
  }
  EXPECT_EQ(peer, ours) << where;
}

std::vector<std::uint8_t> from_hex(const std::string& hex) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

std::string to_hex(const std::uint8_t* p, std::size_t n) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    out += kDigits[p[i] >> 4];
    out += kDigits[p[i] & 0xF];
  }
  return out;
}

class PeerInterop : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string why = peer_missing();
    if (!why.empty()) GTEST_FAIL() << why;
    dir_ = testing::make_temp_dir("mavlink-peer");
  }
  void TearDown() override {
    if (!dir_.empty()) std::filesystem::remove_all(dir_);
  }
  std::string dir_;
};

// --- Our Encoder -> node-mavlink.

struct Sent {
  std::uint32_t msgid = 0;
  std::uint8_t sysid = 0, compid = 0, seq = 0, payload_length = 0;
  json fields;
  std::string what;
};

class Stream {
 public:
  template <class M>
  void put(Encoder& encoder, const M& m, const std::string& what) {
    std::array<std::uint8_t, kMaxFrameLength> out{};
    const std::uint8_t seq = encoder.next_seq();
    const std::size_t n = encoder.encode(m, out);
    ASSERT_GE(n, kHeaderLength + 1 + kChecksumLength) << what;
    bytes_.insert(bytes_.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
    sent_.push_back({M::kId, encoder.sysid(), encoder.compid(), seq, out[1], fields(m), what});
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }
  const std::vector<Sent>& sent() const { return sent_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::vector<Sent> sent_;
};

std::array<std::uint16_t, ObstacleDistance::kCells> mixed_distances(std::uint16_t seed) {
  std::array<std::uint16_t, ObstacleDistance::kCells> d{};
  for (std::size_t i = 0; i < d.size(); ++i) {
    d[i] = i % 11 == 0 ? ObstacleDistance::kUnknown
                       : (i % 5 == 0 ? 2001 : static_cast<std::uint16_t>(seed + 37 * i));
  }
  return d;
}

// One of each message, extensions set and unset, values that are not round.
void put_all(Stream& s, Encoder& e, int round) {
  const float k = 1.0F + 0.125F * static_cast<float>(round);
  Heartbeat hb;
  hb.type = mav::kTypeQuadrotor;
  hb.autopilot = mav::kAutopilotPx4;
  hb.base_mode = mav::kModeFlagCustomModeEnabled | mav::kModeFlagSafetyArmed;
  hb.custom_mode = mav::kPx4MainModeOffboard << mav::kPx4MainModeShift;
  hb.system_status = mav::kStateActive;
  s.put(e, hb, "heartbeat px4");
  Heartbeat companion;
  companion.type = mav::kTypeOnboardController;
  companion.autopilot = mav::kAutopilotInvalid;
  s.put(e, companion, "heartbeat onboard controller (zeros inside)");

  Attitude att;
  att.time_boot_ms = 123456789U + static_cast<std::uint32_t>(round);
  att.roll = 0.1F * k;
  att.pitch = -0.25F * k;
  att.yaw = 3.1F;
  att.rollspeed = -0.01F;
  att.pitchspeed = 0.02F;
  att.yawspeed = 1.5F * k;
  s.put(e, att, "attitude");
  att.rollspeed = att.pitchspeed = att.yawspeed = 0;
  s.put(e, att, "attitude zero rates (truncated)");

  LocalPositionNed pos;
  pos.time_boot_ms = 4000000000U;
  pos.x = 12.5F * k;
  pos.y = -3.75F;
  pos.z = -1.2F;
  pos.vx = 0.5F;
  pos.vy = -0.333F;
  pos.vz = 1e-7F;
  s.put(e, pos, "local position");

  SetPositionTargetLocalNed vel;
  vel.time_boot_ms = 55555;
  vel.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
  vel.vx = 1.5F * k;
  vel.vy = -0.5F;
  vel.vz = -0.25F;
  vel.yaw = 0.785398F;
  vel.target_system = 1;
  vel.target_component = 1;
  vel.coordinate_frame = mav::kFrameLocalNed;
  s.put(e, vel, "setpoint velocity+yaw");
  SetPositionTargetLocalNed p;
  p.time_boot_ms = 1;
  p.type_mask = SetPositionTargetLocalNed::kPositionYaw;
  p.x = 10;
  p.y = 2;
  p.z = -3;
  p.yaw = -1.2F;
  p.yaw_rate = 0.2F;
  p.afx = 7.7F;
  p.target_system = 1;
  p.coordinate_frame = mav::kFrameBodyFrd;
  s.put(e, p, "setpoint position+yaw body frd");

  ObstacleDistance od;
  od.time_usec = 1234567890123456789ULL + static_cast<std::uint64_t>(round);
  od.distances = mixed_distances(static_cast<std::uint16_t>(30 + round));
  od.min_distance = 20;
  od.max_distance = 2000;
  od.increment_f = 2.5F;
  od.angle_offset = -88.75F;
  od.frame = mav::kFrameBodyFrd;
  s.put(e, od, "obstacle distance with extensions");
  ObstacleDistance legacy = od;
  legacy.increment = 5;
  legacy.increment_f = 0;
  legacy.angle_offset = 0;
  legacy.frame = 0;
  s.put(e, legacy, "obstacle distance without extensions");

  Odometry odo;
  odo.time_usec = 18446744073709551615ULL - static_cast<std::uint64_t>(round);
  odo.x = 1;
  odo.y = 2;
  odo.z = -3 * k;
  odo.q = {0.7071068F, 0, 0, 0.7071068F};
  odo.vx = 0.1F;
  odo.vy = 0.2F;
  odo.vz = 0.3F;
  odo.rollspeed = 0.01F;
  odo.pitchspeed = -0.02F;
  odo.yawspeed = 0.03F;
  for (std::size_t i = 0; i < 21; ++i) {
    odo.pose_covariance[i] = 0.001F * static_cast<float>(i + 1);
    odo.velocity_covariance[i] = 0.01F * static_cast<float>(i + 1);
  }
  odo.reset_counter = 3;
  odo.estimator_type = 3;
  odo.quality = -1;
  s.put(e, odo, "odometry with extensions");
  Odometry unknown_cov;
  unknown_cov.time_usec = 100;
  unknown_cov.x = -5.5F;
  unknown_cov.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  unknown_cov.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  s.put(e, unknown_cov, "odometry without extensions, unknown covariance");

  CommandLong mode;
  mode.command = mav::kCmdDoSetMode;
  mode.param1 = mav::kModeFlagCustomModeEnabled;
  mode.param2 = static_cast<float>(mav::kPx4MainModeOffboard);
  mode.target_system = 1;
  mode.target_component = 1;
  s.put(e, mode, "command long do_set_mode");
  CommandLong arm;
  arm.command = mav::kCmdComponentArmDisarm;
  arm.param1 = 1;
  arm.param2 = 21196;
  arm.param7 = -1.5F * k;
  arm.target_system = 1;
  arm.target_component = 1;
  arm.confirmation = static_cast<std::uint8_t>(round);
  s.put(e, arm, "command long arm");

  CommandAck ack;
  ack.command = mav::kCmdDoSetMode;
  ack.result = mav::kResultAccepted;
  s.put(e, ack, "command ack without extensions");
  CommandAck full;
  full.command = mav::kCmdComponentArmDisarm;
  full.result = mav::kResultDenied;
  full.progress = 50;
  full.result_param2 = -7 - round;
  full.target_system = 42;
  full.target_component = 197;
  s.put(e, full, "command ack with extensions");
  s.put(e, CommandAck{}, "command ack all zero");
}

TEST_F(PeerInterop, EveryMessageOurEncoderBuildsDecodesInNodeMavlink) {
  Encoder autopilot(1, 1);
  Encoder companion(42, 197);
  // The companion's sequence starts near 255 so that it wraps in the stream.
  std::array<std::uint8_t, kMaxFrameLength> scratch{};
  while (companion.next_seq() != 250) (void)companion.encode(Heartbeat{}, scratch);
  Stream s;
  for (int round = 0; round < 3; ++round) {
    put_all(s, autopilot, round);
    put_all(s, companion, round);
  }
  const std::string path = dir_ + "/ours.bin";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(s.bytes().data()), static_cast<std::streamsize>(s.bytes().size()));
  }
  const auto r = run_peer("decode.mjs", shell_quote(path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_FALSE(lines.empty()) << r.err;
  const json& summary = lines.back();
  ASSERT_TRUE(summary.value("summary", false)) << summary;
  EXPECT_EQ(summary["crc_errors"], 0) << r.out;
  EXPECT_EQ(summary["unknown"], 0);
  EXPECT_EQ(summary["leftover_bytes"], 0);
  EXPECT_EQ(summary["bytes"], s.bytes().size());
  ASSERT_EQ(summary["packets"], s.sent().size()) << r.out;
  ASSERT_EQ(lines.size(), s.sent().size() + 1);
  for (std::size_t i = 0; i < s.sent().size(); ++i) {
    const Sent& sent = s.sent()[i];
    const json& got = lines[i];
    const std::string where = "frame " + std::to_string(i) + " (" + sent.what + ", sysid " +
                              std::to_string(sent.sysid) + ")";
    ASSERT_TRUE(got.value("crc_ok", false)) << where << ": " << got;
    EXPECT_EQ(got["msgid"], sent.msgid) << where;
    EXPECT_EQ(got["version"], 2) << where;
    EXPECT_EQ(got["sysid"], sent.sysid) << where;
    EXPECT_EQ(got["compid"], sent.compid) << where;
    EXPECT_EQ(got["seq"], sent.seq) << where;
    EXPECT_EQ(got["incompat_flags"], 0) << where;
    EXPECT_EQ(got["payload_length"], sent.payload_length) << where;
    expect_same(got["fields"], sent.fields, where);
  }
}

// --- node-mavlink -> our Parser.

struct PeerFrames {
  std::vector<json> expected;  // encode.mjs's lines, without the summary
  std::vector<std::uint8_t> bytes;
};

PeerFrames run_encode() {
  PeerFrames pf;
  const std::string dir = testing::make_temp_dir("mavlink-peer-encode");
  const std::string path = dir + "/peer.bin";
  const auto r = run_peer("encode.mjs", shell_quote(path));
  {
    std::ifstream in(path, std::ios::binary);
    pf.bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  auto lines = json_lines(r.out);
  if (lines.empty() || !lines.back().value("summary", false)) {
    ADD_FAILURE() << "encode.mjs printed no summary:\n" << r.out << r.err;
    return pf;
  }
  const json summary = lines.back();
  lines.pop_back();
  pf.expected = std::move(lines);
  EXPECT_EQ(summary["frames"], pf.expected.size());
  EXPECT_EQ(summary["bytes"], pf.bytes.size());
  return pf;
}

// encode.mjs's output is the same on every run: run it once for the tests that read it.
const PeerFrames& encode_with_peer() {
  static const PeerFrames frames = run_encode();
  return frames;
}

void expect_clean(const ParserStats& st, std::size_t frames, std::size_t bytes, const std::string& how) {
  EXPECT_EQ(st.frames, frames) << how;
  EXPECT_EQ(st.bytes, bytes) << how;
  EXPECT_EQ(st.bad_crc, 0U) << how;
  EXPECT_EQ(st.garbage_bytes, 0U) << how;
  EXPECT_EQ(st.unknown_id, 0U) << how;
  EXPECT_EQ(st.truncated, 0U) << how;
  EXPECT_EQ(st.v1_frames, 0U) << how;
  EXPECT_EQ(st.signed_dropped, 0U) << how;
  EXPECT_EQ(st.unknown_incompat, 0U) << how;
}

TEST_F(PeerInterop, EveryFrameNodeMavlinkBuildsParsesInOurParser) {
  const PeerFrames& pf = encode_with_peer();
  ASSERT_FALSE(pf.expected.empty());

  // The whole stream in one feed.
  Parser parser;
  std::vector<Frame> frames;
  parser.feed(pf.bytes.data(), pf.bytes.size(), [&](const Frame& f) { frames.push_back(f); });
  expect_clean(parser.stats(), pf.expected.size(), pf.bytes.size(), "one feed");
  ASSERT_EQ(frames.size(), pf.expected.size());

  for (std::size_t i = 0; i < frames.size(); ++i) {
    const json& want = pf.expected[i];
    const Frame& f = frames[i];
    const std::string where = "frame " + std::to_string(i) + " (" + want["case"].get<std::string>() + ")";
    EXPECT_EQ(f.msgid, want["msgid"]) << where;
    EXPECT_EQ(f.sysid, want["sysid"]) << where;
    EXPECT_EQ(f.compid, want["compid"]) << where;
    EXPECT_EQ(f.seq, want["seq"]) << where;
    EXPECT_EQ(f.payload_length, want["payload_length"]) << where;
    EXPECT_FALSE(f.is_signed) << where;
    EXPECT_EQ(to_hex(f.raw.data(), f.raw_length), want["frame_hex"].get<std::string>()) << where;
    json ours;
    ASSERT_TRUE(visit(f, [&](const auto& m) { ours = fields(m); })) << where << ": msgid " << f.msgid;
    expect_same(want["fields"], ours, where);
  }
}

// The same stream in odd-sized pieces and byte by byte: frames split across
// feeds are kept.
TEST_F(PeerInterop, NodeMavlinkStreamParsesInAnyChunking) {
  const PeerFrames& pf = encode_with_peer();
  ASSERT_FALSE(pf.expected.empty());
  for (const std::size_t chunk : {std::size_t{1}, std::size_t{7}, std::size_t{64}}) {
    Parser parser;
    std::size_t n = 0;
    std::vector<std::uint32_t> ids;
    for (std::size_t at = 0; at < pf.bytes.size(); at += chunk) {
      const std::size_t len = std::min(chunk, pf.bytes.size() - at);
      parser.feed(pf.bytes.data() + at, len, [&](const Frame& f) {
        ids.push_back(f.msgid);
        ++n;
      });
    }
    expect_clean(parser.stats(), pf.expected.size(), pf.bytes.size(), "chunk " + std::to_string(chunk));
    ASSERT_EQ(n, pf.expected.size()) << "chunk " << chunk;
    for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(ids[i], pf.expected[i]["msgid"]) << "chunk " << chunk;
  }
}

// Our Encoder, given the values node-mavlink decoded, builds the same bytes:
// same payload truncation, same layout, same header. Only the sequence
// number (the encoder owns it) and so the checksum may differ. One known
// difference: node-mavlink sends an all-zero payload as length 0, where the
// specification (and our encoder) keep the first byte.
TEST_F(PeerInterop, OurEncoderBuildsTheBytesNodeMavlinkBuilds) {
  const PeerFrames& pf = encode_with_peer();
  ASSERT_FALSE(pf.expected.empty());
  Parser parser;
  std::size_t i = 0;
  parser.feed(pf.bytes.data(), pf.bytes.size(), [&](const Frame& f) {
    ASSERT_LT(i, pf.expected.size());
    const json& want = pf.expected[i++];
    const std::string where = want["case"].get<std::string>();
    const std::vector<std::uint8_t> theirs = from_hex(want["frame_hex"].get<std::string>());
    Encoder encoder(f.sysid, f.compid);
    std::array<std::uint8_t, kMaxFrameLength> out{};
    std::size_t n = 0;
    ASSERT_TRUE(visit(f, [&](const auto& m) { n = encoder.encode(m, out); })) << where;
    const std::string mine = to_hex(out.data(), n);
    if (theirs[1] == 0) {
      // All-zero payload: ours keeps one zero byte.
      EXPECT_EQ(out[1], 1) << where << ": ours " << mine;
      return;
    }
    ASSERT_EQ(n, theirs.size()) << where << "\n theirs " << want["frame_hex"] << "\n ours   " << mine;
    for (std::size_t b = 0; b + kChecksumLength < n; ++b) {
      if (b == 4) continue;  // seq
      EXPECT_EQ(out[b], theirs[b]) << where << ": byte " << b << "\n theirs " << want["frame_hex"] << "\n ours   "
                                   << mine;
    }
  });
  EXPECT_EQ(i, pf.expected.size());
}

// The peer does catch a corrupt frame, so its zero CRC errors above mean
// something: one payload bit flipped in the second of three frames.
TEST_F(PeerInterop, NodeMavlinkReportsACorruptFrame) {
  Encoder e(7, 1);
  std::vector<std::uint8_t> bytes;
  std::array<std::uint8_t, kMaxFrameLength> out{};
  LocalPositionNed pos;
  pos.x = 1;
  pos.y = 2;
  pos.z = 3;
  std::size_t corrupt_at = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t n = e.encode(pos, out);
    if (k == 1) corrupt_at = bytes.size() + kHeaderLength + 5;
    bytes.insert(bytes.end(), out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  }
  bytes[corrupt_at] ^= 0x10;
  const std::string path = dir_ + "/corrupt.bin";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  const auto r = run_peer("decode.mjs", shell_quote(path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back()["crc_errors"], 1) << r.out;
  EXPECT_EQ(lines.back()["packets"], 2) << r.out;
  // And ours agrees.
  Parser parser;
  parser.feed(bytes.data(), bytes.size(), [](const Frame&) {});
  EXPECT_EQ(parser.stats().bad_crc, 1U);
  EXPECT_EQ(parser.stats().frames, 2U);
}

// autopilot.mjs, the peer that plays PX4 SITL for the vehicle-link tests,
// against our codec on loopback UDP: it hears our heartbeat, setpoints and
// OBSTACLE_DISTANCE with no CRC error and the values we sent; we hear its
// heartbeat and telemetry, it switches to OFFBOARD and flies the velocity.
TEST_F(PeerInterop, AutopilotPeerFliesOurSetpointsOverUdp) {
  sockaddr_in local{};
  const int fd = bind_loopback_udp(local, 20000);
  ASSERT_GE(fd, 0);

  testing::ProcessResult peer;
  std::thread child([&] {
    peer = run_peer("autopilot.mjs", "--connect 127.0.0.1:" + std::to_string(ntohs(local.sin_port)) +
                                          " --seconds 4 --auto-offboard");
  });

  Encoder us(42, 197);
  Parser parser;
  sockaddr_in autopilot{};
  bool heard = false;
  int heartbeats = 0, positions = 0, setpoints_sent = 0, obstacles_sent = 0;
  bool offboard_seen = false;
  LocalPositionNed last_pos;
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const auto send = [&](const auto& m) {
    const std::size_t n = us.encode(m, out);
    (void)::sendto(fd, out.data(), n, 0, reinterpret_cast<const sockaddr*>(&autopilot), sizeof autopilot);
  };
  SetPositionTargetLocalNed sp;
  sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
  sp.vx = 1.0F;
  sp.vy = -0.5F;
  sp.yaw = 0.5F;
  sp.target_system = 1;
  sp.target_component = 1;
  ObstacleDistance od;
  od.distances.fill(ObstacleDistance::kUnknown);
  for (std::size_t i = 20; i < 52; ++i) od.distances[i] = static_cast<std::uint16_t>(300 + i);
  od.min_distance = 20;
  od.max_distance = 2000;
  od.increment_f = 2.5F;
  od.angle_offset = -40.0F;
  od.frame = mav::kFrameBodyFrd;
  Heartbeat hb;
  hb.type = mav::kTypeOnboardController;
  hb.autopilot = mav::kAutopilotInvalid;

  // The peer's clock starts when it binds, within a tick of its first
  // datagram: timing from that datagram, not from our start, keeps a slow
  // node start (a loaded machine) out of the result. It runs 4 s; we send
  // for 1.8 s after hearing it and listen for 2 s.
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto give_up = start + std::chrono::seconds(30);
  Clock::time_point heard_at{};
  Clock::time_point next_setpoint{}, next_heartbeat{};
  const auto sending_until = [&] { return heard_at + std::chrono::milliseconds(1800); };
  const auto listening_until = [&] { return heard ? heard_at + std::chrono::milliseconds(2000) : give_up; };
  while (Clock::now() < listening_until()) {
    std::array<std::uint8_t, 2048> buf{};
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(fd, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n > 0) {
      if (!heard) {
        autopilot = from;
        heard_at = next_setpoint = next_heartbeat = Clock::now();
      }
      heard = true;
      parser.feed(buf.data(), static_cast<std::size_t>(n), [&](const Frame& f) {
        if (f.is<Heartbeat>()) {
          const auto h = f.as<Heartbeat>();
          ++heartbeats;
          EXPECT_EQ(h.type, mav::kTypeQuadrotor);
          EXPECT_EQ(h.autopilot, mav::kAutopilotPx4);
          EXPECT_TRUE(h.base_mode & mav::kModeFlagSafetyArmed);
          if (h.custom_mode == mav::kPx4MainModeOffboard << mav::kPx4MainModeShift) offboard_seen = true;
        } else if (f.is<LocalPositionNed>()) {
          ++positions;
          last_pos = f.as<LocalPositionNed>();
        }
      });
    }
    const auto now = Clock::now();
    if (!heard || now >= sending_until()) continue;
    if (now >= next_heartbeat) {
      send(hb);
      next_heartbeat += std::chrono::seconds(1);
    }
    if (now >= next_setpoint) {
      sp.time_boot_ms = static_cast<std::uint32_t>(
          std::chrono::duration_cast<std::chrono::milliseconds>(now - heard_at).count());
      send(sp);
      if (++setpoints_sent % 10 == 1) {
        od.time_usec = static_cast<std::uint64_t>(sp.time_boot_ms) * 1000U;
        send(od);
        ++obstacles_sent;
      }
      next_setpoint += std::chrono::milliseconds(50);
    }
  }
  child.join();
  ::close(fd);

  ASSERT_EQ(peer.exit_code, 0) << peer.err;
  ASSERT_TRUE(heard) << "no datagram from autopilot.mjs\n" << peer.err;
  EXPECT_EQ(parser.stats().bad_crc, 0U);
  EXPECT_GE(heartbeats, 2);
  EXPECT_GT(positions, 50);  // 50 Hz for > 2 s, loopback drops nothing
  EXPECT_TRUE(offboard_seen) << "no OFFBOARD heartbeat after 0.5 s of setpoints";
  // 1 m/s north, 0.5 m/s west from OFFBOARD (0.5 s after the first setpoint) to
  // 0.5 s after the last: about 1.3 s.
  EXPECT_GT(last_pos.x, 0.5F);
  EXPECT_LT(last_pos.y, -0.25F);

  const json summary = json::parse(peer.out);
  EXPECT_EQ(summary["crc_errors"], 0);
  EXPECT_EQ(summary["unknown"], 0);
  EXPECT_EQ(summary["received"].value("84", 0), setpoints_sent);
  EXPECT_EQ(summary["received"].value("330", 0), obstacles_sent);
  EXPECT_GE(summary["received"].value("0", 0), 2);
  const json& hbs = summary["heartbeats"]["distinct"];
  ASSERT_EQ(hbs.size(), 1U) << hbs;
  EXPECT_EQ(hbs[0]["sysid"], 42);
  EXPECT_EQ(hbs[0]["type"], mav::kTypeOnboardController);
  EXPECT_EQ(hbs[0]["autopilot"], mav::kAutopilotInvalid);
  const json& first = summary["setpoints"]["samples"].at(0);
  EXPECT_EQ(first["type_mask"], SetPositionTargetLocalNed::kVelocityYaw);
  EXPECT_EQ(first["frame"], mav::kFrameLocalNed);
  EXPECT_EQ(json_float(first["vx"]), 1.0F);
  EXPECT_EQ(json_float(first["vy"]), -0.5F);
  EXPECT_EQ(json_float(first["yaw"]), 0.5F);
  const json& obstacle = summary["obstacle_distance"]["last"];
  ASSERT_TRUE(obstacle.is_object()) << summary["obstacle_distance"];
  EXPECT_EQ(json_float(obstacle["increment_f"]), 2.5F);
  EXPECT_EQ(json_float(obstacle["angle_offset"]), -40.0F);
  EXPECT_EQ(obstacle["frame"], mav::kFrameBodyFrd);
  EXPECT_EQ(obstacle["min_distance"], 20);
  EXPECT_EQ(obstacle["max_distance"], 2000);
  expect_same(obstacle["distances"], u16(od.distances), "obstacle distances");
  EXPECT_EQ(summary["mode"]["changes"].at(0)["custom_mode"], mav::kPx4MainModeOffboard << mav::kPx4MainModeShift);
}

// What `tgboa sitl` itself sends, captured off the wire and decoded by the
// peer: the SITL's messages (not only our encoder's unit-test values) carry
// valid CRCs and the values its world says.
TEST_F(PeerInterop, EveryMessageTheSitlSendsDecodesInNodeMavlink) {
  sockaddr_in local{};
  const int fd = bind_loopback_udp(local, 50000);
  ASSERT_GE(fd, 0);
  // The camera goes to a port of this socket's neighbour that nobody reads: this test only listens to MAVLink.
  const int gcs_port = ntohs(local.sin_port);
  const std::string sitl_dir = dir_ + "/sitl";
  std::atomic<bool> done{false};
  testing::ProcessResult sitl;
  std::thread child([&] {
    sitl = run_command("timeout -k 5 30 " + shell_quote(TGBOA_CLI_PATH) + " sitl --seed 3 --rtp 127.0.0.1:" +
                       std::to_string(gcs_port == 65535 ? 65534 : gcs_port + 1) + " --mavlink udpout://127.0.0.1:" +
                       std::to_string(gcs_port) + " --time-limit 2 --quiet --out " + shell_quote(sitl_dir));
    done.store(true);
  });
  std::string bytes;
  std::array<char, 4096> buf{};
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!done.load() && std::chrono::steady_clock::now() < until) {
    const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
    if (n > 0) bytes.append(buf.data(), static_cast<std::size_t>(n));
  }
  child.join();
  ::close(fd);
  ASSERT_EQ(sitl.exit_code, 0) << sitl.err;
  const std::string capture = dir_ + "/sitl.bin";
  std::ofstream(capture, std::ios::binary) << bytes;

  const testing::ProcessResult peer = run_peer("decode.mjs", shell_quote(capture));
  ASSERT_EQ(peer.exit_code, 0) << peer.err;
  const std::vector<json> lines = json_lines(peer.out);
  ASSERT_FALSE(lines.empty());
  const json& summary = lines.back();
  ASSERT_TRUE(summary.value("summary", false));
  EXPECT_EQ(summary["crc_errors"], 0);
  EXPECT_EQ(summary["unknown"], 0);

  const json world = json::parse(std::ifstream(sitl_dir + "/world.json"));
  const double start_up_m = world["start"][2].get<double>();
  std::map<int, int> count;
  for (const json& p : lines) {
    if (p.value("summary", false)) continue;
    ASSERT_TRUE(p.value("crc_ok", false)) << p.dump();
    const int id = p["msgid"].get<int>();
    ++count[id];
    EXPECT_EQ(p["sysid"], 1);
    EXPECT_EQ(p["compid"], 1);
    const json& f = p["fields"];
    if (id == Heartbeat::kId) {
      EXPECT_EQ(f["type"], mav::kTypeQuadrotor);
      EXPECT_EQ(f["autopilot"], mav::kAutopilotPx4);
      EXPECT_NE(f["base_mode"].get<int>() & mav::kModeFlagCustomModeEnabled, 0);
    } else if (id == LocalPositionNed::kId) {
      EXPECT_NEAR(f["z"].get<double>(), -start_up_m, 0.5);  // hovering at the world's start, z down
    } else if (id == Odometry::kId) {
      EXPECT_EQ(f["frame_id"], mav::kFrameLocalNed);
      EXPECT_EQ(f["child_frame_id"], mav::kFrameBodyFrd);
      double q2 = 0;
      for (const json& c : f["q"]) q2 += c.get<double>() * c.get<double>();
      EXPECT_NEAR(q2, 1.0, 1e-5);
    }
  }
  // 2 s of simulated flight: heartbeats at 1 Hz, positions and attitude at 50 Hz, odometry at 30 Hz.
  EXPECT_GE(count[Heartbeat::kId], 2);
  EXPECT_GE(count[LocalPositionNed::kId], 80);
  EXPECT_GE(count[Attitude::kId], 80);
  EXPECT_GE(count[Odometry::kId], 45);
  // Our parser agrees, byte for byte.
  Parser parser;
  std::size_t ours = 0;
  parser.feed(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size(), [&](const Frame&) { ++ours; });
  EXPECT_EQ(ours, static_cast<std::size_t>(summary["packets"].get<int>()));
  EXPECT_EQ(parser.stats().bad_crc, 0u);
}

// --- MAVLink 2 signing, both ways: node-mavlink's MavLinkPacketSignature
// (its own SHA-256, node's crypto) judges our signatures, and our
// SigningVerifier judges node's. The key is a test's, passed as hex.

SecretKey test_key(std::uint8_t first) {
  SecretKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(first + 13 * i);
  return k;
}

std::string key_hex(const SecretKey& k) { return to_hex(k.data(), k.size()); }

TEST_F(PeerInterop, NodeMavlinkVerifiesOurSignatures) {
  const SecretKey key = test_key(1);
  Signer autopilot_signer(key, 5);
  Signer companion_signer(key, 0);
  Encoder autopilot(1, 1);
  autopilot.set_signer(&autopilot_signer);
  Encoder companion(42, 197);
  companion.set_signer(&companion_signer);
  Stream s;
  for (int round = 0; round < 2; ++round) {
    put_all(s, autopilot, round);
    put_all(s, companion, round);
  }
  const std::string path = dir_ + "/signed.bin";
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(s.bytes().data()), static_cast<std::streamsize>(s.bytes().size()));
  }
  const auto r = run_peer("signed.mjs", "verify --key " + key_hex(key) + " --wrong-key " + key_hex(test_key(2)) +
                                            " " + shell_quote(path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = json_lines(r.out);
  ASSERT_EQ(lines.size(), s.sent().size() + 1) << r.out << r.err;
  EXPECT_EQ(lines.back()["crc_errors"], 0);
  EXPECT_EQ(lines.back()["packets"], s.sent().size());
  std::map<int, std::uint64_t> last_timestamp;  // by link id: each signer counts up
  for (std::size_t i = 0; i < s.sent().size(); ++i) {
    const Sent& sent = s.sent()[i];
    const json& got = lines[i];
    const std::string where = "frame " + std::to_string(i) + " (" + sent.what + ")";
    EXPECT_EQ(got["msgid"], sent.msgid) << where;
    EXPECT_EQ(got["sysid"], sent.sysid) << where;
    ASSERT_TRUE(got["signed"].get<bool>()) << where;
    EXPECT_TRUE(got["matches"].get<bool>()) << where << ": node-mavlink says our signature is wrong";
    EXPECT_FALSE(got["matches_wrong"].get<bool>()) << where << ": it matches another key";
    const int link = got["link_id"].get<int>();
    EXPECT_EQ(link, sent.sysid == 1 ? 5 : 0) << where;
    const auto t = got["timestamp"].get<std::uint64_t>();
    EXPECT_GT(t, last_timestamp[link]) << where;
    last_timestamp[link] = t;
    // Now, in the specification's units (10 us since 2015), within a minute.
    const std::uint64_t now = signing_clock_now();
    EXPECT_LE(t, now + 100'000) << where;
    EXPECT_GE(t + kNewStreamMaxAge, now) << where;
  }
}

TEST_F(PeerInterop, OurVerifierAcceptsNodeMavlinksSignaturesAndRefusesAnotherKey) {
  const SecretKey key = test_key(7);
  const std::string path = dir_ + "/node-signed.bin";
  const auto r = run_peer("signed.mjs", "sign --key " + key_hex(key) + " --other-key " + key_hex(test_key(8)) +
                                            " --link 3 " + shell_quote(path));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto lines = json_lines(r.out);
  ASSERT_GE(lines.size(), 2U) << r.out << r.err;
  lines.pop_back();
  std::vector<std::uint8_t> bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  Signer local(key, 0);
  SigningVerifier verifier(local, false);
  Parser parser;
  parser.set_verifier(&verifier);
  std::vector<Frame> got;
  parser.feed(bytes.data(), bytes.size(), [&](const Frame& f) { got.push_back(f); });
  std::size_t right = 0, other = 0, same_ms = 0;
  for (const json& l : lines) {
    if (l["key"] == "right") ++right;
    if (l["key"] == "other") ++other;
    if (l["key"] == "same_ms") ++same_ms;
  }
  ASSERT_EQ(right, 4U) << r.out;
  ASSERT_EQ(other, 1U);
  ASSERT_EQ(same_ms, 2U);
  // The four signed with the key, and the first of node's same-millisecond pair.
  ASSERT_EQ(got.size(), right + 1) << r.out;
  for (std::size_t i = 0; i < right; ++i) {
    EXPECT_TRUE(got[i].is_signed);
    EXPECT_EQ(got[i].msgid, lines[i]["msgid"]) << lines[i];
    EXPECT_EQ(got[i].signature[0], 3);
  }
  EXPECT_EQ(got[0].as<SetPositionTargetLocalNed>().vx, 1.25F);
  EXPECT_EQ(got[1].as<Heartbeat>().custom_mode, 6U << 16);
  EXPECT_EQ(got[2].as<CommandLong>().command, mav::kCmdDoSetMode);
  // Another key: bad_signature. node-mavlink's sign() stamps in milliseconds x 100, so its second frame
  // of one millisecond repeats the first one's timestamp: replayed.
  EXPECT_EQ(parser.stats().bad_signature, 1U);
  EXPECT_EQ(parser.stats().replayed, 1U);
  EXPECT_EQ(verifier.stats().accepted, right + 1);
  EXPECT_EQ(parser.stats().bytes, bytes.size());
  EXPECT_EQ(parser.stats().frame_bytes + parser.stats().dropped_bytes, bytes.size());
  EXPECT_EQ(parser.stats().garbage_bytes, 0U);
  EXPECT_EQ(parser.stats().bad_crc, 0U);

  // With a wrong key, not one of them.
  Signer stranger(test_key(9), 0);
  SigningVerifier refusing(stranger, true);
  Parser p2;
  p2.set_verifier(&refusing);
  std::size_t delivered = 0;
  p2.feed(bytes.data(), bytes.size(), [&](const Frame&) { ++delivered; });
  EXPECT_EQ(delivered, 0U);
  EXPECT_EQ(p2.stats().bad_signature, lines.size());
}

}  // namespace
}  // namespace tgboa::mavlink
