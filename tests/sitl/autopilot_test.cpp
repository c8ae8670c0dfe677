// The simulated autopilot of `tgboa sitl` on its own: no threads, no
// sockets. Frames go in through the real encoder and parser, as a ground
// station would send them; what the autopilot emits is parsed back.

#include "tgboa/sitl/autopilot.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <optional>
#include <vector>

#include "tgboa/autopilot/frames.hpp"
#include "tgboa/bench/alloc_counter.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"

namespace tgboa::sitl {
namespace {

using mavlink::SetPositionTargetLocalNed;
namespace mav = mavlink::mav;

constexpr std::uint8_t kGcsSysid = 255;
constexpr std::uint8_t kGcsCompid = 190;
const Eigen::Vector3d kStart(0.0, 0.0, 1.5);

// Parses what the autopilot sends and keeps every frame.
class RecordingSink final : public MessageSink {
 public:
  void send(const std::uint8_t* frame, std::size_t length) noexcept override {
    ++sends;
    if (!recording) return;
    parser_.feed(frame, length, [&](const mavlink::Frame& f) { frames.push_back(f); });
  }
  [[nodiscard]] std::size_t count(std::uint32_t msgid) const {
    std::size_t n = 0;
    for (const auto& f : frames) n += f.msgid == msgid ? 1 : 0;
    return n;
  }
  template <class M>
  [[nodiscard]] std::optional<M> last() const {
    for (auto it = frames.rbegin(); it != frames.rend(); ++it) {
      if (it->is<M>()) return it->as<M>();
    }
    return std::nullopt;
  }
  [[nodiscard]] const mavlink::ParserStats& stats() const { return parser_.stats(); }

  std::vector<mavlink::Frame> frames;
  std::size_t sends = 0;
  bool recording = true;

 private:
  mavlink::Parser parser_;
};

// A ground station: encodes messages and hands the parsed frames over, the
// way the runner's receive thread does.
class Gcs {
 public:
  explicit Gcs(std::uint8_t sysid = kGcsSysid, std::uint8_t compid = kGcsCompid) : encoder_(sysid, compid) {}
  template <class M>
  mavlink::Frame frame(const M& m) {
    std::array<std::uint8_t, mavlink::kMaxFrameLength> bytes{};
    const std::size_t n = encoder_.encode(m, bytes);
    std::optional<mavlink::Frame> out;
    parser_.feed(bytes.data(), n, [&](const mavlink::Frame& f) { out = f; });
    if (!out) throw std::runtime_error("the parser did not return the frame just encoded");
    return *out;
  }

