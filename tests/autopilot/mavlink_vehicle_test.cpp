// The MAVLink vehicle against an autopilot played by the test over real UDP
// on 127.0.0.1: setpoints stream from the start, hold until the autopilot is
// in OFFBOARD, fly the plan once it is, place the plan at the frame's
// capture pose (a turning vehicle), report what the camera blocks, fall back
// to holds when the vehicle state stops, and ignore frames that are not the
// autopilot's. Every wait is bounded.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "support/run_process.hpp"
#include "tgboa/autopilot/mavlink_vehicle.hpp"
#include "tgboa/core/clock.hpp"
#include "tgboa/core/config_error.hpp"
#include "tgboa/core/key_file.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/mavlink/signing.hpp"

namespace tgboa::autopilot {
namespace {

using namespace std::chrono_literals;
namespace mav = mavlink::mav;

// The autopilot side: our codec over a udpin link, its own threads.
class TestAutopilot {
 public:
  TestAutopilot() {
    for (int attempt = 0; attempt < 50 && !link_; ++attempt) {
      port_ = 20000 + static_cast<int>((::getpid() * 7 + attempt * 131) % 30000);
      try {
        link_ = mavlink::open_link("udpin://127.0.0.1:" + std::to_string(port_));
      } catch (const std::runtime_error&) {
      }
    }
    if (!link_) throw std::runtime_error("no free UDP port");
    rx_ = std::thread([this] {
      std::array<std::uint8_t, 4096> buf{};
      while (!stop_.load()) {
        const std::size_t n = link_->receive(buf.data(), buf.size(), 20ms);
        std::lock_guard lock(mutex_);
        parser_.feed(buf.data(), n, [&](const mavlink::Frame& f) {
          if (f.is<mavlink::SetPositionTargetLocalNed>()) setpoints_.push_back(f.as<mavlink::SetPositionTargetLocalNed>());
          if (f.is<mavlink::ObstacleDistance>()) obstacles_.push_back(f.as<mavlink::ObstacleDistance>());
          if (f.is<mavlink::Heartbeat>()) heartbeats_.push_back(f.as<mavlink::Heartbeat>());
          if (f.is<mavlink::CommandLong>()) commands_.push_back(f.as<mavlink::CommandLong>());
        });
      }
    });
  }
  ~TestAutopilot() {
    stop_.store(true);
    streaming_.store(false);
    link_->interrupt();
    rx_.join();
    if (tx_.joinable()) tx_.join();
  }
  [[nodiscard]] std::string url() const { return "udpout://127.0.0.1:" + std::to_string(port_); }

  // Signs what it streams and verifies what it hears (before start_streaming()).
  void sign_with(mavlink::Signer& signer, mavlink::SigningVerifier& verifier) {
    encoder_.set_signer(&signer);
    std::lock_guard lock(mutex_);
    parser_.set_verifier(&verifier);
  }

  // Streams HEARTBEAT (10 Hz here, to notice mode changes fast), LOCAL_POSITION_NED and ATTITUDE at 50 Hz.
  void start_streaming() {
    streaming_.store(true);
    tx_ = std::thread([this] {
      int i = 0;
      while (streaming_.load()) {
        if (i++ % 5 == 0) {
          mavlink::Heartbeat hb;
          hb.type = mav::kTypeQuadrotor;
          hb.autopilot = mav::kAutopilotPx4;
          hb.base_mode = mav::kModeFlagCustomModeEnabled | mav::kModeFlagSafetyArmed;
          hb.custom_mode = (offboard_.load() ? mav::kPx4MainModeOffboard : mav::kPx4MainModePosctl)
                           << mav::kPx4MainModeShift;
          send(hb);
        }
        mavlink::LocalPositionNed p;
        p.x = 1.0f;
        p.y = 2.0f;
        p.z = -5.0f;
        send(p);
        mavlink::Attitude a;
        a.roll = roll_ned_.load();
        a.pitch = pitch_ned_.load();
        a.yaw = yaw_ned_.load();
        send(a);
        std::this_thread::sleep_for(20ms);  // the autopilot's own rate, not a synchronisation
      }
    });
  }
  void stop_streaming() {
    streaming_.store(false);
    if (tx_.joinable()) tx_.join();
  }
  template <class M>
  void send(const M& m, mavlink::Encoder* encoder = nullptr) {
    std::array<std::uint8_t, mavlink::kMaxFrameLength> buf{};
    const std::size_t n = (encoder != nullptr ? *encoder : encoder_).encode(m, buf);
    std::lock_guard lock(tx_mutex_);
    (void)link_->send(buf.data(), n);
  }
  void send_bytes(const std::vector<std::uint8_t>& bytes) {
    std::lock_guard lock(tx_mutex_);
    (void)link_->send(bytes.data(), bytes.size());
  }

