#include "tgboa/demo/world_stats.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "json_values.hpp"
#include "tgboa/pipeline/run_summary.hpp"

namespace tgboa::demo {

namespace {

using nlohmann::json;

using detail::nullable_json;
using detail::vec_json;
json latency_or_empty(const core::LatencyHistogram* h) {
  return pipeline::histogram_json(h != nullptr ? *h : core::LatencyHistogram{});
}

}  // namespace

json outcome_json(const FlightOutcome& o) {
  return {{"success", o.success()},
          {"reached", o.reached},
          {"collided", o.collided},
          {"timed_out", o.timed_out},
          {"diverged", o.diverged},
          {"end", o.end_reason()},
          {"time_to_goal_s", nullable_json(o.time_to_goal_s)},
          {"flight_time_s", o.flight_time_s},
          {"min_clearance_m", nullable_json(o.min_clearance_m)},
          {"path_length_m", o.path_length_m},
          {"final_distance_m", o.final_distance_m},
          {"final_position_m", vec_json(o.final_position_m)},
          {"collided_obstacle", o.collided_obstacle >= 0 ? json(o.collided_obstacle) : json(nullptr)}};
}

FailureCause failure_cause(const WorldResult& r) noexcept { return failure_cause(r.flight, !r.error.empty()); }

json cause_json(const WorldResult& r) {
  const FailureCause c = failure_cause(r);
  json j = {{"cause", c == FailureCause::kNone ? json(nullptr) : json(to_string(c))},
            {"held_at_end", r.flight.held_at_end}};
  if (r.flight.collided) j["collided_sight"] = to_string(r.flight.collided_sight);
  return j;
}

int cause_index(FailureCause cause) noexcept {
  for (std::size_t i = 0; i < std::size(kFailureCauses); ++i) {
    if (kFailureCauses[i] == cause) return static_cast<int>(i);
  }
  return -1;
}

json cause_counts_json(const std::array<int, std::size(kFailureCauses)>& counts) {
  json j = json::object();
  for (std::size_t i = 0; i < counts.size(); ++i) j[to_string(kFailureCauses[i])] = counts[i];
  return j;
}

std::string cause_counts_text(const std::array<int, std::size(kFailureCauses)>& counts) {
  std::string s;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] == 0) continue;
    if (!s.empty()) s += ", ";
    s += fmt::format("{} {}", to_string(kFailureCauses[i]), counts[i]);
  }
  return s.empty() ? "none" : s;
}

json region_score_json(const RegionScore& s) {
  return {{"frames", s.frames},
          {"unscored_frames", s.unscored_frames},
          {"true_blocked", s.true_blocked},
          {"false_blocked", s.false_blocked},
          {"missed", s.missed},
          {"true_free", s.true_free},
          {"precision", nullable_json(s.precision())},
          {"recall", nullable_json(s.recall())}};
}

