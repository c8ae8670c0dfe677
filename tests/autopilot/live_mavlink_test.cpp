// `tgboa live --mavlink` as a user runs it, against an autopilot that is not
// ours: tests/mavlink/peer/autopilot.mjs (node-mavlink) plays PX4 SITL on
// loopback UDP, `tgboa send` is the camera. Three processes, real sockets,
// each under a timeout. What node-mavlink heard is checked against the
// contract (docs/mavlink.md: rates, type masks, OBSTACLE_DISTANCE cells), and
// what tgboa says it did (summary, JSONL) against what node saw. The second
// test mixes every kind of bad input into the autopilot's stream
// (bad_input.mjs) and checks that each lands in its own parser counter and
// that none of the forged states (all 100 m north) steered the vehicle.
// The signed tests fly the same with a key on both sides (tgboa
// --mavlink-key, autopilot.mjs --key: node-mavlink signs and verifies), then
// with an attacker's frames mixed in (unsigned, another key, replays).
// A missing node or peer fails, never skips: tools/setup installs both.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tgboa/bench/udp_port.hpp"
#include "support/run_process.hpp"

namespace tgboa::autopilot {
namespace {

using nlohmann::json;
using testing::run_command;
using testing::shell_quote;

const std::string kPeerDir = std::string(TGBOA_SOURCE_DIR) + "/tests/mavlink/peer";
constexpr int kFlightSeconds = 6;
// Below the 30 Hz setpoint stream, so that the stream's own rate shows: each
// plan is also sent at once, and at 90 fps the plans alone would set it.
constexpr int kCameraFps = 15;
// PX4 leaves OFFBOARD when setpoints stop for 0.5 s (COM_OF_LOSS_T at its
// shortest useful value); tgboa must never come near that.
constexpr double kMaxSetpointGapS = 0.5;
constexpr int kTypeMaskNoState = 3527;   // zero velocity, yaw ignored
constexpr int kTypeMaskHold = 2552;      // position + yaw
constexpr int kTypeMaskVelocity = 2503;  // velocity + yaw
constexpr int kUnknownCell = 65535;
constexpr double kGoalNorthM = 30.0;

std::string peer_missing() {
  if (run_command("command -v node").exit_code != 0) {
    return "node is not installed: run tools/setup (it installs nodejs and the node-mavlink peer)";
  }
  if (!std::filesystem::exists(kPeerDir + "/node_modules/node-mavlink/package.json")) {
    return "tests/mavlink/peer/node_modules is missing: run tools/setup (npm ci of the pinned node-mavlink)";
  }
  return "";
}

int free_udp_port() { return bench::free_udp_port(); }

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double num(const json& v) {
  if (v.is_number()) return v.get<double>();
  return std::nan("");  // the peer writes NaN as "NaN"
}

struct Flight {
  int exit_code = -1;
  std::string log;  // every child's stderr, for failure messages
  json peer;        // autopilot.mjs's summary
  json summary;     // tgboa's --summary
  std::vector<json> setpoint_lines;  // tgboa's {"setpoint": ...}
  std::vector<json> event_lines;
  std::vector<json> frame_lines;
  int bad_lines = 0;  // not JSON (a setpoint's NaN printed bare, a torn last line)
};

// One flight: autopilot.mjs listening on a free port (it reports the port on
// stderr once bound), `tgboa send` streaming the layout scene, `tgboa live`
// flying to 30 m north. The node autopilot is stopped with SIGTERM once tgboa
// has exited, so its summary covers the whole flight.
// live_args go to `tgboa live` (a key, a profile).
Flight fly(const std::string& dir, const std::string& peer_args, const std::string& live_args = "") {
  Flight f;
  const int rtp_port = free_udp_port();
  if (rtp_port <= 0) {
    f.log = "no free UDP port";
    return f;
  }
  const std::string cli = shell_quote(TGBOA_CLI_PATH);
  const std::string d = shell_quote(dir);
  const std::string script =
      "cd " + d + " || exit 97\n"
      "node " + shell_quote(kPeerDir + "/autopilot.mjs") + " --listen 0 --seconds 25 --auto-offboard " + peer_args +
      " > peer.json 2> peer.err & ap=$!\n"
      // node binds in ~0.1 s; give a loaded machine 5 s.
      "i=0; until grep -q '\"ready\"' peer.err 2>/dev/null; do i=$((i+1)); "
      "if [ $i -gt 100 ]; then kill $ap; exit 98; fi; sleep 0.05; done\n"
      "mav=$(sed -n 's/.*\"port\":\\([0-9]*\\).*/\\1/p' peer.err | head -n 1)\n"
      "[ -n \"$mav\" ] || { kill $ap; exit 99; }\n" +
      cli + " send --port " + std::to_string(rtp_port) + " --duration " + std::to_string(kFlightSeconds + 2) +
      " --fps " + std::to_string(kCameraFps) + " > send.log 2>&1 & snd=$!\n"
      "timeout -k 2 " + std::to_string(kFlightSeconds + 8) + " " + cli + " live --rtp " +
      std::to_string(rtp_port) + " --bind 127.0.0.1 --mavlink udpout://127.0.0.1:$mav --goal " +
      std::to_string(static_cast<int>(kGoalNorthM)) + ",0,-5 --duration " + std::to_string(kFlightSeconds) +
      " --summary s.json --jsonl j.jsonl --quiet " + live_args + " > live.out 2> live.err\n"
      "rc=$?\n"
      "kill -TERM $ap; wait $ap; kill $snd 2>/dev/null; wait $snd 2>/dev/null\n"
      "exit $rc\n";
  {
    std::ofstream out(dir + "/flight.sh");
    out << script;
  }
  // GNU timeout signals its whole process group: a hung child takes the rest with it.
  const auto r = run_command("timeout -k 3 28 sh " + shell_quote(dir + "/flight.sh"));
  f.exit_code = r.exit_code;
  f.log = "exit " + std::to_string(r.exit_code) + "\n--- live.err\n" + read_file(dir + "/live.err") +
          "--- live.out\n" + read_file(dir + "/live.out") + "--- peer.err\n" + read_file(dir + "/peer.err") +
          "--- send.log\n" + read_file(dir + "/send.log") + r.err;
  const std::string peer = read_file(dir + "/peer.json");
  if (json::accept(peer)) f.peer = json::parse(peer);
  const std::string summary = read_file(dir + "/s.json");
  if (json::accept(summary)) f.summary = json::parse(summary);
  std::ifstream lines(dir + "/j.jsonl");
  for (std::string line; std::getline(lines, line);) {
    if (!json::accept(line)) {
      f.log += "\nbad JSONL line: " + line;
      ++f.bad_lines;
      continue;
    }
    json j = json::parse(line);
    if (j.contains("setpoint")) {
      f.setpoint_lines.push_back(j["setpoint"]);
    } else if (j.contains("event")) {
      f.event_lines.push_back(j);
    } else {
      f.frame_lines.push_back(j);
    }
  }
  return f;
}

class LiveMavlink : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string missing = peer_missing();
    ASSERT_TRUE(missing.empty()) << missing;
    dir_ = testing::make_temp_dir("live_mavlink");
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);  // kept for a post-mortem otherwise
  }
  std::string dir_;
};