  // Waits (bounded) until pred(setpoints) holds.
  template <class Pred>
  bool wait_for(Pred pred, std::chrono::milliseconds timeout = 3000ms) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      {
        std::lock_guard lock(mutex_);
        if (pred()) return true;
      }
      std::this_thread::sleep_for(5ms);
    }
    std::lock_guard lock(mutex_);
    return pred();
  }

  std::atomic<bool> offboard_{false};
  std::atomic<float> yaw_ned_{0.0f};
  std::atomic<float> roll_ned_{0.0f};
  std::atomic<float> pitch_ned_{0.0f};
  std::mutex mutex_;  // guards the received vectors and the parser
  std::vector<mavlink::SetPositionTargetLocalNed> setpoints_;
  std::vector<mavlink::ObstacleDistance> obstacles_;
  std::vector<mavlink::Heartbeat> heartbeats_;
  std::vector<mavlink::CommandLong> commands_;
  mavlink::Parser parser_;

 private:
  int port_ = 0;
  std::unique_ptr<mavlink::Link> link_;
  mavlink::Encoder encoder_{1, 1};
  std::mutex tx_mutex_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> streaming_{false};
  std::thread rx_;
  std::thread tx_;
};

// The vehicle flown by a thread from a mailbox the test fills.
class FlyingVehicle {
 public:
  // The test process keeps normal scheduling and unlocked memory unless a
  // test asks (realtime_priority > 0): mlockall would pin a sanitizer's shadow.
  FlyingVehicle(const std::string& url, MavlinkParams params = {}, int realtime_priority = 0)
      : mailbox_(64, core::FullPolicy::kDropNewest) {
    config_.reference.cruise_speed_m_s = 2.0;
    config_.pipeline.realtime_priority = realtime_priority;
    config_.pipeline.lock_memory = false;
    vehicle_ = std::make_unique<MavlinkVehicle>(mavlink::open_link(url), url, params, config_);
    thread_ = std::thread([this] {
      pipeline::PlanInbox inbox(mailbox_, abort_);
      try {
        vehicle_->fly(inbox, nullptr);
      } catch (const std::exception& e) {
        error_ = e.what();
      }
    });
  }
  ~FlyingVehicle() { stop(); }
  void push(pipeline::PlanMessage m) {
    m.arrival_ns = core::monotonic_ns();
    m.width_px = 640;
    m.height_px = 480;
    m.region_count = 13;
    m.free_bits[0] = (1u << 13) - 1;
    m.seq = seq_++;
    (void)mailbox_.push(m, [] { return false; });
  }
  void stop() {
    abort_.store(true);
    if (thread_.joinable()) thread_.join();
  }
  MavlinkVehicle& vehicle() { return *vehicle_; }
  std::string error_;

 private:
  pipeline::PipelineConfig config_;
  core::SpscRing<pipeline::PlanMessage> mailbox_;
  std::atomic<bool> abort_{false};
  std::unique_ptr<MavlinkVehicle> vehicle_;
  std::thread thread_;
  std::uint64_t seq_ = 0;
};

pipeline::PlanMessage ahead(double metres, bool restart = false) {
  pipeline::PlanMessage m;
  m.flown_region = 1;
  m.restart = restart;
  m.plan = plan::ReferencePlan::from_vector({metres, 0, 0}, 1, 5.0, 1);
  return m;
}

