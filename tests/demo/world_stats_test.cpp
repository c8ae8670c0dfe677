// demo::WorldStats and the demo's JSON: rates over max(1, worlds), medians of
// the successful flights only, merged latency in the run summary's histogram
// schema, the flights table.

#include "tgboa/demo/world_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace tgboa::demo {
namespace {

FlightOutcome reached(double t_s) {
  FlightOutcome o;
  o.reached = true;
  o.time_to_goal_s = t_s;
  o.flight_time_s = t_s;
  o.min_clearance_m = 0.7;
  return o;
}

FlightOutcome crashed() {
  FlightOutcome o;
  o.collided = true;
  o.flight_time_s = 3.0;
  return o;
}

core::LatencyHistogram latency(std::int64_t us, int n) {
  core::LatencyHistogram h;
  for (int i = 0; i < n; ++i) h.record_ns(us * 1000);
  return h;
}

TEST(Median, OfNoneIsNanOfEvenIsTheMiddlePair) {
  EXPECT_TRUE(std::isnan(median({})));
  EXPECT_DOUBLE_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
}

TEST(WorldStats, CountsRatesAndMedians) {
  WorldStats stats(7, "direct");
  const auto h1 = latency(100, 10);
  const auto h2 = latency(300, 30);
  WorldResult a;
  a.seed = 7;
  a.flight = reached(10.0);
  a.baseline = crashed();
  a.latency = &h1;
  stats.add(a);
  WorldResult b;
  b.seed = 8;
  b.flight = crashed();
  b.baseline = reached(8.0);
  b.latency = &h2;
  b.error = "boom";
  stats.add(b);
  WorldResult c;
  c.seed = 9;
  c.flight = reached(14.0);
  c.baseline = reached(6.0);
  stats.add(c);  // no latency: counts, merges nothing

  EXPECT_EQ(stats.worlds(), 3);
  EXPECT_DOUBLE_EQ(stats.success_rate(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(stats.collision_rate(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(stats.baseline_success_rate(), 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(stats.baseline_collision_rate(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(stats.median_time_to_goal_s(), 12.0);
  EXPECT_DOUBLE_EQ(stats.baseline_median_time_to_goal_s(), 7.0);
  EXPECT_EQ(stats.latency().count(), 40u);
  EXPECT_EQ(stats.last_seed(), 9u);

  const nlohmann::json j = stats.summary_json();
  EXPECT_EQ(j["worlds"], 3);
  EXPECT_EQ(j["seeds"][0], 7);
  EXPECT_EQ(j["seeds"][1], 9);
  EXPECT_EQ(j["transport"], "direct");
  EXPECT_DOUBLE_EQ(j["median_time_to_goal_s"].get<double>(), 12.0);
  const auto& flights = stats.flights_json();
  ASSERT_EQ(flights.size(), 3u);
  EXPECT_EQ(flights[1]["error"], "boom");
  EXPECT_FALSE(flights[0].contains("error"));
  EXPECT_EQ(flights[0]["latency_us"]["count"], 10);
  EXPECT_EQ(flights[2]["latency_us"]["count"], 0);
}

// One schema for latency everywhere (pipeline::histogram_json).
TEST(WorldStats, LatencyUsesTheRunSummarySchema) {
  WorldStats stats(1, "rtp");
  const auto h = latency(250, 5);
  WorldResult r;
  r.flight = reached(5.0);
  r.latency = &h;
  stats.add(r);
  const nlohmann::json lat = stats.summary_json()["latency_us"];
  for (const char* k : {"count", "mean", "p50", "p90", "p99", "p999", "max"}) EXPECT_TRUE(lat.contains(k)) << k;
  EXPECT_FALSE(lat.contains("frames"));
  EXPECT_FALSE(lat.contains("p99_9"));
  EXPECT_EQ(lat["count"], 5);
}

TEST(WorldStats, EmptyHasZeroRatesAndNullMedians) {
  const WorldStats stats(4, "direct");
  EXPECT_DOUBLE_EQ(stats.success_rate(), 0.0);
  const nlohmann::json j = stats.summary_json();
  EXPECT_TRUE(j["median_time_to_goal_s"].is_null());
  EXPECT_EQ(j["seeds"][1], 4);
  EXPECT_NE(stats.table_text().find("0 worlds (seeds 4..4), direct transport"), std::string::npos);
}

TEST(WorldResultJson, OneWorldSummary) {
  const auto h = latency(120, 3);
  WorldResult r;
  r.world = "w1";
  r.obstacles = 12;
  r.flight = reached(9.5);
  r.baseline = crashed();
  r.replans = 4;
  r.time_limit_s = 60.0;
  r.latency = &h;
  const nlohmann::json j = world_result_json(r, "direct");
  EXPECT_EQ(j["world"], "w1");
  EXPECT_EQ(j["obstacles"], 12);
  EXPECT_EQ(j["worlds"], 1);
  EXPECT_DOUBLE_EQ(j["success_rate"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["baseline_success_rate"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["median_time_to_goal_s"].get<double>(), 9.5);
  EXPECT_EQ(j["latency_us"]["count"], 3);
  EXPECT_TRUE(j["flight"]["success"].get<bool>());
  EXPECT_EQ(j["baseline"]["end"], crashed().end_reason());
  EXPECT_FALSE(j.contains("error"));
}

TEST(WorldResultText, SaysWhatHappenedAndHowFast) {
  const auto h = latency(500, 4);
  WorldResult r;
  r.world = "w9";
  r.obstacles = 3;
  r.goal_distance_m = 60.0;
  r.flight = reached(12.34);
  r.baseline = crashed();
  r.replans = 7;
  r.escapes = 1;
  r.latency = &h;
  const std::string t = world_result_text(r);
  EXPECT_NE(t.find("world w9: 3 obstacles, goal 60.0 m ahead\n"), std::string::npos) << t;
  EXPECT_NE(t.find("flight: SUCCESS (goal), 0 collisions, min clearance 0.70 m, time to goal 12.3 s"),
            std::string::npos)
      << t;
  EXPECT_NE(t.find("7 replans, 1 escape climbs"), std::string::npos) << t;
  EXPECT_NE(t.find("over 4 frames"), std::string::npos) << t;
  EXPECT_NE(t.find("baseline (straight at the goal, no avoidance): failed (collision)"), std::string::npos) << t;
}

TEST(WorldStats, CountsTheFailureCausesOfTheFlights) {
  WorldStats stats(1, "direct");
  WorldResult seen;
  seen.flight = crashed();
  seen.flight.collided_obstacle = 4;
  seen.flight.collided_sight = ObstacleSight::kBlocked;
  stats.add(seen);
  WorldResult unseen = seen;
  unseen.flight.collided_sight = ObstacleSight::kNeverInView;
  stats.add(unseen);
  stats.add(unseen);
  WorldResult holding;
  holding.flight.timed_out = true;
  holding.flight.held_at_end = true;
  stats.add(holding);
  WorldResult broken;
  broken.flight = reached(3.0);
  broken.flight.reached = false;
  broken.error = "plan: boom";
  stats.add(broken);
  WorldResult fine;
  fine.flight = reached(9.0);
  stats.add(fine);

  const nlohmann::json causes = stats.summary_json()["causes"];
  EXPECT_EQ(causes["collision_seen"], 1);
  EXPECT_EQ(causes["collision_unseen"], 2);
  EXPECT_EQ(causes["timeout_holding"], 1);
  EXPECT_EQ(causes["timeout_moving"], 0);
  EXPECT_EQ(causes["error"], 1);
  EXPECT_EQ(causes.size(), std::size(kFailureCauses));
  const auto& flights = stats.flights_json();
  EXPECT_EQ(flights[0]["cause"], "collision_seen");
  EXPECT_EQ(flights[0]["collided_sight"], "blocked");
  EXPECT_EQ(flights[0]["flight"]["collided_obstacle"], 4);
  EXPECT_EQ(flights[1]["collided_sight"], "never_in_view");
  EXPECT_EQ(flights[3]["cause"], "timeout_holding");
  EXPECT_TRUE(flights[3]["held_at_end"].get<bool>());
  EXPECT_FALSE(flights[3].contains("collided_sight"));
  EXPECT_EQ(flights[4]["cause"], "error");
  EXPECT_TRUE(flights[5]["cause"].is_null());
  EXPECT_TRUE(flights[5]["flight"]["collided_obstacle"].is_null());
  const std::string t = stats.table_text();
  EXPECT_NE(t.find("failure causes: collision_seen 1, collision_unseen 2, timeout_holding 1, error 1\n"),
            std::string::npos)
      << t;
  EXPECT_NE(WorldStats(1, "direct").table_text().find("failure causes: none\n"), std::string::npos);
}

TEST(WorldResultText, NamesTheFailureCauseAndTheObstacleHit) {
  WorldResult r;
  r.world = "w";
  r.flight = crashed();
  r.flight.collided_obstacle = 2;
  r.flight.collided_sight = ObstacleSight::kNotBlocked;
  r.baseline = crashed();
  const std::string t = world_result_text(r);
  EXPECT_NE(t.find("failure cause: collision_unseen (obstacle 2: not_blocked)\n"), std::string::npos) << t;
  const nlohmann::json j = world_result_json(r, "direct");
  EXPECT_EQ(j["cause"], "collision_unseen");
  EXPECT_EQ(j["collided_sight"], "not_blocked");
  r.flight = reached(4.0);
  EXPECT_EQ(world_result_text(r).find("failure cause"), std::string::npos);
  EXPECT_TRUE(world_result_json(r, "direct")["cause"].is_null());
}

TEST(OutcomeJson, NonFiniteFiguresAreNull) {
  const nlohmann::json j = outcome_json(crashed());
  EXPECT_TRUE(j["time_to_goal_s"].is_null());
  EXPECT_TRUE(j["min_clearance_m"].is_null());  // infinity: no obstacle came near
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_TRUE(j["collided"].get<bool>());
}

}  // namespace
}  // namespace tgboa::demo