json world_result_json(const WorldResult& r, const std::string& transport) {
  json j = {{"world", r.world},
            {"transport", transport},
            {"obstacles", r.obstacles},
            {"flight", outcome_json(r.flight)},
            {"replans", r.replans},
            {"escapes", r.escapes},
            {"latency_us", latency_or_empty(r.latency)},
            {"baseline", outcome_json(r.baseline)},
            {"time_limit_s", r.time_limit_s},
            {"worlds", 1},
            {"success_rate", r.flight.success() ? 1.0 : 0.0},
            {"collision_rate", r.flight.collided ? 1.0 : 0.0},
            {"baseline_success_rate", r.baseline.success() ? 1.0 : 0.0},
            {"median_time_to_goal_s", nullable_json(r.flight.time_to_goal_s)}};
  j.update(cause_json(r));
  if (r.regions) j["regions"] = region_score_json(*r.regions);
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

std::string world_result_text(const WorldResult& r) {
  const FlightOutcome& o = r.flight;
  const core::LatencyHistogram total = r.latency != nullptr ? *r.latency : core::LatencyHistogram{};
  std::string s = fmt::format("world {}: {} obstacles, goal {:.1f} m ahead\n", r.world, r.obstacles, r.goal_distance_m);
  s += fmt::format("flight: {} ({}), {} collision{}, min clearance {:.2f} m, ", o.success() ? "SUCCESS" : "FAILED",
                   o.end_reason(), o.collided ? 1 : 0, o.collided ? "" : "s", o.min_clearance_m);
  s += std::isfinite(o.time_to_goal_s) ? fmt::format("time to goal {:.1f} s", o.time_to_goal_s)
                                       : fmt::format("flew {:.1f} s, {:.1f} m short", o.flight_time_s,
                                                     o.final_distance_m);
  s += fmt::format(", path {:.1f} m, {} replans, {} escape climbs\n", o.path_length_m, r.replans, r.escapes);
  const FailureCause cause = failure_cause(r);
  if (cause != FailureCause::kNone) {
    s += fmt::format("failure cause: {}", to_string(cause));
    if (o.collided && o.collided_obstacle >= 0) {
      s += fmt::format(" (obstacle {}: {})", o.collided_obstacle, to_string(o.collided_sight));
    }
    s += "\n";
  }
  s += fmt::format("latency (arrival -> plan): p50 {:.0f} us  p99 {:.0f} us  p99.9 {:.0f} us  max {:.0f} us over {} "
                   "frames (paper: 26-30 ms per frame)\n",
                   total.percentile_us(0.5), total.percentile_us(0.99), total.percentile_us(0.999), total.max_us(),
                   total.count());
  if (r.regions) {
    s += fmt::format("blocked regions vs the camera's truth: precision {:.3f}, recall {:.3f} over {} frames "
                     "({} missed, {} falsely blocked)\n",
                     r.regions->precision(), r.regions->recall(), r.regions->frames, r.regions->missed,
                     r.regions->false_blocked);
  }
  s += fmt::format("baseline (straight at the goal, no avoidance): {} ({})\n",
                   r.baseline.success() ? "success" : "failed", r.baseline.end_reason());
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void WorldStats::add(const WorldResult& r) {
  ++worlds_;
  successes_ += r.flight.success() ? 1 : 0;
  collisions_ += r.flight.collided ? 1 : 0;
  baseline_successes_ += r.baseline.success() ? 1 : 0;
  baseline_collisions_ += r.baseline.collided ? 1 : 0;
  if (r.flight.success()) times_s_.push_back(r.flight.time_to_goal_s);
  if (r.baseline.success()) baseline_times_s_.push_back(r.baseline.time_to_goal_s);
  const int cause = cause_index(failure_cause(r));
  if (cause >= 0) ++causes_[static_cast<std::size_t>(cause)];
  if (r.latency != nullptr) latency_.merge(*r.latency);
  if (r.regions) {
    if (!regions_) regions_.emplace();
    regions_->add(*r.regions);
  }
  flights_.push_back({{"seed", r.seed},
                      {"obstacles", r.obstacles},
                      {"flight", outcome_json(r.flight)},
                      {"replans", r.replans},
                      {"escapes", r.escapes},
                      {"latency_us", latency_or_empty(r.latency)},
                      {"baseline", outcome_json(r.baseline)}});
  flights_.back().update(cause_json(r));
  if (r.regions) flights_.back()["regions"] = region_score_json(*r.regions);
  if (!r.error.empty()) flights_.back()["error"] = r.error;
}

double WorldStats::success_rate() const noexcept { return successes_ / static_cast<double>(std::max(1, worlds_)); }
double WorldStats::collision_rate() const noexcept { return collisions_ / static_cast<double>(std::max(1, worlds_)); }
double WorldStats::baseline_success_rate() const noexcept {
  return baseline_successes_ / static_cast<double>(std::max(1, worlds_));
}
double WorldStats::baseline_collision_rate() const noexcept {
  return baseline_collisions_ / static_cast<double>(std::max(1, worlds_));
}

std::uint32_t WorldStats::last_seed() const noexcept {
  return first_seed_ + static_cast<std::uint32_t>(std::max(worlds_, 1) - 1);
}

json WorldStats::summary_json() const {
  json j = {{"worlds", worlds_},
          {"seeds", {first_seed_, last_seed()}},
          {"transport", transport_},
          {"success_rate", success_rate()},
          {"collision_rate", collision_rate()},
          {"baseline_success_rate", baseline_success_rate()},
          {"baseline_collision_rate", baseline_collision_rate()},
          {"median_time_to_goal_s", nullable_json(median_time_to_goal_s())},
          {"baseline_median_time_to_goal_s", nullable_json(baseline_median_time_to_goal_s())},
          {"causes", cause_counts_json(causes_)},
          {"latency_us", pipeline::histogram_json(latency_)}};
  if (regions_) j["regions"] = region_score_json(*regions_);
  return j;
}

std::string WorldStats::table_text() const {
  std::string s = fmt::format("{} worlds (seeds {}..{}), {} transport\n", worlds_, first_seed_, last_seed(), transport_);
  s += fmt::format("{:<28} {:>12} {:>12}\n", "", "tgboa", "baseline");
  s += fmt::format("{:<28} {:>11.1f}% {:>11.1f}%\n", "success rate", 100.0 * success_rate(),
                   100.0 * baseline_success_rate());
  s += fmt::format("{:<28} {:>11.1f}% {:>11.1f}%\n", "collision rate", 100.0 * collision_rate(),
                   100.0 * baseline_collision_rate());
  s += fmt::format("{:<28} {:>12.1f} {:>12.1f}\n", "median time to goal [s]", median_time_to_goal_s(),
                   baseline_median_time_to_goal_s());
  s += fmt::format("{:<28} {:>12.0f} {:>12}\n", "latency p99 [us]", latency_.percentile_us(0.99), "-");
  s += fmt::format("failure causes: {}\n", cause_counts_text(causes_));
  s += fmt::format("latency over {} frames: p50 {:.0f} us, p99.9 {:.0f} us, max {:.0f} us (paper: 26-30 ms)\n",
                   latency_.count(), latency_.percentile_us(0.5), latency_.percentile_us(0.999), latency_.max_us());
  if (regions_) {
    s += fmt::format("blocked regions vs the camera's truth over {} frames: precision {:.3f}, recall {:.3f}\n",
                     regions_->frames, regions_->precision(), regions_->recall());
  }
  return s;
}

}  // namespace tgboa::demo