TEST(MavlinkVehicle, StreamsFromTheStartHoldsUntilOffboardThenFliesAndHoldsWhenTheStateStops) {
  TestAutopilot ap;
  FlyingVehicle v(ap.url());
  // Nothing heard yet: zero-velocity setpoints (a position would be made up), and our heartbeat.
  ASSERT_TRUE(ap.wait_for([&] { return ap.setpoints_.size() >= 3 && !ap.heartbeats_.empty(); }));
  {
    std::lock_guard lock(ap.mutex_);
    const auto& sp = ap.setpoints_.front();
    EXPECT_EQ(sp.type_mask & 0x7, 0x7);  // position ignored
    EXPECT_EQ(sp.vx, 0.0f);
    EXPECT_EQ(sp.vy, 0.0f);
    EXPECT_EQ(sp.vz, 0.0f);
    EXPECT_EQ(sp.target_system, 1);
    EXPECT_EQ(ap.heartbeats_.front().type, mav::kTypeOnboardController);
    EXPECT_EQ(ap.heartbeats_.front().autopilot, mav::kAutopilotInvalid);
  }
  ap.start_streaming();
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().has_state; }));
  v.push(ahead(10.0));
  // POSCTL: the plan is not flown; position holds at the reported pose.
  std::size_t mark = 0;
  {
    std::lock_guard lock(ap.mutex_);
    mark = ap.setpoints_.size();
  }
  ASSERT_TRUE(ap.wait_for([&] {
    return ap.setpoints_.size() > mark + 2 && ap.setpoints_.back().type_mask == 2552;
  }));
  {
    std::lock_guard lock(ap.mutex_);
    const auto& sp = ap.setpoints_.back();
    EXPECT_NEAR(sp.x, 1.0f, 1e-4);
    EXPECT_NEAR(sp.y, 2.0f, 1e-4);
    EXPECT_NEAR(sp.z, -5.0f, 1e-4);
  }
  // The pilot switches to OFFBOARD: velocity north at the reference speed.
  ap.offboard_.store(true);
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().engaged; }));
  v.push(ahead(10.0));
  ASSERT_TRUE(ap.wait_for([&] { return !ap.setpoints_.empty() && ap.setpoints_.back().type_mask == 2503; }));
  {
    std::lock_guard lock(ap.mutex_);
    const auto& sp = ap.setpoints_.back();
    EXPECT_NEAR(sp.vx, 2.0f, 1e-4);
    EXPECT_NEAR(sp.vy, 0.0f, 1e-4);
    EXPECT_NEAR(sp.vz, 0.0f, 1e-4);
  }
  // What the camera saw reaches the autopilot.
  ASSERT_TRUE(ap.wait_for([&] { return !ap.obstacles_.empty(); }));
  {
    std::lock_guard lock(ap.mutex_);
    EXPECT_EQ(ap.obstacles_.back().frame, mav::kFrameBodyFrd);
    EXPECT_EQ(ap.obstacles_.back().distances[0], ap.obstacles_.back().max_distance + 1);
  }
  // The vehicle state stops: after link_timeout_s, holds at the last pose keep streaming.
  ap.stop_streaming();
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().progress_note().find("LOST") != std::string::npos; }));
  v.push(ahead(10.0));
  {
    std::lock_guard lock(ap.mutex_);
    mark = ap.setpoints_.size();
  }
  ASSERT_TRUE(ap.wait_for([&] { return ap.setpoints_.size() > mark + 3; }));
  {
    std::lock_guard lock(ap.mutex_);
    EXPECT_EQ(ap.setpoints_.back().type_mask, 2552);
    EXPECT_NEAR(ap.setpoints_.back().x, 1.0f, 1e-4);
  }
  v.stop();
  EXPECT_EQ(v.error_, "");
  pipeline::ControlStats stats;
  v.vehicle().report(stats);
  EXPECT_TRUE(stats.link.present);
  EXPECT_EQ(stats.link.final_state, "lost");
  EXPECT_EQ(stats.link.autopilot, "PX4");
  EXPECT_EQ(stats.link.link_losses, 1u);
  EXPECT_GE(stats.link.plans_while_lost, 1u);
  EXPECT_GE(stats.link.plans_not_engaged, 1u);
  EXPECT_EQ(stats.link.arrival_to_setpoint.count(), 3u);
  EXPECT_EQ(stats.plans_received, 3u);
  EXPECT_EQ(stats.link.rx_bad_crc, 0u);
}