 private:
  mavlink::Encoder encoder_;
  mavlink::Parser parser_;
};

SetPositionTargetLocalNed velocity_ned(float vn, float ve, float vd, std::uint8_t target_system = 1) {
  SetPositionTargetLocalNed sp;
  sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw | SetPositionTargetLocalNed::kIgnoreYaw;
  sp.vx = vn;
  sp.vy = ve;
  sp.vz = vd;
  sp.target_system = target_system;
  sp.target_component = 1;
  sp.coordinate_frame = mav::kFrameLocalNed;
  return sp;
}

SetPositionTargetLocalNed position_ned(float n, float e, float d, std::optional<float> yaw_ned = std::nullopt) {
  SetPositionTargetLocalNed sp;
  sp.type_mask = SetPositionTargetLocalNed::kPositionYaw;
  if (!yaw_ned) sp.type_mask |= SetPositionTargetLocalNed::kIgnoreYaw;
  sp.x = n;
  sp.y = e;
  sp.z = d;
  sp.yaw = yaw_ned.value_or(0.0f);
  sp.target_system = 1;
  sp.target_component = 1;
  return sp;
}

mavlink::CommandLong set_mode_command(std::uint32_t main_mode, float base_mode = mav::kModeFlagCustomModeEnabled) {
  mavlink::CommandLong c;
  c.command = mav::kCmdDoSetMode;
  c.param1 = base_mode;
  c.param2 = static_cast<float>(main_mode);
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

mavlink::CommandLong arm_command(float arm) {
  mavlink::CommandLong c;
  c.command = mav::kCmdComponentArmDisarm;
  c.param1 = arm;
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

Autopilot::Config config(bool auto_offboard = false) {
  Autopilot::Config c;
  c.start_world_m = kStart;
  c.autopilot.auto_offboard = auto_offboard;
  return c;
}

// Steps for duration_s; every setpoint_period_s (<= 0: never) hands the
// autopilot `setpoint` first.
template <class M>
void fly(Autopilot& ap, Gcs& gcs, double duration_s, const M* setpoint, double setpoint_period_s = 0.05) {
  const auto steps = static_cast<long long>(std::llround(duration_s / ap.step_s()));
  const auto every = setpoint_period_s > 0.0 ? std::max(1LL, std::llround(setpoint_period_s / ap.step_s())) : 0LL;
  for (long long i = 0; i < steps; ++i) {
    if (setpoint != nullptr && every > 0 && i % every == 0) ap.handle(gcs.frame(*setpoint));
    ap.step();
  }
}
void fly(Autopilot& ap, Gcs& gcs, double duration_s) { fly<SetPositionTargetLocalNed>(ap, gcs, duration_s, nullptr); }

std::uint8_t command_result(Autopilot& ap, Gcs& gcs, RecordingSink& sink, const mavlink::CommandLong& c) {
  const std::size_t before = sink.count(mavlink::CommandAck::kId);
  ap.handle(gcs.frame(c));
  EXPECT_EQ(sink.count(mavlink::CommandAck::kId), before + 1) << "one ACK per command";
  const auto ack = sink.last<mavlink::CommandAck>();
  if (!ack) return 255;
  EXPECT_EQ(ack->command, c.command);
  EXPECT_EQ(ack->target_system, kGcsSysid);
  EXPECT_EQ(ack->target_component, kGcsCompid);
  return ack->result;
}

// Streams `setpoint` for lead_s in POSCTL, then commands OFFBOARD.
void enter_offboard(Autopilot& ap, Gcs& gcs, RecordingSink& sink, const SetPositionTargetLocalNed& setpoint) {
  fly(ap, gcs, 0.2, &setpoint);
  ap.handle(gcs.frame(setpoint));
  ASSERT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)), mav::kResultAccepted);
  ASSERT_EQ(ap.mode(), Mode::kOffboard);
}

TEST(SitlAutopilot, StartsArmedHoveringInPosctlAtTheStartPose) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  EXPECT_TRUE(ap.armed());
  fly(ap, gcs, 3.0);
  EXPECT_LT((ap.state().position_m() - kStart).norm(), 0.01);
  EXPECT_LT(ap.state().velocity_m_s().norm(), 0.01);
  const auto hb = sink.last<mavlink::Heartbeat>();
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->type, mav::kTypeQuadrotor);
  EXPECT_EQ(hb->autopilot, mav::kAutopilotPx4);
  EXPECT_EQ(hb->base_mode, mav::kModeFlagCustomModeEnabled | mav::kModeFlagSafetyArmed);
  EXPECT_EQ(hb->custom_mode, mav::kPx4MainModePosctl << 16);
  EXPECT_EQ(hb->system_status, mav::kStateActive);
  EXPECT_EQ(sink.frames.back().sysid, 1);
  EXPECT_EQ(sink.frames.back().compid, 1);
  EXPECT_EQ(sink.stats().bad_crc, 0U);
  EXPECT_EQ(sink.stats().sequence_gaps, 0U);
}

TEST(SitlAutopilot, EmitsHeartbeatPositionAttitudeOdometryAt1And50And50And30Hz) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  for (int second = 0; second < 3; ++second) {
    sink.frames.clear();
    fly(ap, gcs, 1.0);
    EXPECT_EQ(sink.count(mavlink::Heartbeat::kId), 1U) << "second " << second;
    EXPECT_EQ(sink.count(mavlink::LocalPositionNed::kId), 50U) << "second " << second;
    EXPECT_EQ(sink.count(mavlink::Attitude::kId), 50U) << "second " << second;
    EXPECT_EQ(sink.count(mavlink::Odometry::kId), 30U) << "second " << second;
    EXPECT_EQ(sink.frames.size(), 131U);
  }
  // Stamped with the simulated clock: the last position of the third second at 2.98 s.
  const auto p = sink.last<mavlink::LocalPositionNed>();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->time_boot_ms, 2980U);
  const auto o = sink.last<mavlink::Odometry>();
  ASSERT_TRUE(o);
  EXPECT_NEAR(static_cast<double>(o->time_usec), 2.9667e6, 1e3);
  EXPECT_EQ(o->frame_id, mav::kFrameLocalNed);
  EXPECT_EQ(o->child_frame_id, mav::kFrameBodyFrd);
  EXPECT_TRUE(std::isnan(o->pose_covariance[0]));
  EXPECT_TRUE(std::isnan(o->velocity_covariance[0]));
  // At the start pose: 1.5 m up is z = -1.5 m in NED.
  EXPECT_NEAR(p->z, -1.5f, 0.01f);
  EXPECT_NEAR(o->z, -1.5f, 0.01f);
}

