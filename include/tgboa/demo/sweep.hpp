#pragma once
// The sweep of `tgboa demo --sweep` (docs/demo.md, "Sweeps"): a grid of
// profile settings (1 to 3 keys, a list of values each; the cells are their
// cartesian product), every cell flown on the same seeded worlds, for one or
// more profiles. This module is the sweep's data, not its flying: the spec
// and the parsing of its arguments, the fixed enumeration of its flights
// and their partition into shards, one flight's record, the aggregates per
// cell, sweep.json, the shard files and their merge, and the text table.
//
// Everything after the flights is a function of their records (JSON values
// that hold nothing of the wall clock), and a record read back from a shard
// file is the record that was written (doubles round-trip through
// nlohmann::json), so merging the shards of a sweep gives a sweep.json
// byte-identical to the one a single process writes.
//
// Plain values; the main thread (outside the real-time path).

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tgboa/demo/world_stats.hpp"

namespace tgboa::demo {

// Bad sweep arguments or shard files: what() is the one line to print.
class SweepInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::size_t kMaxSweepAxes = 3;

// One key of the grid: a profile setting ("render.object_level") and the
// values it takes, as given (YAML scalars; the params layer reads them).
struct SweepAxis {
  std::string key;
  std::vector<std::string> values;
};

// "KEY=V1,V2,...": KEY is dotted words of letters, digits and '_'; values
// are non-empty, distinct, printable ASCII without blanks. Throws
// SweepInputError naming the argument.
[[nodiscard]] SweepAxis parse_sweep_axis(std::string_view arg);

// Shard I of N (0 <= I < N): the flights whose index % N == I.
struct Shard {
  int index = 0;
  int count = 1;
};
// "I/N". Throws SweepInputError.
[[nodiscard]] Shard parse_shard(std::string_view arg);

// A profile compared in the sweep: its name (a file stem, or "demo") and the
// settings in which it differs from the demo's built-in profile, flattened
// ({"vision.safety_margin_px": 8, ...}; changed_settings()).
struct SweepProfile {
  std::string name;
  nlohmann::json changed = nlohmann::json::object();
};

// Where a flight sits in the sweep.
struct FlightKey {
  std::size_t profile = 0;
  std::size_t cell = 0;
  std::size_t world = 0;  // 0 .. worlds_per_cell - 1
  std::uint32_t seed = 0;
};

struct SweepSpec {
  std::vector<SweepAxis> axes;
  std::vector<SweepProfile> profiles;
  std::uint32_t first_seed = 1;
  int worlds_per_cell = 1;

  // 1-3 axes with distinct keys, at least one profile, distinct names (also
  // printable ASCII without blanks or '/': they name files), at least one
  // world, seeds that fit 32 bits. Throws SweepInputError.
  void validate() const;
  [[nodiscard]] std::size_t cell_count() const noexcept;
  [[nodiscard]] std::size_t flight_count() const noexcept;
  // The values of a cell, one per axis. Cells are numbered row-major: the
  // first axis varies slowest.
  [[nodiscard]] std::vector<std::string> cell_values(std::size_t cell) const;
  // Flights are numbered profile-major, then cell, then seed: index =
  // (profile x cells + cell) x worlds_per_cell + world.
  [[nodiscard]] FlightKey flight(std::size_t index) const noexcept;
};

// The settings of `settings` (a params_to_json tree) that differ from
// `reference`'s, flattened to dotted keys.
[[nodiscard]] nlohmann::json changed_settings(const nlohmann::json& settings, const nlohmann::json& reference);

// {"axes": [{"key", "values"}], "profiles": [{"name", "changed"}],
//  "first_seed", "worlds_per_cell", "seeds": [first, last], "cells", "flights",
//  "transport": "direct"}.
[[nodiscard]] nlohmann::json spec_json(const SweepSpec& spec);
// The inverse; throws SweepInputError unless spec_json of the result is j.
[[nodiscard]] SweepSpec spec_from_json(const nlohmann::json& j);

// The flight indices of a shard, ascending.
[[nodiscard]] std::vector<std::size_t> shard_flights(std::size_t flight_count, Shard shard);

// One flight's record: {"index", "profile", "cell_index", "cell": [values],
// "seed", "world", "obstacles", "time_limit_s", "flight" (outcome_json),
// "cause", "held_at_end", "collided_sight"?, "replans", "escapes",
// "regions"? (region_score_json), "baseline" (outcome_json), "error"?}.
// No latency: nothing of the wall clock.
[[nodiscard]] nlohmann::json flight_record_json(const SweepSpec& spec, std::size_t index, const WorldResult& r);

// sweep.json: {"format": "tgboa-demo-sweep", "version", "spec", "results":
// [{"profile", "changed", "cells": [{"cell_index", "values", "worlds",
// "successes", "success_rate", "collisions", "timeouts", "causes",
// "regions", "baseline_successes", "baseline_success_rate",
// "median_time_to_goal_s"}]}], "flights": [records in index order]}.
// Throws SweepInputError unless `flights` are exactly the spec's, each once.
[[nodiscard]] nlohmann::json sweep_json(const SweepSpec& spec, std::vector<nlohmann::json> flights);

// A shard file: {"format": "tgboa-demo-sweep-shard", "version", "spec",
// "shard": {"index", "count"}, "flights": [its records in index order]}.
[[nodiscard]] nlohmann::json shard_json(const SweepSpec& spec, Shard shard, std::vector<nlohmann::json> flights);
// "sweep-shard-I-of-N.json".
[[nodiscard]] std::string shard_file_name(Shard shard);

struct ShardFile {
  std::string path;  // for messages
  nlohmann::json doc;
};
// Reads and parses one shard file; throws SweepInputError (path in the message).
[[nodiscard]] ShardFile read_shard_file(const std::string& path);
// sweep.json of a complete set of shards: the same spec and shard count in
// every file, each shard once, each with exactly its flights. Throws
// SweepInputError naming what is wrong (a missing or duplicate shard, a
// different spec, a file that is not a shard).
[[nodiscard]] nlohmann::json merge_shards(const std::vector<ShardFile>& shards);

// The table the command prints: per profile, one row per cell.
[[nodiscard]] std::string sweep_table_text(const nlohmann::json& sweep);

// Writes a JSON document as dump(2) plus a newline (the byte-exact form of
// sweep.json); throws std::runtime_error naming the path.
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace tgboa::demo