// What must hold of every flight, clean or under bad input.
void expect_flown(const Flight& f) {
  ASSERT_EQ(f.exit_code, 0) << f.log;
  ASSERT_TRUE(f.peer.is_object()) << "no summary from autopilot.mjs\n" << f.log;
  ASSERT_TRUE(f.summary.is_object()) << "no tgboa summary\n" << f.log;
  const json& p = f.peer;

  // --- What node-mavlink heard.
  EXPECT_EQ(p["crc_errors"], 0);
  EXPECT_EQ(p["unknown"], 0);
  // HEARTBEAT: one sender, tgboa as an onboard controller on the autopilot's system, at 1 Hz.
  const json& hbs = p["heartbeats"]["distinct"];
  ASSERT_EQ(hbs.size(), 1U) << hbs;
  const json& hb = hbs[0];
  EXPECT_EQ(hb["sysid"], 1);
  EXPECT_EQ(hb["compid"], 191);
  EXPECT_EQ(hb["type"], 18);      // MAV_TYPE_ONBOARD_CONTROLLER
  EXPECT_EQ(hb["autopilot"], 8);  // MAV_AUTOPILOT_INVALID
  ASSERT_GE(hb["count"].get<int>(), kFlightSeconds - 1) << hb;
  const double hb_span = hb["last_t"].get<double>() - hb["first_t"].get<double>();
  const double hb_rate = (hb["count"].get<double>() - 1) / hb_span;
  EXPECT_NEAR(hb_rate, 1.0, 0.15) << hb;
  EXPECT_LT(hb["max_gap"].get<double>(), 1.5) << hb;

  // SET_POSITION_TARGET_LOCAL_NED: streamed without a gap PX4 would act on, at ~30 Hz.
  const json& sps = p["setpoints"];
  const json& samples = sps["samples"];
  ASSERT_GT(samples.size(), 30U) << f.log;
  EXPECT_EQ(sps["dropped"], 0);
  EXPECT_LT(sps["max_gap"].get<double>(), kMaxSetpointGapS) << "PX4 would have left OFFBOARD";
  const double sp_span = samples.back()["t"].get<double>() - samples.front()["t"].get<double>();
  // 30 Hz, plus a setpoint at once for each plan that does not fall on the
  // stream's own tick (which it then replaces): 30 to 30 + the plan rate.
  const double sp_rate = static_cast<double>(samples.size() - 1) / sp_span;
  EXPECT_GE(sp_rate, 28.0);
  EXPECT_LE(sp_rate, 30.0 + kCameraFps + 2.0);
  std::vector<double> gaps;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    gaps.push_back(samples[i]["t"].get<double>() - samples[i - 1]["t"].get<double>());
  }
  std::sort(gaps.begin(), gaps.end());
  // The stream's period is 33 ms; a late wake of either process stretches a few.
  EXPECT_LE(gaps[gaps.size() * 99 / 100], 0.08) << "p99 setpoint gap";
  bool in_offboard = false;
  int velocity_in_offboard = 0, before_offboard = 0;
  for (const json& s : samples) {
    EXPECT_EQ(s["sysid"], 1);
    EXPECT_EQ(s["compid"], 191);
    EXPECT_EQ(s["target_system"], 1);
    EXPECT_EQ(s["target_component"], 1);
    EXPECT_EQ(s["frame"], 1);  // MAV_FRAME_LOCAL_NED
    const int mask = s["type_mask"].get<int>();
    if (!s["offboard"].get<bool>() && !in_offboard) {
      // Before OFFBOARD: a stop (no state yet) or a hold where the vehicle is.
      ++before_offboard;
      EXPECT_TRUE(mask == kTypeMaskNoState || mask == kTypeMaskHold) << s;
      continue;
    }
    in_offboard = true;
    // Once in OFFBOARD: the plan's velocity + yaw, or a hold (nothing free, a stale camera).
    EXPECT_TRUE(mask == kTypeMaskVelocity || mask == kTypeMaskHold) << s;
    if (mask == kTypeMaskVelocity) {
      ++velocity_in_offboard;
      EXPECT_LE(std::hypot(num(s["vx"]), num(s["vy"]), num(s["vz"])), 2.0 + 1e-3) << s;  // cruise speed
      // The goal is north: a state forged 100 m north would have turned this south.
      EXPECT_GT(num(s["vx"]), 0.0) << s;
    } else {
      EXPECT_LT(std::abs(num(s["x"])), kGoalNorthM + 5) << s;
    }
  }
  EXPECT_GT(before_offboard, 0);
  EXPECT_TRUE(in_offboard);
  EXPECT_GT(velocity_in_offboard, 30);
  const int first_mask = samples.front()["type_mask"].get<int>();
  EXPECT_TRUE(first_mask == kTypeMaskNoState || first_mask == kTypeMaskHold) << samples.front();

  // OBSTACLE_DISTANCE: 10 Hz, body FRD, 5-degree cells, the view's cells known, the rest unknown.
  const json& od = p["obstacle_distance"];
  const json& ods = od["samples"];
  ASSERT_GT(ods.size(), 10U) << od["count"];
  const double od_rate =
      static_cast<double>(ods.size() - 1) / (ods.back()["t"].get<double>() - ods.front()["t"].get<double>());
  EXPECT_NEAR(od_rate, 10.0, 1.5);
  EXPECT_LT(od["max_gap"].get<double>(), 0.3);
  for (const json& o : ods) {
    EXPECT_EQ(o["frame"], 12);  // MAV_FRAME_BODY_FRD
    EXPECT_EQ(o["increment"], 5);
    EXPECT_EQ(num(o["increment_f"]), 5.0);
    const double offset = num(o["angle_offset"]);
    EXPECT_EQ(std::fmod(std::abs(offset), 5.0), 0.0) << offset;
    const int max_d = o["max_distance"].get<int>();
    int known = 0;
    for (const json& c : o["distances"]) {
      const int v = c.get<int>();
      if (v == kUnknownCell) continue;
      ++known;
      EXPECT_TRUE(v == max_d || v == max_d + 1) << v << " of max " << max_d;
    }
    // A 640 px image at fx 1000 spans +-17.7 deg: 7 cells of 5 deg (-15 .. +15).
    EXPECT_EQ(known, 7) << o["distances"];
    EXPECT_EQ(offset, -15.0);
  }

  // OFFBOARD once, and kept while tgboa streamed (the peer drops to POSCTL
  // 0.5 s after the stream ends, which may fall before its SIGTERM).
  int mode_changes_in_flight = 0;
  for (const json& c : p["mode"]["changes"]) {
    if (c["t"].get<double>() > samples.back()["t"].get<double>()) continue;
    ++mode_changes_in_flight;
    EXPECT_EQ(c["custom_mode"], 6 << 16) << c;
  }
  EXPECT_EQ(mode_changes_in_flight, 1) << p["mode"];

  // --- What tgboa says.
  const json& l = f.summary["vehicle_link"];
  ASSERT_TRUE(l.is_object()) << f.summary.dump(1);
  EXPECT_EQ(l["state"], "ok");
  EXPECT_EQ(l["autopilot"], "PX4");
  EXPECT_EQ(l["autopilot_mode"], "OFFBOARD");
  EXPECT_GT(l["sent"]["setpoints"].get<int>(), 0);
  EXPECT_EQ(l["sent"]["send_errors"], 0);
  EXPECT_GT(l["received"]["states"].get<int>(), 0);
  EXPECT_GT(l["received"]["heartbeats"].get<int>(), 0);
  EXPECT_GT(l["arrival_to_setpoint_us"]["count"].get<int>(), 0);
  EXPECT_EQ(l["failsafe"]["link_losses"], 0);
  // What tgboa sent is what node heard (loopback drops nothing at these rates).
  EXPECT_EQ(l["sent"]["setpoints"], sps["count"]);
  EXPECT_EQ(l["sent"]["obstacle_distance"], od["count"]);
  EXPECT_EQ(l["sent"]["heartbeats"], hb["count"]);

  // JSONL: every setpoint names the frame whose plan made it.
  EXPECT_EQ(f.bad_lines, 0) << f.log;
  ASSERT_FALSE(f.frame_lines.empty()) << f.log;
  std::vector<std::uint64_t> frame_seqs;
  for (const json& fr : f.frame_lines) frame_seqs.push_back(fr["seq"].get<std::uint64_t>());
  std::sort(frame_seqs.begin(), frame_seqs.end());
  ASSERT_EQ(f.setpoint_lines.size(), sps["count"].get<std::size_t>());
  int with_plan = 0, fresh_matched = 0;
  for (const json& s : f.setpoint_lines) {
    if (s["plan_seq"].is_null()) continue;
    ++with_plan;
    const auto seq = s["plan_seq"].get<std::uint64_t>();
    EXPECT_TRUE(std::binary_search(frame_seqs.begin(), frame_seqs.end(), seq)) << s;
    if (s["fresh"].get<bool>()) ++fresh_matched;
    if (s["hold"].get<bool>()) {
      EXPECT_LT(std::abs(s["p_ned_m"][0].get<double>()), kGoalNorthM + 5) << s;
    }
  }
  EXPECT_GT(with_plan, 0);
  EXPECT_GT(fresh_matched, 0);
  const bool engaged = std::any_of(f.event_lines.begin(), f.event_lines.end(),
                                   [](const json& e) { return e["event"] == "engaged"; });
  EXPECT_TRUE(engaged) << "no engaged event in the JSONL";
  for (const json& e : f.event_lines) EXPECT_LT(std::abs(e["p_m"][0].get<double>()), kGoalNorthM + 5) << e;

  // --- The vehicle moved, north, flown by tgboa.
  const json& start = p["start_position"];
  const json& last = p["position_at_last_setpoint"];
  ASSERT_TRUE(start.is_object() && last.is_object()) << p["final_position"];
  EXPECT_GT(last["x"].get<double>() - start["x"].get<double>(), 2.0) << last;
  EXPECT_GT(p["final_position"]["x"].get<double>(), start["x"].get<double>() + 2.0);
  EXPECT_LT(std::abs(last["y"].get<double>()), 3.0) << last;
  // tgboa's last pose (FLU, x north, y west, z up) is the one node reported last (NED).
  const json& fp = f.summary["control"]["final_position_m"];
  EXPECT_NEAR(fp[0].get<double>(), last["x"].get<double>(), 0.3) << fp;
  EXPECT_NEAR(fp[1].get<double>(), -last["y"].get<double>(), 0.3) << fp;
  EXPECT_NEAR(fp[2].get<double>(), -last["z"].get<double>(), 0.3) << fp;
}