TEST(SitlAutopilot, FliesANorthVelocitySetpointAlongWorldPlusXAtTheCommandedSpeed) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  const SetPositionTargetLocalNed north = velocity_ned(1.0f, 0.0f, 0.0f);
  enter_offboard(ap, gcs, sink, north);
  fly(ap, gcs, 6.0, &north);
  const Eigen::Vector3d v = ap.state().velocity_m_s();
  EXPECT_NEAR(v.x(), 1.0, 0.05);
  EXPECT_NEAR(v.y(), 0.0, 0.05);
  EXPECT_NEAR(v.z(), 0.0, 0.05);
  EXPECT_GT(ap.state().position_m().x(), 4.0);
  EXPECT_NEAR(ap.state().position_m().y(), 0.0, 0.1);
  EXPECT_NEAR(ap.state().position_m().z(), kStart.z(), 0.1);
  const auto p = sink.last<mavlink::LocalPositionNed>();
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->vx, 1.0f, 0.05f);
  EXPECT_NEAR(p->x, static_cast<float>(ap.state().position_m().x()), 0.1f);
  EXPECT_EQ(sink.last<mavlink::Heartbeat>()->custom_mode, mav::kPx4MainModeOffboard << 16);
}

TEST(SitlAutopilot, NedVelocitiesMoveTheFluWorldAsFramesHppSays) {
  struct Case {
    float vn, ve, vd;
    Eigen::Vector3d expected_flu_m_s;
  };
  // East is world -y, down is world -z; a speed the controller allows on each axis.
  for (const Case& c : {Case{0.0f, 1.0f, 0.0f, {0.0, -1.0, 0.0}}, Case{0.0f, 0.0f, 0.5f, {0.0, 0.0, -0.5}},
                        Case{0.0f, 0.0f, -0.5f, {0.0, 0.0, 0.5}}, Case{-1.0f, -1.0f, 0.0f, {-1.0, 1.0, 0.0}}}) {
    RecordingSink sink;
    Autopilot ap(config(), sink);
    Gcs gcs;
    const SetPositionTargetLocalNed sp = velocity_ned(c.vn, c.ve, c.vd);
    enter_offboard(ap, gcs, sink, sp);
    fly(ap, gcs, 2.0, &sp);
    EXPECT_LT((ap.state().velocity_m_s() - c.expected_flu_m_s).norm(), 0.08)
        << "NED (" << c.vn << ", " << c.ve << ", " << c.vd << "): " << ap.state().velocity_m_s().transpose();
    const auto p = sink.last<mavlink::LocalPositionNed>();
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->vx, c.vn, 0.08f);
    EXPECT_NEAR(p->vy, c.ve, 0.08f);
    EXPECT_NEAR(p->vz, c.vd, 0.08f);
  }
}

TEST(SitlAutopilot, FliesAVelocitySetpointWhateverTheHeading) {
  // The paper's controller solves for pitch and roll with cos(psi) in a
  // divisor; the world velocity must still come out right facing any way.
  for (const float yaw_ned : {1.57f, 3.0f, -2.0f}) {
    RecordingSink sink;
    Autopilot ap(config(), sink);
    Gcs gcs;
    SetPositionTargetLocalNed sp = velocity_ned(1.0f, -0.5f, 0.0f);
    sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
    sp.yaw = yaw_ned;
    enter_offboard(ap, gcs, sink, sp);
    fly(ap, gcs, 8.0, &sp);
    EXPECT_LT((ap.state().velocity_m_s() - Eigen::Vector3d(1.0, 0.5, 0.0)).norm(), 0.08)
        << yaw_ned << ": " << ap.state().velocity_m_s().transpose();
    EXPECT_NEAR(autopilot::wrap_pi(ap.state().yaw_rad() + static_cast<double>(yaw_ned)), 0.0, 0.03) << yaw_ned;
    EXPECT_NEAR(ap.state().position_m().z(), kStart.z(), 0.1) << yaw_ned;
  }
}