// The scheduling policy and priority of each thread of this process
// (/proc/self/task/*/stat: fields 40 and 41, rt_priority and policy).
std::vector<std::pair<int, int>> thread_policies() {
  std::vector<std::pair<int, int>> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::ifstream in(task.path() / "stat");
    const std::string stat((std::istreambuf_iterator<char>(in)), {});
    const std::size_t close = stat.rfind(')');  // the name may hold spaces
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 2));
    std::vector<std::string> f{std::istream_iterator<std::string>(fields), {}};
    // f[0] is field 3 (state): field N is f[N - 3].
    if (f.size() < 39) continue;
    out.emplace_back(std::stoi(f[40 - 3]), std::stoi(f[41 - 3]));
  }
  return out;
}

bool sched_fifo_permitted() {
  bool ok = false;
  std::thread probe([&] {
    sched_param sp{};
    sp.sched_priority = 1;
    ok = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  });
  probe.join();
  return ok;
}

// PX4 times the setpoint stream (OFFBOARD is left after 0.5 s without one):
// fly() runs SCHED_FIFO at pipeline.realtime_priority, and so does the
// receive thread it starts, whose states every setpoint is computed from.
TEST(MavlinkVehicle, TheSetpointStreamAndItsReceiverRunSchedFifoWherePermitted) {
  const bool permitted = sched_fifo_permitted();
  for (const int priority : {0, 23}) {
    TestAutopilot ap;
    FlyingVehicle v(ap.url(), {}, priority);
    ASSERT_TRUE(ap.wait_for([&] { return ap.setpoints_.size() >= 3; }));
    int fifo_threads = 0;
    for (const auto& [rt_priority, policy] : thread_policies()) {
      if (policy == SCHED_FIFO) {
        ++fifo_threads;
        EXPECT_EQ(rt_priority, priority);
      }
    }
    v.stop();
    EXPECT_EQ(v.error_, "");
    pipeline::ControlStats stats;
    v.vehicle().report(stats);
    EXPECT_FALSE(stats.scheduling.memory_locked);
    if (priority == 0 || !permitted) {
      EXPECT_EQ(fifo_threads, 0) << "priority " << priority;
      EXPECT_FALSE(stats.scheduling.sched_fifo);
      if (priority > 0) {
        EXPECT_NE(stats.scheduling.note.find("SCHED_FIFO not permitted"), std::string::npos);
      }
    } else {
      EXPECT_EQ(fifo_threads, 2) << "the setpoint thread and the receive thread";
      EXPECT_TRUE(stats.scheduling.sched_fifo);
      EXPECT_EQ(stats.scheduling.note, "");
    }
  }
}

// vision.horizon: attitude asks the vehicle for its roll and pitch when a
// frame was captured: the state history's, in FLU (pitch nose down).
TEST(MavlinkVehicle, TheAttitudeAtAFramesCaptureComesFromTheStateHistory) {
  TestAutopilot ap;
  ap.offboard_.store(true);
  FlyingVehicle v(ap.url());
  ap.roll_ned_.store(0.1f);
  ap.pitch_ned_.store(0.2f);  // nose up in NED
  ap.start_streaming();
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().engaged; }));
  std::this_thread::sleep_for(200ms);  // a stretch of history at that attitude
  const std::int64_t before_ns = core::monotonic_ns() - 50'000'000;
  ap.roll_ned_.store(-0.3f);
  ap.pitch_ned_.store(-0.05f);
  // The newest state in the history has the new attitude (states come with
  // each position, the attitude beside them).
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().roll_pitch_at(core::monotonic_ns()).x() < -0.29; }));
  const Eigen::Vector2d then = v.vehicle().roll_pitch_at(before_ns);
  EXPECT_NEAR(then.x(), 0.1, 1e-6);
  EXPECT_NEAR(then.y(), -0.2, 1e-6);
  const Eigen::Vector2d now = v.vehicle().roll_pitch_at(core::monotonic_ns());
  EXPECT_NEAR(now.x(), -0.3, 1e-6);
  EXPECT_NEAR(now.y(), 0.05, 1e-6);
  v.stop();
}