TEST_F(LiveMavlink, NodeAutopilotFlownNorthByTgboa) {
  const Flight f = fly(dir_, "");
  expect_flown(f);
  if (HasFatalFailure()) return;
  const json& parser = f.summary["vehicle_link"]["parser"];
  EXPECT_EQ(parser["bad_crc"], 0);
  EXPECT_EQ(parser["garbage_bytes"], 0);
  EXPECT_EQ(parser["unknown_id"], 0);
  EXPECT_EQ(parser["sequence_gaps"], 0);
  EXPECT_EQ(f.summary["vehicle_link"]["received"]["foreign_frames"], 0);
}

TEST_F(LiveMavlink, BadInputOnTheMavlinkPortIsCountedAndNeverFlown) {
  // 60 bad datagrams a second against the autopilot's 100 good ones, from
  // 0.3 s to 4 s after tgboa's first datagram: all inside the 6 s tgboa listens.
  const Flight f = fly(dir_, "--bad-input all --bad-rate 60 --bad-seed 7 --bad-start 0.3 --bad-stop 4");
  expect_flown(f);
  if (HasFatalFailure()) return;
  const json& bad = f.peer["bad_input"];
  ASSERT_TRUE(bad.is_object()) << f.peer.dump(1).substr(0, 2000);
  const json& kinds = bad["kinds"];
  const json& l = f.summary["vehicle_link"];
  const json& parser = l["parser"];
  auto frames = [&](const char* kind) { return kinds[kind]["frames"].get<std::uint64_t>(); };
  for (const auto& [kind, k] : kinds.items()) EXPECT_GT(k["sent"].get<int>(), 5) << kind;

  // The table, for the record (one line per kind: sent, counter, count seen).
  std::string table;
  for (const auto& [kind, k] : kinds.items()) {
    const std::string counter = k["counter"];
    const json& seen = counter == "foreign_frames" ? l["received"]["foreign_frames"] : parser[counter];
    table += kind + ": sent " + k["sent"].dump() + " (" + k["bytes"].dump() + " bytes) -> " + counter + " " +
             seen.dump() + "\n";
  }
  table += "garbage_bytes_expected " + bad["garbage_bytes_expected"].dump() + "\n";
  std::cout << table << "parser " << parser.dump() << "\nreceived " << l["received"].dump() << "\nlink "
            << l["state"] << " in " << l["autopilot_mode"] << ", max_state_gap_s " << l["failsafe"]["max_state_gap_s"]
            << ", node's largest setpoint gap " << f.peer["setpoints"]["max_gap"] << " s, tgboa's final position (FLU) "
            << f.summary["control"]["final_position_m"] << ", node's at the last setpoint (NED) "
            << f.peer["position_at_last_setpoint"] << "\n";

  // Each kind in its own counter, exactly: the frames are built so that none
  // can be counted twice (bad_input.mjs).
  EXPECT_EQ(parser["bad_crc"].get<std::uint64_t>(), frames("bad_crc") + frames("cut"));
  EXPECT_EQ(parser["v1_frames"].get<std::uint64_t>(), frames("v1"));
  EXPECT_EQ(parser["unknown_id"].get<std::uint64_t>(), frames("unknown_id"));
  EXPECT_EQ(parser["signed_dropped"].get<std::uint64_t>(), frames("signed"));
  EXPECT_EQ(parser["truncated"].get<std::uint64_t>(), frames("overlong"));
  EXPECT_EQ(parser["unknown_incompat"].get<std::uint64_t>(), frames("bad_incompat"));
  EXPECT_EQ(parser["bad_signature"], 0);
  EXPECT_EQ(l["received"]["foreign_frames"].get<std::uint64_t>(), frames("foreign"));
  // A rejected candidate's bytes are all garbage, and nothing else is.
  EXPECT_EQ(parser["garbage_bytes"], bad["garbage_bytes_expected"]);
  // The frames consumed whole (v1, unknown id, signed) carry the autopilot's
  // own sequence numbers: none lost, none counted twice.
  EXPECT_EQ(parser["sequence_gaps"], 0);

  // The link never faltered: every good state came through between the bad ones.
  EXPECT_LT(l["failsafe"]["max_state_gap_s"].get<double>(), 0.2);
  // ... and none of the forged states was flown from: expect_flown saw every
  // velocity setpoint point north (from 100 m north, the 30 m goal is south),
  // every hold and event short of the goal, and tgboa's final pose within
  // 0.3 m of node's own. Here, its distance from the forgery.
  const double forged = bad["forged_north_m"].get<double>();
  EXPECT_LT(f.summary["control"]["final_position_m"][0].get<double>(), forged - 50);
}