TEST(SitlAutopilot, ReachesAPositionSetpointAndStaysThere) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  // 3 m north, 2 m west, 2.5 m up in NED.
  const SetPositionTargetLocalNed target = position_ned(3.0f, -2.0f, -2.5f);
  enter_offboard(ap, gcs, sink, target);
  fly(ap, gcs, 10.0, &target);
  const Eigen::Vector3d expected(3.0, 2.0, 2.5);
  EXPECT_LT((ap.state().position_m() - expected).norm(), 0.05) << ap.state().position_m().transpose();
  EXPECT_LT(ap.state().velocity_m_s().norm(), 0.05);
  EXPECT_GT(ap.counters().position_setpoints, 100U);
  EXPECT_EQ(ap.counters().velocity_setpoints, 0U);
}

TEST(SitlAutopilot, ApproachesAFarPositionSetpointAtTheBoundedSpeed) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  const SetPositionTargetLocalNed target = position_ned(30.0f, 0.0f, -1.5f);
  enter_offboard(ap, gcs, sink, target);
  double peak_m_s = 0.0;
  for (int i = 0; i < 100; ++i) {
    fly(ap, gcs, 0.1, &target);
    peak_m_s = std::max(peak_m_s, ap.state().velocity_m_s().norm());
  }
  EXPECT_LT(peak_m_s, ap.params().position_speed_m_s * 1.1);
  EXPECT_GT(peak_m_s, ap.params().position_speed_m_s * 0.9);
}

TEST(SitlAutopilot, FollowsTheSetpointYawClockwiseInNed) {
  for (const float yaw_ned : {0.5f, -1.0f, 1.57f}) {
    RecordingSink sink;
    Autopilot ap(config(), sink);
    Gcs gcs;
    const SetPositionTargetLocalNed target = position_ned(0.0f, 0.0f, -1.5f, yaw_ned);
    enter_offboard(ap, gcs, sink, target);
    fly(ap, gcs, 6.0, &target);
    // Clockwise from north in NED is clockwise from above: negative FLU yaw.
    EXPECT_NEAR(ap.state().yaw_rad(), -yaw_ned, 0.02) << yaw_ned;
    EXPECT_LT((ap.state().position_m() - kStart).norm(), 0.05) << yaw_ned << ": the turn moved the vehicle";
    const auto att = sink.last<mavlink::Attitude>();
    ASSERT_TRUE(att);
    EXPECT_NEAR(att->yaw, yaw_ned, 0.02f);
    const auto o = sink.last<mavlink::Odometry>();
    ASSERT_TRUE(o);
    const Eigen::Vector3d rpy = autopilot::euler_from_quaternion(autopilot::from_mavlink_quaternion(o->q));
    EXPECT_NEAR(rpy.z(), yaw_ned, 0.02) << "ODOMETRY's q is FRD in NED";
  }
}

TEST(SitlAutopilot, TurnsAtTheSetpointYawRateAndHoldsYawWhenBothAreIgnored) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  SetPositionTargetLocalNed turn = velocity_ned(0.0f, 0.0f, 0.0f);
  turn.type_mask = SetPositionTargetLocalNed::kIgnoreX | SetPositionTargetLocalNed::kIgnoreY |
                   SetPositionTargetLocalNed::kIgnoreZ | SetPositionTargetLocalNed::kIgnoreAx |
                   SetPositionTargetLocalNed::kIgnoreAy | SetPositionTargetLocalNed::kIgnoreAz |
                   SetPositionTargetLocalNed::kIgnoreYaw;
  turn.yaw_rate = 0.3f;  // clockwise
  enter_offboard(ap, gcs, sink, turn);
  const double yaw0 = ap.state().yaw_rad();
  fly(ap, gcs, 2.0, &turn);
  const double yaw1 = ap.state().yaw_rad();
  EXPECT_NEAR(yaw1 - yaw0, -0.3 * 2.0, 0.08);
  const SetPositionTargetLocalNed still = velocity_ned(0.0f, 0.0f, 0.0f);
  fly(ap, gcs, 2.0, &still);
  const double yaw2 = ap.state().yaw_rad();
  fly(ap, gcs, 2.0, &still);
  EXPECT_NEAR(ap.state().yaw_rad(), yaw2, 0.01) << "yaw ignored: held";
}