TEST(MavlinkVehicle, APlanIsPlacedAtItsFramesCapturePoseOnATurningVehicle) {
  TestAutopilot ap;
  ap.offboard_.store(true);
  FlyingVehicle v(ap.url());
  ap.start_streaming();  // facing north
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().engaged; }));
  std::this_thread::sleep_for(200ms);  // a stretch of history facing north
  const std::int64_t seen_north_unix_ns = core::realtime_ns() - 50'000'000;
  ap.yaw_ned_.store(static_cast<float>(M_PI / 2));  // turns east
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().pose.yaw_rad() < -1.5; }));
  std::this_thread::sleep_for(100ms);
  // A frame captured while still facing north, planned now: north it is.
  pipeline::PlanMessage m = ahead(10.0);
  m.has_capture_time = true;
  m.capture_unix_ns = seen_north_unix_ns;
  v.push(m);
  ASSERT_TRUE(ap.wait_for([&] { return !ap.setpoints_.empty() && ap.setpoints_.back().type_mask == 2503; }));
  {
    std::lock_guard lock(ap.mutex_);
    EXPECT_NEAR(ap.setpoints_.back().vx, 2.0f, 0.05f);
    EXPECT_NEAR(ap.setpoints_.back().vy, 0.0f, 0.05f);
    EXPECT_NEAR(ap.setpoints_.back().yaw, 0.0f, 0.05f);
  }
  // A frame captured now (facing east): east.
  v.push(ahead(10.0, true));
  ASSERT_TRUE(ap.wait_for([&] { return !ap.setpoints_.empty() && ap.setpoints_.back().vy > 1.9f; }));
  v.stop();
  EXPECT_EQ(v.error_, "");
}

TEST(MavlinkVehicle, FramesNotFromTheAutopilotAndGarbageAreCountedAndIgnored) {
  TestAutopilot ap;
  FlyingVehicle v(ap.url());
  ap.start_streaming();
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().has_state; }));
  mavlink::Encoder stranger(42, 1);
  std::mt19937 rng(7);
  for (int i = 0; i < 50; ++i) {
    mavlink::LocalPositionNed p;
    p.x = 100.0f;  // would move the vehicle 100 m if believed
    ap.send(p, &stranger);
    std::vector<std::uint8_t> junk(64);
    for (auto& b : junk) b = static_cast<std::uint8_t>(rng());
    ap.send_bytes(junk);
  }
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().has_state; }));
  std::this_thread::sleep_for(100ms);
  EXPECT_NEAR(v.vehicle().status().pose.p_world_m.x(), 1.0, 1e-6);
  v.stop();
  pipeline::ControlStats stats;
  v.vehicle().report(stats);
  EXPECT_GE(stats.link.foreign_frames, 25u);  // garbage that looks like a frame start can swallow some
  EXPECT_GT(stats.link.rx_garbage_bytes + stats.link.rx_bad_crc, 0u);
  EXPECT_EQ(stats.link.final_state, "ok");
}