// A key file for both ends (`tgboa keygen mavlink`, mode 0600).
std::string make_key(const std::string& dir) {
  const std::string path = dir + "/mavlink.key";
  const auto r = run_command(shell_quote(TGBOA_CLI_PATH) + " keygen mavlink " + shell_quote(path));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

void expect_signed_clean(const Flight& f) {
  // node-mavlink verified every frame tgboa sent (MavLinkPacketSignature.matches, fresh timestamps).
  const json& ns = f.peer["signing"];
  ASSERT_TRUE(ns.is_object()) << f.peer.dump(1).substr(0, 2000);
  EXPECT_EQ(ns["enabled"], true);
  EXPECT_GT(ns["ok"].get<int>(), 100);
  EXPECT_EQ(ns["unsigned"], 0);
  EXPECT_EQ(ns["bad_signature"], 0);
  EXPECT_EQ(ns["replayed"], 0);
  EXPECT_EQ(ns["stale"], 0);
  const json& g = f.summary["vehicle_link"]["signing"];
  EXPECT_EQ(g["enabled"], true);
  EXPECT_EQ(g["link_id"], 0);
  EXPECT_GT(g["accepted"].get<int>(), 100);
  EXPECT_EQ(g["stale_new_stream"], 0);
  EXPECT_EQ(g["streams_full"], 0);
}

TEST_F(LiveMavlink, SignedLinkFlownAndVerifiedByNodeMavlink) {
  const std::string key = make_key(dir_);
  const Flight f = fly(dir_, "--key " + shell_quote(key), "--mavlink-key " + shell_quote(key));
  expect_flown(f);
  if (HasFatalFailure()) return;
  expect_signed_clean(f);
  const json& l = f.summary["vehicle_link"];
  const json& parser = l["parser"];
  EXPECT_EQ(parser["bad_signature"], 0);
  EXPECT_EQ(parser["replayed"], 0);
  EXPECT_EQ(parser["unsigned_dropped"], 0);
  EXPECT_EQ(parser["signed_dropped"], 0);
  EXPECT_EQ(parser["sequence_gaps"], 0);
  // Every frame the autopilot sent was signed and believed.
  EXPECT_EQ(l["signing"]["accepted"], parser["frames"]);
  EXPECT_NE(read_file(dir_ + "/live.out").find("signing: on (link id 0)"), std::string::npos);
}

TEST_F(LiveMavlink, SignedLinkAttackIsCountedAndNeverBelieved) {
  const std::string key = make_key(dir_);
  // Unsigned HEARTBEATs let through (presence only): the harder case, since
  // they then reach the vehicle and must not change its believed mode.
  {
    std::ofstream profile(dir_ + "/profile.yaml");
    profile << "mavlink:\n  accept_unsigned_heartbeat: true\n";
  }
  const Flight f = fly(dir_,
                       "--key " + shell_quote(key) +
                           " --bad-input all --bad-rate 40 --bad-seed 3 --bad-start 0.3 --bad-stop 4",
                       "--mavlink-key " + shell_quote(key) + " --config " + shell_quote(dir_ + "/profile.yaml"));
  expect_flown(f);
  if (HasFatalFailure()) return;
  expect_signed_clean(f);
  const json& bad = f.peer["bad_input"];
  ASSERT_TRUE(bad.is_object()) << f.peer.dump(1).substr(0, 2000);
  const json& kinds = bad["kinds"];
  auto frames = [&](const char* kind) { return kinds[kind]["frames"].get<std::uint64_t>(); };
  for (const char* kind : {"unsigned", "unsigned_heartbeat", "other_key", "replay"}) {
    EXPECT_GT(kinds[kind]["sent"].get<int>(), 5) << kind;
  }
  const json& l = f.summary["vehicle_link"];
  const json& parser = l["parser"];
  const json& g = l["signing"];
  std::cout << "attack sent: " << kinds.dump() << "\nparser " << parser.dump() << "\nsigning " << g.dump()
            << "\nreceived " << l["received"].dump() << "\nlink " << l["state"] << " in " << l["autopilot_mode"]
            << ", tgboa's final position (FLU) " << f.summary["control"]["final_position_m"] << "\n";
  EXPECT_EQ(parser["unsigned_dropped"].get<std::uint64_t>(), frames("unsigned"));
  EXPECT_EQ(g["unsigned_rejected"].get<std::uint64_t>(), frames("unsigned"));
  EXPECT_EQ(g["unsigned_accepted"].get<std::uint64_t>(), frames("unsigned_heartbeat"));
  EXPECT_EQ(g["unsigned_heartbeats_not_believed"].get<std::uint64_t>(), frames("unsigned_heartbeat"));
  EXPECT_EQ(parser["bad_signature"].get<std::uint64_t>(), frames("other_key"));
  EXPECT_EQ(parser["replayed"].get<std::uint64_t>(), frames("replay"));
  EXPECT_EQ(g["replayed"].get<std::uint64_t>(), frames("replay"));
  EXPECT_EQ(parser["garbage_bytes"], 0);
  EXPECT_EQ(parser["bad_crc"], 0);
  EXPECT_EQ(parser["sequence_gaps"], 0) << "the attack's frames are not the autopilot's sequence";
  // Signed HEARTBEATs only: the POSCTL ones (unsigned, or the replayed first one) changed nothing.
  // (node goes on sending after tgboa stops, so tgboa heard at most what it sent.)
  EXPECT_LE(l["received"]["heartbeats"].get<std::uint64_t>(), f.peer["sent"]["0"].get<std::uint64_t>());
  EXPECT_GT(l["received"]["heartbeats"].get<int>(), 0);
  EXPECT_EQ(l["autopilot_mode"], "OFFBOARD");
  int engaged = 0, disengaged = 0;
  for (const json& e : f.event_lines) {
    if (e["event"] == "engaged") ++engaged;
    if (e["event"] == "disengaged") ++disengaged;
  }
  EXPECT_EQ(engaged, 1);
  EXPECT_EQ(disengaged, 0) << "a forged POSCTL heartbeat was believed";
  EXPECT_LT(l["failsafe"]["max_state_gap_s"].get<double>(), 0.2);
  EXPECT_LT(f.summary["control"]["final_position_m"][0].get<double>(), bad["forged_north_m"].get<double>() - 50);
}

TEST_F(LiveMavlink, AKeyFileOthersCanReadIsOneLineAndExit2) {
  const std::string key = make_key(dir_);
  ASSERT_EQ(::chmod(key.c_str(), 0644), 0);
  const auto r = run_command(shell_quote(TGBOA_CLI_PATH) + " live --rtp " + std::to_string(free_udp_port()) +
                             " --mavlink udpout://127.0.0.1:" + std::to_string(free_udp_port()) +
                             " --mavlink-key " + shell_quote(key));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("mavlink.key_file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0644"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

}  // namespace
}  // namespace tgboa::autopilot