TEST(SitlAutopilot, TakesSetpointsOutsideOffboardButDoesNotFlyThem) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  const SetPositionTargetLocalNed north = velocity_ned(2.0f, 0.0f, 0.0f);
  fly(ap, gcs, 3.0, &north);
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  EXPECT_EQ(ap.counters().velocity_setpoints, 60U);
  EXPECT_LT((ap.state().position_m() - kStart).norm(), 0.01);
}

TEST(SitlAutopilot, AnswersModeAndArmCommandsAsPx4Does) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  fly(ap, gcs, 0.1);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)),
            mav::kResultTemporarilyRejected)
      << "no setpoints yet";
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  const SetPositionTargetLocalNed hover = velocity_ned(0.0f, 0.0f, 0.0f);
  fly(ap, gcs, 0.3, &hover);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)), mav::kResultAccepted);
  EXPECT_EQ(ap.mode(), Mode::kOffboard);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)), mav::kResultAccepted)
      << "already there";
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModePosctl)), mav::kResultAccepted);
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(4)), mav::kResultUnsupported) << "AUTO is not flown";
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard, 0.0f)),
            mav::kResultUnsupported)
      << "no custom mode flag";
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  EXPECT_EQ(command_result(ap, gcs, sink, arm_command(1.0f)), mav::kResultAccepted);
  EXPECT_EQ(command_result(ap, gcs, sink, arm_command(0.0f)), mav::kResultDenied) << "disarm in the air";
  EXPECT_TRUE(ap.armed());
  mavlink::CommandLong takeoff;
  takeoff.command = 22;  // MAV_CMD_NAV_TAKEOFF
  takeoff.target_system = 1;
  takeoff.target_component = 1;
  EXPECT_EQ(command_result(ap, gcs, sink, takeoff), mav::kResultUnsupported);
  const AutopilotCounters& c = ap.counters();
  EXPECT_EQ(c.commands, 9U);
  EXPECT_EQ(c.command_results[mav::kResultAccepted], 4U);
  EXPECT_EQ(c.command_results[mav::kResultTemporarilyRejected], 1U);
  EXPECT_EQ(c.command_results[mav::kResultDenied], 1U);
  EXPECT_EQ(c.command_results[mav::kResultUnsupported], 3U);
  EXPECT_EQ(c.acks_sent, 9U);
  EXPECT_EQ(c.offboard_entries, 1U);
}

TEST(SitlAutopilot, RefusesOffboardWhenTheLastSetpointIsOlderThanHalfASecond) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  ap.handle(gcs.frame(velocity_ned(0.0f, 0.0f, 0.0f)));
  fly(ap, gcs, 0.45);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)), mav::kResultAccepted);
  ASSERT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModePosctl)), mav::kResultAccepted);
  fly(ap, gcs, 0.1);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)),
            mav::kResultTemporarilyRejected);
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
}

TEST(SitlAutopilot, LeavesOffboardForPosctlOneSecondAfterTheLastSetpointAndHolds) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  const SetPositionTargetLocalNed north = velocity_ned(1.5f, 0.0f, 0.0f);
  enter_offboard(ap, gcs, sink, north);
  fly(ap, gcs, 3.0, &north);
  ap.handle(gcs.frame(north));  // the last one
  fly(ap, gcs, 0.98);
  EXPECT_EQ(ap.mode(), Mode::kOffboard);
  EXPECT_EQ(ap.counters().offboard_losses, 0U);
  fly(ap, gcs, 0.04);
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  EXPECT_EQ(ap.counters().offboard_losses, 1U);
  EXPECT_EQ(sink.last<mavlink::Heartbeat>().has_value(), true);
  // Brakes, then holds where it stopped.
  fly(ap, gcs, 4.0);
  const Eigen::Vector3d stopped = ap.state().position_m();
  EXPECT_LT(ap.state().velocity_m_s().norm(), 0.05);
  fly(ap, gcs, 2.0);
  EXPECT_LT((ap.state().position_m() - stopped).norm(), 0.03);
  EXPECT_NEAR(stopped.z(), kStart.z(), 0.1);
  EXPECT_EQ(sink.last<mavlink::Heartbeat>()->custom_mode, mav::kPx4MainModePosctl << 16);
}