TEST(MavlinkVehicle, NeverChangesTheModeUnlessEngageIsSet) {
  {
    TestAutopilot ap;
    FlyingVehicle v(ap.url());
    ap.start_streaming();  // POSCTL
    ASSERT_TRUE(ap.wait_for([&] { return ap.setpoints_.size() >= 60; }));  // 2 s of setpoints
    std::lock_guard lock(ap.mutex_);
    EXPECT_TRUE(ap.commands_.empty());
  }
  TestAutopilot ap;
  MavlinkParams params;
  params.engage = true;
  FlyingVehicle v(ap.url(), params);
  ap.start_streaming();
  // After a second of setpoints (PX4 only switches while they stream): OFFBOARD requested.
  ASSERT_TRUE(ap.wait_for([&] { return !ap.commands_.empty(); }));
  std::lock_guard lock(ap.mutex_);
  const mavlink::CommandLong& c = ap.commands_.front();
  EXPECT_EQ(c.command, mav::kCmdDoSetMode);
  EXPECT_FLOAT_EQ(c.param1, static_cast<float>(mav::kModeFlagCustomModeEnabled));
  EXPECT_FLOAT_EQ(c.param2, static_cast<float>(mav::kPx4MainModeOffboard));
  EXPECT_EQ(c.target_system, 1);
  EXPECT_GE(ap.setpoints_.size(), 20u);
}

// A signed link: the vehicle's send thread signs and its receive thread
// verifies with one Signer (TSan watches the two here). Frames that are
// unsigned or signed with another key are counted and never believed; an
// unsigned HEARTBEAT let through says the autopilot is present and changes
// neither its mode nor its arming.
TEST(MavlinkVehicle, ASignedLinkBelievesOnlyTheKeysFrames) {
  const std::string dir = testing::make_temp_dir("mavlink-vehicle-key");
  const std::string key_path = dir + "/link.key";
  core::write_key_file(key_path, mavlink::kSecretKeyLength, false, "test");
  std::vector<std::uint8_t> bytes = core::read_key_file(key_path, mavlink::kSecretKeyLength, "test");
  mavlink::SecretKey key{};
  ASSERT_TRUE(mavlink::take_secret_key(bytes, key));
  mavlink::Signer ap_signer(key, 1);
  mavlink::SigningVerifier ap_verifier(ap_signer, false);
  TestAutopilot ap;
  ap.sign_with(ap_signer, ap_verifier);
  ap.offboard_.store(true);
  MavlinkParams params;
  params.key_file = key_path;
  params.accept_unsigned_heartbeat = true;
  FlyingVehicle v(ap.url(), params);
  EXPECT_NE(v.vehicle().describe().find("signed, link id 0"), std::string::npos) << v.vehicle().describe();
  ap.start_streaming();
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().engaged && ap.setpoints_.size() >= 5; }));

  mavlink::Encoder plain(1, 1);
  mavlink::SecretKey other = key;
  other[31] ^= 1;
  mavlink::Signer other_signer(other, 1);
  mavlink::Encoder forger(1, 1);
  forger.set_signer(&other_signer);
  mavlink::Heartbeat disarmed;
  disarmed.type = mav::kTypeQuadrotor;
  disarmed.autopilot = mav::kAutopilotPx4;
  disarmed.base_mode = mav::kModeFlagCustomModeEnabled;
  disarmed.custom_mode = mav::kPx4MainModePosctl << mav::kPx4MainModeShift;
  mavlink::LocalPositionNed far;
  far.x = 100.0f;
  constexpr int kEach = 20;
  for (int i = 0; i < kEach; ++i) {
    ap.send(disarmed, &plain);
    ap.send(far, &plain);
    ap.send(far, &forger);
    ap.send(disarmed, &forger);
    std::this_thread::sleep_for(5ms);
  }
  std::this_thread::sleep_for(300ms);
  const MavlinkVehicle::AutopilotStatus st = v.vehicle().status();
  EXPECT_TRUE(st.present);
  EXPECT_TRUE(st.heard);
  EXPECT_TRUE(st.armed) << "an unsigned or forged HEARTBEAT disarmed it";
  EXPECT_TRUE(st.engaged) << "an unsigned or forged HEARTBEAT switched it to POSCTL";
  EXPECT_NEAR(st.pose.p_world_m.x(), 1.0, 1e-6);
  v.stop();
  EXPECT_EQ(v.error_, "");
  pipeline::ControlStats stats;
  v.vehicle().report(stats);
  EXPECT_TRUE(stats.link.signing);
  EXPECT_EQ(stats.link.unsigned_heartbeats, static_cast<std::uint64_t>(kEach));
  EXPECT_EQ(stats.link.rx_unsigned_dropped, static_cast<std::uint64_t>(kEach));
  EXPECT_EQ(stats.link.rx_bad_signature, static_cast<std::uint64_t>(2 * kEach));
  EXPECT_EQ(stats.link.signing_unsigned_accepted, static_cast<std::uint64_t>(kEach));
  EXPECT_GT(stats.link.signing_accepted, 10u);
  EXPECT_EQ(stats.link.rx_replayed, 0u);
  // Everything the vehicle sent was signed with the key, and fresh.
  std::lock_guard lock(ap.mutex_);
  EXPECT_GT(ap_verifier.stats().accepted, 10u);
  EXPECT_EQ(ap.parser_.stats().bad_signature, 0u);
  EXPECT_EQ(ap.parser_.stats().replayed, 0u);
  EXPECT_EQ(ap.parser_.stats().unsigned_dropped, 0u);
  std::filesystem::remove_all(dir);
}

