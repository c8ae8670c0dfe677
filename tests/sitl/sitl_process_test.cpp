// `tgboa sitl` as a process, the way `tgboa live` meets it: this test is
// the ground station (its own encoder and parser over a udpout link) and the
// video receiver (the ingest module's RTP source), the child is the drone.
// Every wait is bounded; a HardDeadline ends the binary if anything hangs.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "ingest/ingest_test_support.hpp"
#include "support/run_process.hpp"
#include "tgboa/ingest/video_source.hpp"
#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/link.hpp"
#include "tgboa/mavlink/messages.hpp"
#include "tgboa/mavlink/signing.hpp"
#include "tgboa/core/key_file.hpp"

namespace tgboa::sitl {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using mavlink::SetPositionTargetLocalNed;
namespace mav = mavlink::mav;

std::string cli() { return testing::shell_quote(TGBOA_CLI_PATH); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    out.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

struct Received {
  std::vector<mavlink::LocalPositionNed> positions;
  std::vector<Clock::time_point> heartbeat_times;
  std::size_t attitudes = 0;
  std::size_t odometry = 0;
  std::uint32_t last_custom_mode = 0;
  std::uint8_t heartbeat_sysid = 0;
};

TEST(SitlProcess, FliesVelocitySetpointsOverMavlinkAndStreamsItsCameraOverRtp) {
  ingest::testing::HardDeadline deadline(30s, "tgboa sitl process test");
  const int rtp_port = ingest::testing::free_udp_port();
  const int mavlink_port = ingest::testing::free_udp_port();
  const std::string dir = testing::make_temp_dir("sitl");

  // The receiver binds first, so no frame of the stream is sent to a closed port.
  ingest::IngestParams in;
  in.codec = ingest::Codec::kH264;
  in.bind_address = "127.0.0.1";
  ingest::VideoSource video = ingest::VideoSource::open_rtp(rtp_port, in);
  std::atomic<int> frames_decoded{0};
  ingest::Status video_status;
  std::thread video_thread([&] { video_status = video.run([&](const ingest::DecodedFrame&) { ++frames_decoded; }); });

  std::atomic<bool> child_done{false};
  testing::ProcessResult child;
  const std::string command = cli() + " sitl --seed 3 --rtp 127.0.0.1:" + std::to_string(rtp_port) +
                              " --mavlink udpin://127.0.0.1:" + std::to_string(mavlink_port) +
                              " --auto-offboard --time-limit 3 --quiet --out " + testing::shell_quote(dir);
  std::thread child_thread([&] {
    child = testing::run_command(command);
    child_done.store(true);
  });

  // The ground station: heartbeats at 1 Hz and a north velocity setpoint at
  // 20 Hz, as an offboard computer streams them, until the child ends.
  const std::unique_ptr<mavlink::Link> link = mavlink::open_link("udpout://127.0.0.1:" + std::to_string(mavlink_port));
  mavlink::Encoder encoder(255, 190);
  mavlink::Parser parser;
  std::array<std::uint8_t, mavlink::kMaxFrameLength> out{};
  std::array<std::uint8_t, 4096> buf{};
  Received rx;
  SetPositionTargetLocalNed north;
  north.type_mask = 3527;  // velocity only, yaw ignored
  north.vx = 1.0f;
  north.target_system = 1;
  north.target_component = 1;
  mavlink::Heartbeat gcs_heartbeat;
  gcs_heartbeat.type = mav::kTypeOnboardController;
  gcs_heartbeat.autopilot = mav::kAutopilotInvalid;
  const auto give_up = Clock::now() + 15s;
  auto next_setpoint = Clock::now();
  auto next_heartbeat = Clock::now();
  while (!child_done.load() && Clock::now() < give_up) {
    const auto now = Clock::now();
    if (now >= next_heartbeat) {
      (void)link->send(out.data(), encoder.encode(gcs_heartbeat, out));
      next_heartbeat += 1s;
    }
    if (now >= next_setpoint) {
      (void)link->send(out.data(), encoder.encode(north, out));
      next_setpoint += 50ms;
    }
    const std::size_t n = link->receive(buf.data(), buf.size(), 10ms);
    parser.feed(buf.data(), n, [&](const mavlink::Frame& f) {
      if (f.is<mavlink::Heartbeat>()) {
        rx.heartbeat_times.push_back(Clock::now());
        rx.last_custom_mode = f.as<mavlink::Heartbeat>().custom_mode;
        rx.heartbeat_sysid = f.sysid;
      } else if (f.is<mavlink::LocalPositionNed>()) {
        rx.positions.push_back(f.as<mavlink::LocalPositionNed>());
      } else if (f.is<mavlink::Attitude>()) {
        ++rx.attitudes;
      } else if (f.is<mavlink::Odometry>()) {
        ++rx.odometry;
      }
    });
  }
  child_thread.join();
  // Let the stream's tail in, then end the receiver.
  std::this_thread::sleep_for(200ms);
  video.stop();
  video_thread.join();

  std::printf("[ tgboa sitl ] %d frames decoded\n%s", frames_decoded.load(), child.out.c_str());
  ASSERT_EQ(child.exit_code, 0) << child.err;
  EXPECT_TRUE(video_status.ok) << video_status.message;

  // Telemetry at PX4 SITL's rates, stamped with the simulated clock.
  ASSERT_GE(rx.heartbeat_times.size(), 2U);
  for (std::size_t i = 1; i < rx.heartbeat_times.size(); ++i) {
    const double gap_s = std::chrono::duration<double>(rx.heartbeat_times[i] - rx.heartbeat_times[i - 1]).count();
    EXPECT_NEAR(gap_s, 1.0, 0.25) << "heartbeat " << i;
  }
  EXPECT_EQ(rx.heartbeat_sysid, 1);
  EXPECT_EQ(rx.last_custom_mode, mav::kPx4MainModeOffboard << 16) << "auto offboard";
  ASSERT_GE(rx.positions.size(), 100U);
  const auto& first = rx.positions.front();
  const auto& last = rx.positions.back();
  const double span_s = (last.time_boot_ms - first.time_boot_ms) / 1e3;
  EXPECT_NEAR((static_cast<double>(rx.positions.size()) - 1.0) / span_s, 50.0, 1.0);
  EXPECT_NEAR(static_cast<double>(rx.attitudes), static_cast<double>(rx.positions.size()), 3.0);
  EXPECT_NEAR(static_cast<double>(rx.odometry) / span_s, 30.0, 2.0);
  EXPECT_EQ(parser.stats().bad_crc, 0U);
  // Flown north (NED x), level.
  EXPECT_GT(last.x - first.x, 0.8f);
  EXPECT_NEAR(last.vx, 1.0f, 0.2f);
  EXPECT_NEAR(last.y, 0.0f, 0.2f);
  EXPECT_NEAR(last.z, -1.5f, 0.2f);

  // The camera: 3 s at 90 fps, decoded by the ingest module.
  EXPECT_GE(frames_decoded.load(), ingest::testing::kUnderTsan ? 1 : 90);

  // Its own summary.
  std::ifstream summary_file(dir + "/sitl.json");
  ASSERT_TRUE(summary_file) << "no sitl.json; stderr: " << child.err;
  const nlohmann::json j = nlohmann::json::parse(summary_file);
  EXPECT_TRUE(j["judged"].get<bool>());
  EXPECT_EQ(j["outcome"], "time limit");
  EXPECT_EQ(j["flight"]["collided"], false);
  EXPECT_GE(j["setpoints"]["velocity"].get<int>(), 40);
  EXPECT_EQ(j["setpoints"]["rejected"], 0);
  EXPECT_EQ(j["offboard"]["auto_entries"], 1);
  EXPECT_EQ(j["offboard"]["losses"], 0);
  EXPECT_EQ(j["final_mode"], "OFFBOARD");
  EXPECT_GE(j["frames_ignored"].get<int>(), 2) << "the ground station's heartbeats";
  EXPECT_EQ(j["frames_for_other_systems"], 0);
  EXPECT_GE(j["camera"]["frames_streamed"].get<int>(), frames_decoded.load());
  EXPECT_GE(j["sent"]["local_position_ned"].get<int>(), 140);
  EXPECT_EQ(j["mavlink"]["parser"]["bad_crc"], 0);
  EXPECT_GE(j["physics"]["steps"].get<int>(), 2900);
  EXPECT_FALSE(j.contains("error"));
  EXPECT_NE(child.out.find("flight: FAILED (time limit)"), std::string::npos) << child.out;
  std::filesystem::remove_all(dir);
}

// A signed link (tgboa sitl --mavlink-key): this ground station signs its
// heartbeats and north setpoints with the key and checks the drone's
// signatures; mixed in, from the moment the drone answers, an attacker on
// the same link sends south setpoints unsigned, south setpoints signed with
// another key, and replays of a signed south setpoint it captured. Only the
// signed ones may move the vehicle; the others are counted in sitl.json.
TEST(SitlProcess, OnASignedLinkOnlyTheKeysFreshFramesSteer) {
  ingest::testing::HardDeadline deadline(40s, "tgboa sitl signed link test");
  const int rtp_port = ingest::testing::free_udp_port();
  const int mavlink_port = ingest::testing::free_udp_port();
  const std::string dir = testing::make_temp_dir("sitl-signed");
  const std::string key_path = dir + "/mavlink.key";
  const testing::ProcessResult keygen = testing::run_command(cli() + " keygen mavlink " + testing::shell_quote(key_path));
  ASSERT_EQ(keygen.exit_code, 0) << keygen.err;
  std::vector<std::uint8_t> key_bytes = core::read_key_file(key_path, mavlink::kSecretKeyLength, "test");
  mavlink::SecretKey key{};
  ASSERT_TRUE(mavlink::take_secret_key(key_bytes, key));

  ingest::IngestParams in;
  in.codec = ingest::Codec::kH264;
  in.bind_address = "127.0.0.1";
  ingest::VideoSource video = ingest::VideoSource::open_rtp(rtp_port, in);
  std::thread video_thread([&] { (void)video.run([](const ingest::DecodedFrame&) {}); });

  std::atomic<bool> child_done{false};
  testing::ProcessResult child;
  const std::string command = cli() + " sitl --seed 3 --rtp 127.0.0.1:" + std::to_string(rtp_port) +
                              " --mavlink udpin://127.0.0.1:" + std::to_string(mavlink_port) +
                              " --mavlink-key " + testing::shell_quote(key_path) +
                              " --auto-offboard --time-limit 3 --quiet --out " + testing::shell_quote(dir);
  std::thread child_thread([&] {
    child = testing::run_command(command);
    child_done.store(true);
  });

  const std::unique_ptr<mavlink::Link> link = mavlink::open_link("udpout://127.0.0.1:" + std::to_string(mavlink_port));
  mavlink::Signer signer(key, 0);
  mavlink::Encoder encoder(255, 190);
  encoder.set_signer(&signer);
  mavlink::SigningVerifier verifier(signer, false);
  mavlink::Parser parser;
  parser.set_verifier(&verifier);
  // The attacker: the ground station's ids, no key or another one.
  mavlink::Encoder plain(255, 190);
  mavlink::SecretKey other_key = key;
  other_key[0] ^= 0x5A;
  mavlink::Signer other_signer(other_key, 0);
  mavlink::Encoder forger(255, 190);
  forger.set_signer(&other_signer);

  std::array<std::uint8_t, mavlink::kMaxFrameLength> out{};
  std::array<std::uint8_t, 4096> buf{};
  SetPositionTargetLocalNed north;
  north.type_mask = 3527;
  north.vx = 1.0f;
  north.target_system = 1;
  north.target_component = 1;
  SetPositionTargetLocalNed south = north;
  south.vx = -3.0f;
  mavlink::Heartbeat gcs_heartbeat;
  gcs_heartbeat.type = mav::kTypeOnboardController;
  gcs_heartbeat.autopilot = mav::kAutopilotInvalid;
  std::vector<std::uint8_t> captured;  // a signed south setpoint, sent once before OFFBOARD
  std::uint64_t signed_setpoints = 0, unsigned_sent = 0, foreign_sent = 0, replays_sent = 0;
  std::vector<mavlink::LocalPositionNed> positions;
  std::uint32_t last_custom_mode = 0;
  std::size_t heartbeats = 0;
  bool ready = false;
  Clock::time_point ready_at{};
  const auto give_up = Clock::now() + 25s;
  auto next_setpoint = Clock::now(), next_heartbeat = Clock::now(), next_attack = Clock::now();
  int attack_turn = 0;
  while (!child_done.load() && Clock::now() < give_up) {
    const auto now = Clock::now();
    if (now >= next_heartbeat) {
      (void)link->send(out.data(), encoder.encode(gcs_heartbeat, out));
      next_heartbeat += 1s;
    }
    if (now >= next_setpoint) {
      if (ready && captured.empty()) {
        // Not flown (POSCTL), but a signed frame an attacker can record.
        const std::size_t n = encoder.encode(south, out);
        captured.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
        (void)link->send(captured.data(), captured.size());
      } else {
        (void)link->send(out.data(), encoder.encode(north, out));
      }
      ++signed_setpoints;
      next_setpoint += 50ms;
    }
    // Until 0.5 s before the time limit (by the drone's own clock): what is
    // sent after the drone stops listening cannot be counted by it.
    const bool drone_listening = !positions.empty() && positions.back().time_boot_ms < 2500;
    if (ready && drone_listening && now >= ready_at + 700ms && now >= next_attack) {
      switch (attack_turn++ % 3) {
        case 0:
          if (link->send(out.data(), plain.encode(south, out))) ++unsigned_sent;
          break;
        case 1:
          if (link->send(out.data(), forger.encode(south, out))) ++foreign_sent;
          break;
        default:
          if (link->send(captured.data(), captured.size())) ++replays_sent;
          break;
      }
      next_attack = now + 30ms;
    }
    const std::size_t n = link->receive(buf.data(), buf.size(), 10ms);
    parser.feed(buf.data(), n, [&](const mavlink::Frame& f) {
      EXPECT_TRUE(f.is_signed);
      if (f.is<mavlink::Heartbeat>()) {
        ++heartbeats;
        last_custom_mode = f.as<mavlink::Heartbeat>().custom_mode;
      } else if (f.is<mavlink::LocalPositionNed>()) {
        positions.push_back(f.as<mavlink::LocalPositionNed>());
        if (!ready) {
          ready = true;  // the drone hears us: from now on nothing sent is lost to an unbound port
          ready_at = Clock::now();
        }
      }
    });
  }
  child_thread.join();
  std::this_thread::sleep_for(200ms);
  video.stop();
  video_thread.join();

  std::printf("[ tgboa sitl, signed ] sent %llu signed setpoints; attacks: %llu unsigned, %llu other key, "
              "%llu replays\n%s",
              static_cast<unsigned long long>(signed_setpoints), static_cast<unsigned long long>(unsigned_sent),
              static_cast<unsigned long long>(foreign_sent), static_cast<unsigned long long>(replays_sent),
              child.out.c_str());
  ASSERT_EQ(child.exit_code, 0) << child.err;
  ASSERT_FALSE(captured.empty());
  EXPECT_GT(unsigned_sent, 5U);
  EXPECT_GT(foreign_sent, 5U);
  EXPECT_GT(replays_sent, 5U);

  // The drone's frames, verified here: all signed with the key, fresh.
  EXPECT_EQ(parser.stats().bad_signature, 0U);
  EXPECT_EQ(parser.stats().replayed, 0U);
  EXPECT_EQ(parser.stats().unsigned_dropped, 0U);
  EXPECT_EQ(parser.stats().bad_crc, 0U);
  EXPECT_GE(heartbeats, 2U);
  EXPECT_EQ(last_custom_mode, mav::kPx4MainModeOffboard << 16);
  ASSERT_GE(positions.size(), 50U);
  // Flown north at the signed setpoints' 1 m/s: no -3 m/s ever took hold.
  EXPECT_GT(positions.back().x - positions.front().x, 0.8f);
  EXPECT_NEAR(positions.back().vx, 1.0f, 0.2f);
  float min_vx = 0.0f;
  for (const auto& p : positions) min_vx = std::min(min_vx, p.vx);
  EXPECT_GT(min_vx, -0.2f) << "the vehicle moved south";

  std::ifstream summary_file(dir + "/sitl.json");
  ASSERT_TRUE(summary_file) << "no sitl.json; stderr: " << child.err;
  const nlohmann::json j = nlohmann::json::parse(summary_file);
  const nlohmann::json& p = j["mavlink"]["parser"];
  const nlohmann::json& g = j["mavlink"]["signing"];
  std::printf("[ tgboa sitl, signed ] sitl.json parser %s\n  signing %s\n  setpoints %s\n", p.dump().c_str(),
              g.dump().c_str(), j["setpoints"].dump().c_str());
  EXPECT_EQ(g["enabled"], true);
  EXPECT_EQ(p["unsigned_dropped"].get<std::uint64_t>(), unsigned_sent);
  EXPECT_EQ(p["bad_signature"].get<std::uint64_t>(), foreign_sent);
  EXPECT_EQ(p["replayed"].get<std::uint64_t>(), replays_sent);
  EXPECT_EQ(g["replayed"].get<std::uint64_t>(), replays_sent);
  EXPECT_EQ(g["unsigned_rejected"].get<std::uint64_t>(), unsigned_sent);
  EXPECT_EQ(p["sequence_gaps"], 0) << "the attack's frames are not the ground station's sequence";
  // Every setpoint the autopilot took was one of the ground station's signed ones.
  EXPECT_LE(j["setpoints"]["velocity"].get<std::uint64_t>(), signed_setpoints);
  EXPECT_GE(j["setpoints"]["velocity"].get<std::uint64_t>(), 40U);
  EXPECT_EQ(j["setpoints"]["rejected"], 0);
  EXPECT_EQ(j["final_mode"], "OFFBOARD");
  EXPECT_EQ(j["offboard"]["losses"], 0);
  EXPECT_NE(child.out.find("signing: on"), std::string::npos) << child.out;
  std::filesystem::remove_all(dir);
}

TEST(SitlProcess, AKeyFileOthersCanReadIsOneLineAndExit2) {
  ingest::testing::HardDeadline deadline(30s, "tgboa sitl key file mode");
  const std::string dir = testing::make_temp_dir("sitl-key-mode");
  const std::string key_path = dir + "/mavlink.key";
  ASSERT_EQ(testing::run_command(cli() + " keygen mavlink " + testing::shell_quote(key_path)).exit_code, 0);
  ASSERT_EQ(::chmod(key_path.c_str(), 0644), 0);
  const testing::ProcessResult r = testing::run_command(
      cli() + " sitl --rtp 127.0.0.1:5600 --mavlink udpin://127.0.0.1:" +
      std::to_string(ingest::testing::free_udp_port()) + " --mavlink-key " + testing::shell_quote(key_path));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  ASSERT_EQ(lines_of(r.err).size(), 1U) << r.err;
  EXPECT_NE(r.err.find("sitl.key_file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0644"), std::string::npos) << r.err;
  std::filesystem::remove_all(dir);
}

TEST(SitlProcess, BadArgumentsAreOneLineAndExit2) {
  ingest::testing::HardDeadline deadline(30s, "tgboa sitl bad arguments");
  for (const std::string args : {"--rtp 127.0.0.1 --mavlink udpin://127.0.0.1:14540",
                                 "--rtp 127.0.0.1:0 --mavlink udpin://127.0.0.1:14540",
                                 "--rtp 127.0.0.1:5600 --mavlink tcp://127.0.0.1:14540",
                                 "--rtp 127.0.0.1:5600", "--rtp 127.0.0.1:5600 --mavlink udpin://127.0.0.1:14540 "
                                                         "--time-limit -1",
                                 "--rtp 127.0.0.1:5600 --mavlink udpin://127.0.0.1:14540 --world /nonexistent.yaml"}) {
    const testing::ProcessResult r = testing::run_command(cli() + " sitl " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(lines_of(r.err).size(), 1U) << args << ": " << r.err;
  }
}

TEST(SitlProcess, ALinkThatCannotOpenIsOneLineAndExit1) {
  ingest::testing::HardDeadline deadline(30s, "tgboa sitl link failure");
  // 192.0.2.1 (TEST-NET-1) is no address of this host: bind fails.
  const testing::ProcessResult r =
      testing::run_command(cli() + " sitl --rtp 127.0.0.1:5600 --mavlink udpin://192.0.2.1:14540 --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ASSERT_EQ(lines_of(r.err).size(), 1U) << r.err;
  EXPECT_EQ(r.err.rfind("tgboa sitl: ", 0), 0U) << r.err;
}

}  // namespace
}  // namespace tgboa::sitl