TEST(SitlAutopilot, ActsOnlyOnFramesForItsSystemOrBroadcast) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  ap.handle(gcs.frame(velocity_ned(1.0f, 0.0f, 0.0f, /*target_system=*/2)));
  EXPECT_EQ(ap.counters().velocity_setpoints, 0U);
  EXPECT_EQ(ap.counters().frames_for_other_systems, 1U);
  mavlink::CommandLong other = set_mode_command(mav::kPx4MainModePosctl);
  other.target_system = 7;
  const std::size_t acks = sink.count(mavlink::CommandAck::kId);
  ap.handle(gcs.frame(other));
  EXPECT_EQ(sink.count(mavlink::CommandAck::kId), acks) << "no answer for another system";
  EXPECT_EQ(ap.counters().commands, 0U);
  SetPositionTargetLocalNed other_component = velocity_ned(1.0f, 0.0f, 0.0f);
  other_component.target_component = 2;
  ap.handle(gcs.frame(other_component));
  EXPECT_EQ(ap.counters().frames_for_other_systems, 3U);

  ap.handle(gcs.frame(velocity_ned(1.0f, 0.0f, 0.0f, /*target_system=*/0)));
  EXPECT_EQ(ap.counters().velocity_setpoints, 1U) << "broadcast";
  mavlink::Heartbeat peer;
  peer.type = mav::kTypeOnboardController;
  ap.handle(gcs.frame(peer));
  EXPECT_EQ(ap.counters().frames_ignored, 1U);
}

TEST(SitlAutopilot, ClassifiesTheUsualTypeMasks) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  // 3527 / 2503: velocity, yaw ignored / used; 3576 / 2552: position, yaw ignored / used.
  for (const std::uint16_t mask : {3527, 2503}) {
    SetPositionTargetLocalNed sp = velocity_ned(0.5f, 0.0f, 0.0f);
    sp.type_mask = mask;
    ap.handle(gcs.frame(sp));
  }
  for (const std::uint16_t mask : {3576, 2552}) {
    SetPositionTargetLocalNed sp = position_ned(1.0f, 0.0f, -1.5f);
    sp.type_mask = mask;
    ap.handle(gcs.frame(sp));
  }
  EXPECT_EQ(ap.counters().velocity_setpoints, 2U);
  EXPECT_EQ(ap.counters().position_setpoints, 2U);
  EXPECT_EQ(ap.counters().rejected_setpoints, 0U);
}

TEST(SitlAutopilot, RejectsSetpointsItCannotFly) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  SetPositionTargetLocalNed acceleration_only = velocity_ned(0.0f, 0.0f, 0.0f);
  acceleration_only.type_mask = 0b0000'1100'0011'1111;  // position and velocity ignored
  SetPositionTargetLocalNed altitude_only = position_ned(0.0f, 0.0f, -3.0f);
  altitude_only.type_mask |= SetPositionTargetLocalNed::kIgnoreX | SetPositionTargetLocalNed::kIgnoreY;
  SetPositionTargetLocalNed body_frame = velocity_ned(1.0f, 0.0f, 0.0f);
  body_frame.coordinate_frame = mav::kFrameBodyNed;
  SetPositionTargetLocalNed not_finite = velocity_ned(std::nanf(""), 0.0f, 0.0f);
  for (const auto& sp : {acceleration_only, altitude_only, body_frame, not_finite}) ap.handle(gcs.frame(sp));
  EXPECT_EQ(ap.counters().rejected_setpoints, 4U);
  EXPECT_EQ(ap.counters().velocity_setpoints + ap.counters().position_setpoints, 0U);
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModeOffboard)),
            mav::kResultTemporarilyRejected)
      << "a rejected setpoint is no setpoint";
}

