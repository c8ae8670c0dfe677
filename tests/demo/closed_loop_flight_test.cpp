// Closed-loop flights through worlds, through the real pipeline: the wall
// that blocks the straight path (direct and over RTP on 127.0.0.1), an empty
// world, determinism, the no-avoidance baseline, and the decided regions
// scored against the camera's truth.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ingest/ingest_test_support.hpp"
#include "support/run_process.hpp"
#include "tgboa/app/profile.hpp"
#include "tgboa/demo/demo_runner.hpp"
#include "tgboa/demo/flight_judge.hpp"
#include "tgboa/world/world_file.hpp"
#include "tgboa/sources/video_frame_source.hpp"

namespace tgboa::demo {
namespace {

FlightSettings settings_for(const std::string& dir = {}) {
  const app::Profile p = app::demo_profile();
  FlightSettings s;
  s.pipeline = app::pipeline_config(p, true);
  s.pipeline.telemetry.progress = false;
  s.pipeline.pipeline.realtime_priority = 0;
  s.pipeline.pipeline.lock_memory = false;
  if (!dir.empty()) s.pipeline.telemetry.control_csv_path = dir + "/control.csv";
  s.render = p.render;
  s.demo = p.demo;
  return s;
}

world::World wall_world() {
  return world::load_world(std::string(TGBOA_SOURCE_DIR) + "/pipelines/worlds/wall.yaml");
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ClosedLoopFlight, GoesRoundOrOverAWallThatBlocksTheStraightPath) {
  const world::World w = wall_world();
  const FlightSettings s = settings_for();
  const WorldFlight f = fly_world(w, s);
  EXPECT_TRUE(f.error.empty()) << f.error;
  EXPECT_TRUE(f.outcome.success()) << f.outcome.end_reason();
  EXPECT_FALSE(f.outcome.collided);
  EXPECT_GT(f.outcome.min_clearance_m, 0.0);
  EXPECT_GE(f.run.control.replans, 2u);  // it had to change course
  EXPECT_EQ(f.run.frames_in, f.run.frames_planned);  // lock-step: every frame decided
  const FlightOutcome baseline = fly_baseline(w, s);
  EXPECT_TRUE(baseline.collided);  // straight at the goal goes through the wall
  // Flat frames are segmented perfectly: every decided region is the truth's.
  ASSERT_TRUE(f.regions.has_value());
  EXPECT_EQ(f.regions->frames, f.run.frames_planned);
  EXPECT_EQ(f.regions->unscored_frames, 0u);
  EXPECT_GT(f.regions->true_blocked, 100u);  // the wall was seen
  EXPECT_EQ(f.regions->missed, 0u);
  EXPECT_EQ(f.regions->false_blocked, 0u);
}

TEST(ClosedLoopFlight, NaturalFramesAreScoredAgainstTheirTruth) {
  // The demo profile (one global Otsu split) on a natural picture of the
  // wall: the sky and the ground are classes of their own, so the score shows
  // regions decided against the truth, where the flat picture of the same
  // flight has none.
  const world::World w = wall_world();
  FlightSettings s = settings_for();
  s.render.style = world::RenderStyle::kNatural;
  s.demo.time_limit_s = 1.5;  // over a hundred frames are enough to score
  const WorldFlight f = fly_world(w, s);
  EXPECT_TRUE(f.error.empty()) << f.error;
  ASSERT_TRUE(f.regions.has_value());
  EXPECT_EQ(f.regions->frames, f.run.frames_planned);
  EXPECT_GT(f.regions->frames, 100u);
  EXPECT_GT(f.regions->false_blocked + f.regions->missed, 0u);
}

TEST(ClosedLoopFlight, AnEmptyWorldIsFlownStraightWithoutReplanning) {
  world::World w;
  w.name = "empty";
  w.start_m = {0, 0, 1.5};
  w.goal_m = {20, 0, 1.5};
  const WorldFlight f = fly_world(w, settings_for());
  EXPECT_TRUE(f.outcome.success()) << f.outcome.end_reason();
  // One trajectory towards R1 from the start, then the same region renewed as
  // each vector is flown; never another region.
  EXPECT_EQ(f.run.control.final_region, 1);
  EXPECT_LT(f.outcome.path_length_m, 19.0 + 0.2);  // reached 1 m short of the goal, nearly straight
  EXPECT_LT(std::abs(f.outcome.final_position_m.y()), 0.05);
}

TEST(ClosedLoopFlight, TheSameWorldFliesTheSameFlightTwice) {
  const world::World w = wall_world();
  const std::string a = tgboa::testing::make_temp_dir("demo_a");
  const std::string b = tgboa::testing::make_temp_dir("demo_b");
  const WorldFlight fa = fly_world(w, settings_for(a));
  const WorldFlight fb = fly_world(w, settings_for(b));
  EXPECT_EQ(fa.outcome.samples, fb.outcome.samples);
  EXPECT_EQ(fa.outcome.path_length_m, fb.outcome.path_length_m);
  EXPECT_EQ(fa.outcome.min_clearance_m, fb.outcome.min_clearance_m);
  const std::string csv = slurp(a + "/control.csv");
  EXPECT_GT(csv.size(), 1000u);
  EXPECT_EQ(csv, slurp(b + "/control.csv"));
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(ClosedLoopFlight, GoesRoundAWallOverRtpOnLoopback) {
  // wall.yaml's wall, nearer: the RTP flight runs in real time (about 14 s).
  world::World w;
  w.name = "rtp-wall";
  w.start_m = {0, 0, 1.5};
  w.goal_m = {26, 0, 1.5};
  w.obstacles.push_back(world::Obstacle::box({16.0, 0.0, 1.5}, {0.4, 6.0, 3.0}));
  FlightSettings s = settings_for();
  s.demo.time_limit_s = 30.0;
  s.transport = Transport::kRtp;
  const int port = ingest::testing::free_udp_port();
  s.sender.port = port;
  ingest::IngestParams in;
  in.bind_address = "127.0.0.1";
  s.make_rtp_source = [in, port] {
    return std::make_unique<sources::VideoFrameSource>(ingest::VideoSource::open_rtp(port, in), true, 1);
  };
  const WorldFlight f = fly_world(w, s);
  EXPECT_TRUE(f.error.empty()) << f.error;
  EXPECT_GT(f.run.frames_planned, 0u);
  EXPECT_FALSE(f.run.lock_step);
  EXPECT_FALSE(f.regions.has_value()) << "frames are matched to their truth in lock-step only";
  // Under TSan the instrumented encoder manages a few frames a second: too
  // few to see the wall in time, so only the clean run is checked there.
  if (!ingest::testing::kUnderTsan) {
    EXPECT_TRUE(f.outcome.success()) << f.outcome.end_reason();
    EXPECT_FALSE(f.outcome.collided);
  }
}

// The failure causes of real flights, each made to happen: a pole the
// camera cannot tell from the background, a vehicle too wide for the gaps
// the pipeline leaves, and a wall too wide and tall to pass in time.
world::World one_obstacle_world(const char* name, const world::Obstacle& o) {
  world::World w;
  w.name = name;
  w.start_m = {0, 0, 1.5};
  w.goal_m = {12, 0, 1.5};
  w.obstacles.push_back(world::Obstacle::box({8.0, 9.0, 1.0}, {0.5, 0.5, 2.0}));  // 0: off to the side, never hit
  w.obstacles.push_back(o);
  return w;
}

TEST(DemoFailureCause, ACollisionWithAnObstacleThePipelineNeverBlockedIsUnseen) {
  const world::World w = one_obstacle_world("pole", world::Obstacle::pole(6.0, 0.0, 0.3, 4.0));
  FlightSettings s = settings_for();
  s.render.object_level = s.render.background_level + 5;  // below the contrast floor: an empty view
  const WorldFlight f = fly_world(w, s);
  ASSERT_TRUE(f.error.empty()) << f.error;
  EXPECT_TRUE(f.outcome.collided);
  EXPECT_EQ(f.outcome.collided_obstacle, 1);
  EXPECT_EQ(f.outcome.collided_sight, ObstacleSight::kNotBlocked);  // in view all along, never blocked
  EXPECT_EQ(failure_cause(f.outcome, false), FailureCause::kCollisionUnseen);
  EXPECT_EQ(f.regions->true_blocked, 0u);
  EXPECT_GT(f.regions->missed, 0u);
}

TEST(DemoFailureCause, ACollisionWithAnObstacleThePipelineBlockedIsSeen) {
  const world::World w = one_obstacle_world("pole", world::Obstacle::pole(6.0, 0.0, 0.3, 4.0));
  FlightSettings s = settings_for();
  s.demo.drone_radius_m = 1.2;  // the pipeline's margin is for a 0.25 m vehicle
  const WorldFlight f = fly_world(w, s);
  ASSERT_TRUE(f.error.empty()) << f.error;
  EXPECT_TRUE(f.outcome.collided);
  EXPECT_EQ(f.outcome.collided_obstacle, 1);
  EXPECT_EQ(f.outcome.collided_sight, ObstacleSight::kBlocked);
  EXPECT_EQ(failure_cause(f.outcome, false), FailureCause::kCollisionSeen);
}

TEST(DemoFailureCause, TheTimeLimitInFrontOfAWallItCannotPassIsATimeoutWhileHolding) {
  const world::World w = one_obstacle_world("big-wall", world::Obstacle::box({6.0, 0.0, 5.0}, {0.4, 40.0, 10.0}));
  FlightSettings s = settings_for();
  s.demo.time_limit_s = 6.0;  // two escape climbs
  const WorldFlight f = fly_world(w, s);
  ASSERT_TRUE(f.error.empty()) << f.error;
  EXPECT_TRUE(f.outcome.timed_out);
  EXPECT_FALSE(f.outcome.collided);
  EXPECT_GE(f.run.control.escapes, 1u);
  EXPECT_TRUE(f.outcome.held_at_end) << f.run.control.final_mode;
  EXPECT_EQ(failure_cause(f.outcome, false), FailureCause::kTimeoutHolding);
  // A free way with too little time for it: moving.
  world::World open = w;
  open.obstacles.pop_back();
  s.demo.time_limit_s = 1.5;
  const WorldFlight early = fly_world(open, s);
  EXPECT_TRUE(early.outcome.timed_out);
  EXPECT_FALSE(early.outcome.held_at_end) << early.run.control.final_mode;
  EXPECT_EQ(failure_cause(early.outcome, false), FailureCause::kTimeoutMoving);
}

TEST(DemoCli, AWorldFileWithAnUnknownKeyOrANegativeSizeIsAOneLineErrorExitTwo) {
  const std::string dir = tgboa::testing::make_temp_dir("demo_cli");
  const std::string cli = TGBOA_CLI_PATH;
  struct Case {
    const char* yaml;
    const char* fragment;
  };
  for (const Case& c : {Case{"name: x\nstart: [0, 0, 1]\ngoal: [9, 0, 1]\ncolour: red\n", "colour"},
                        Case{"start: [0, 0, 1]\ngoal: [9, 0, 1]\nobstacles:\n  - box: {center: [5, 0, 1], size: [1, -2, 1]}\n",
                             "obstacles[0].box.size"}}) {
    const std::string file = dir + "/bad.yaml";
    std::ofstream(file) << c.yaml;
    const auto r = tgboa::testing::run_command(cli + " demo --quiet --world " + file);
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  std::filesystem::remove_all(dir);
}

TEST(DemoCli, JsonSummaryOfSeededWorldsHasTheRatesAndLatency) {
  const auto r = tgboa::testing::run_command(std::string(TGBOA_CLI_PATH) + " demo --worlds 2 --seed 3 --json --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["worlds"].get<int>(), 2);
  for (const char* key : {"success_rate", "collision_rate", "baseline_success_rate", "median_time_to_goal_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_GT(j["latency_us"]["p99"].get<double>(), 0.0);
  EXPECT_EQ(j["seeds"][0].get<int>(), 3);
  for (const char* key : {"frames", "true_blocked", "false_blocked", "missed", "precision", "recall"}) {
    EXPECT_TRUE(j["regions"].contains(key)) << key;
  }
  EXPECT_GT(j["regions"]["frames"].get<int>(), 0);
  for (const char* key : {"collision_seen", "collision_unseen", "timeout_holding", "timeout_moving", "error"}) {
    EXPECT_TRUE(j["causes"].contains(key)) << key;
  }
}

}  // namespace
}  // namespace tgboa::demo
