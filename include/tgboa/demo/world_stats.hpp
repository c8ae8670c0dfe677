#pragma once
// The statistics of `tgboa demo`: one world's summary, and the success and
// collision rates, median time to goal and merged latency over many
// generated worlds, next to the no-avoidance baseline. JSON for --json,
// summary.json and worlds.json (docs/demo.md); the text table of --worlds.
// Latency histograms use the run summary's schema (pipeline::histogram_json:
// count, mean, p50, p90, p99, p999, max; microseconds).
//
// Plain values, single-threaded; built on the main thread after the flights.

#include <array>
#include <cstdint>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tgboa/core/latency_histogram.hpp"
#include "tgboa/demo/flight_judge.hpp"
#include "tgboa/demo/region_truth.hpp"

namespace tgboa::demo {

// One world's flight and its baseline, as the statistics see them.
struct WorldResult {
  std::string world;                  // its name
  std::uint32_t seed = 0;             // generated worlds
  std::size_t obstacles = 0;
  double goal_distance_m = 0.0;       // start to goal, straight
  FlightOutcome flight;
  FlightOutcome baseline;             // straight at the goal, no avoidance
  std::uint64_t replans = 0;
  std::uint64_t escapes = 0;
  double time_limit_s = 0.0;
  const core::LatencyHistogram* latency = nullptr;  // arrival -> plan; borrowed for the call only
  std::optional<RegionScore> regions;  // blocked regions against the truth (direct transport)
  std::string error;                  // the flight's error, if any
};

// {"frames", "unscored_frames", "true_blocked", "false_blocked", "missed",
//  "true_free", "precision", "recall"} (null where undefined).
[[nodiscard]] nlohmann::json region_score_json(const RegionScore& s);

// {"success", "reached", "collided", "timed_out", "diverged", "end",
//  "time_to_goal_s" (null if never), "flight_time_s", "min_clearance_m"
//  (null if no obstacle), "path_length_m", "final_distance_m", "final_position_m",
//  "collided_obstacle" (world index, null without a collision)}.
[[nodiscard]] nlohmann::json outcome_json(const FlightOutcome& o);

// The flight's failure cause (failure_cause()) and what it rests on:
// {"cause" (null for a success), "held_at_end", "collided_sight"
// (to_string(ObstacleSight), with a collision only)}, merged into a flight's row.
[[nodiscard]] nlohmann::json cause_json(const WorldResult& r);
[[nodiscard]] FailureCause failure_cause(const WorldResult& r) noexcept;

// {"collision_seen": n, ..., "error": n}: every cause, in kFailureCauses order.
[[nodiscard]] nlohmann::json cause_counts_json(const std::array<int, std::size(kFailureCauses)>& counts);
// "collision_unseen 2, timeout_moving 1" (the non-zero ones), "none" when all are zero.
[[nodiscard]] std::string cause_counts_text(const std::array<int, std::size(kFailureCauses)>& counts);
// Index of a cause in kFailureCauses (kNone: -1).
[[nodiscard]] int cause_index(FailureCause cause) noexcept;

// One world's summary (`tgboa demo --json`, summary.json without "pipeline").
[[nodiscard]] nlohmann::json world_result_json(const WorldResult& r, const std::string& transport);

// One world's summary as the command prints it: the world, the flight
// (success, collisions, clearance, time to goal, path, replans, escape
// climbs), the latency percentiles and the baseline's result.
[[nodiscard]] std::string world_result_text(const WorldResult& r);

// The median; NaN for none.
[[nodiscard]] double median(std::vector<double> v);

class WorldStats {
 public:
  WorldStats(std::uint32_t first_seed, std::string transport) : first_seed_(first_seed), transport_(std::move(transport)) {}

  void add(const WorldResult& r);

  [[nodiscard]] int worlds() const noexcept { return worlds_; }
  [[nodiscard]] int successes() const noexcept { return successes_; }
  [[nodiscard]] int collisions() const noexcept { return collisions_; }
  [[nodiscard]] int baseline_successes() const noexcept { return baseline_successes_; }
  [[nodiscard]] int baseline_collisions() const noexcept { return baseline_collisions_; }
  // Failed flights per cause, in kFailureCauses order.
  [[nodiscard]] const std::array<int, std::size(kFailureCauses)>& causes() const noexcept { return causes_; }
  // Over max(1, worlds()).
  [[nodiscard]] double success_rate() const noexcept;
  [[nodiscard]] double collision_rate() const noexcept;
  [[nodiscard]] double baseline_success_rate() const noexcept;
  [[nodiscard]] double baseline_collision_rate() const noexcept;
  // Of the successful flights; NaN when none succeeded.
  [[nodiscard]] double median_time_to_goal_s() const { return median(times_s_); }
  [[nodiscard]] double baseline_median_time_to_goal_s() const { return median(baseline_times_s_); }
  [[nodiscard]] const core::LatencyHistogram& latency() const noexcept { return latency_; }
  // Summed over the worlds that were scored (direct transport); nullopt if none.
  [[nodiscard]] const std::optional<RegionScore>& regions() const noexcept { return regions_; }
  // Seed of the last world added (the first before any).
  [[nodiscard]] std::uint32_t last_seed() const noexcept;

  // {"worlds", "seeds": [first, last], "transport", the four rates, the two
  // medians, "causes" (cause_counts_json), "latency_us", "regions"
  // (region_score_json, when scored)} (--json, worlds.json).
  [[nodiscard]] nlohmann::json summary_json() const;
  // One row per world added: {"seed", "obstacles", "flight", "cause",
  // "held_at_end", "collided_sight"?, "replans", "escapes", "latency_us",
  // "regions"?, "baseline", "error"?} (worlds.json "flights").
  [[nodiscard]] const nlohmann::json& flights_json() const noexcept { return flights_; }
  // The table the command prints.
  [[nodiscard]] std::string table_text() const;

 private:
  std::uint32_t first_seed_;
  std::string transport_;
  int worlds_ = 0;
  int successes_ = 0;
  int collisions_ = 0;
  int baseline_successes_ = 0;
  int baseline_collisions_ = 0;
  std::array<int, std::size(kFailureCauses)> causes_{};
  std::vector<double> times_s_;
  std::vector<double> baseline_times_s_;
  core::LatencyHistogram latency_;
  std::optional<RegionScore> regions_;
  nlohmann::json flights_ = nlohmann::json::array();
};

}  // namespace tgboa::demo