TEST(SitlAutopilot, AutoOffboardEntersOnceSetpointsHaveStreamedHalfASecond) {
  RecordingSink sink;
  Autopilot ap(config(/*auto_offboard=*/true), sink);
  Gcs gcs;
  fly(ap, gcs, 1.0);
  EXPECT_EQ(ap.mode(), Mode::kPosctl) << "nothing to fly";
  const SetPositionTargetLocalNed north = velocity_ned(1.0f, 0.0f, 0.0f);
  fly(ap, gcs, 0.45, &north);
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
  fly(ap, gcs, 0.1, &north);
  EXPECT_EQ(ap.mode(), Mode::kOffboard);
  EXPECT_EQ(ap.counters().auto_offboard_entries, 1U);
  fly(ap, gcs, 3.0, &north);
  EXPECT_GT(ap.state().position_m().x(), 1.5);
  // An explicit POSCTL wins over auto_offboard.
  EXPECT_EQ(command_result(ap, gcs, sink, set_mode_command(mav::kPx4MainModePosctl)), mav::kResultAccepted);
  fly(ap, gcs, 1.0, &north);
  EXPECT_EQ(ap.mode(), Mode::kPosctl);
}

TEST(SitlAutopilot, OdometryVelocityIsInBodyFrdAndMatchesLocalPosition) {
  RecordingSink sink;
  Autopilot ap(config(), sink);
  Gcs gcs;
  // North-east at 1 m/s each, nose turned 0.6 rad clockwise.
  SetPositionTargetLocalNed sp = velocity_ned(1.0f, 1.0f, 0.0f);
  sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
  sp.yaw = 0.6f;
  enter_offboard(ap, gcs, sink, sp);
  fly(ap, gcs, 5.0, &sp);
  sink.frames.clear();
  fly(ap, gcs, 1.0 / 30.0 + 0.001, &sp);  // one of each, at the same instant (t multiple of 100 ms)
  const auto o = sink.last<mavlink::Odometry>();
  const auto p = sink.last<mavlink::LocalPositionNed>();
  ASSERT_TRUE(o && p);
  const Eigen::Quaterniond q = autopilot::from_mavlink_quaternion(o->q);
  const Eigen::Vector3d v_ned = q * Eigen::Vector3d(o->vx, o->vy, o->vz);
  EXPECT_NEAR(v_ned.x(), p->vx, 0.03);
  EXPECT_NEAR(v_ned.y(), p->vy, 0.03);
  EXPECT_NEAR(v_ned.z(), p->vz, 0.03);
  EXPECT_NEAR(p->vx, 1.0f, 0.05f);
  EXPECT_NEAR(p->vy, 1.0f, 0.05f);
  // Body FRD: mostly forward (0.6 rad off the 45 degree track) and to the left.
  EXPECT_NEAR(o->vx, std::sqrt(2.0) * std::cos(0.6 - M_PI / 4), 0.05);
  EXPECT_NEAR(o->vy, std::sqrt(2.0) * std::sin(M_PI / 4 - 0.6), 0.05);
}

TEST(SitlAutopilot, HandleAndStepDoNotAllocate) {
  RecordingSink sink;
  sink.recording = false;  // the test's own vector would allocate
  Autopilot ap(config(), sink);
  Gcs gcs;
  const mavlink::Frame setpoint = gcs.frame(velocity_ned(1.0f, 0.0f, 0.0f));
  const mavlink::Frame offboard = gcs.frame(set_mode_command(mav::kPx4MainModeOffboard));
  const bench::AllocCounter allocs;
  for (int i = 0; i < 3000; ++i) {
    if (i % 20 == 0) ap.handle(setpoint);
    if (i == 300) ap.handle(offboard);
    ap.step();
  }
  EXPECT_EQ(allocs.count(), 0U);
  EXPECT_EQ(ap.mode(), Mode::kOffboard);
  EXPECT_GT(sink.sends, 300U);
}

TEST(SitlAutopilot, RejectsBadSettingsNamingTheKey) {
  RecordingSink sink;
  Autopilot::Config c = config();
  c.autopilot.leash_m = -1.0;
  try {
    Autopilot ap(c, sink);
    FAIL() << "accepted a negative leash";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "sitl.leash_m");
  }
}

}  // namespace
}  // namespace tgboa::sitl