TEST(MavlinkVehicle, AKeyFileThatCannotBeUsedIsAConfigErrorAtConstruction) {
  const std::string dir = testing::make_temp_dir("mavlink-vehicle-badkey");
  const std::string key_path = dir + "/link.key";
  core::write_key_file(key_path, mavlink::kSecretKeyLength, false, "test");
  ASSERT_EQ(::chmod(key_path.c_str(), 0644), 0);
  TestAutopilot ap;
  MavlinkParams params;
  params.key_file = key_path;
  pipeline::PipelineConfig config;
  try {
    MavlinkVehicle vehicle(mavlink::open_link(ap.url()), ap.url(), params, config);
    ADD_FAILURE() << "a key file others may read was accepted";
  } catch (const core::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("mavlink.key_file"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  std::filesystem::remove_all(dir);
}

TEST(MavlinkVehicle, OdometryAloneGivesThePoseInFlu) {
  TestAutopilot ap;
  FlyingVehicle v(ap.url());
  // Facing east (NED yaw +90 deg), 1 m/s forward in the body: east in the world.
  mavlink::Odometry o;
  o.x = 4.0f;
  o.y = -3.0f;
  o.z = -2.0f;
  o.q = to_mavlink_quaternion(quaternion_from_euler({0.0, 0.0, M_PI / 2}));
  o.vx = 1.0f;
  o.frame_id = mav::kFrameLocalNed;
  o.child_frame_id = mav::kFrameBodyFrd;
  o.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  ASSERT_TRUE(ap.wait_for([&] { return !ap.setpoints_.empty(); }));  // the vehicle has spoken: udpin can answer
  ap.send(o);
  ASSERT_TRUE(ap.wait_for([&] { return v.vehicle().status().has_state; }));
  const Pose p = v.vehicle().status().pose;
  EXPECT_TRUE(p.p_world_m.isApprox(Eigen::Vector3d(4, 3, 2), 1e-6)) << p.p_world_m.transpose();
  EXPECT_TRUE(p.v_world_m_s.isApprox(Eigen::Vector3d(0, -1, 0), 1e-6)) << p.v_world_m_s.transpose();
  EXPECT_NEAR(p.yaw_rad(), -M_PI / 2, 1e-6);
  // An odometry in a frame tgboa cannot place is ignored and counted.
  o.frame_id = 20;  // MAV_FRAME_LOCAL_FRD: not north-aligned
  o.x = 100.0f;
  ap.send(o);
  std::this_thread::sleep_for(100ms);
  EXPECT_NEAR(v.vehicle().status().pose.p_world_m.x(), 4.0, 1e-6);
  v.stop();
  pipeline::ControlStats stats;
  v.vehicle().report(stats);
  EXPECT_EQ(stats.link.ignored_frames, 1u);
}

}  // namespace
}  // namespace tgboa::autopilot
