#include "tgboa/demo/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "json_values.hpp"
#include "tgboa/core/printable.hpp"

namespace tgboa::demo {

namespace {

using nlohmann::json;

constexpr int kFormatVersion = 1;
constexpr const char* kSweepFormat = "tgboa-demo-sweep";
constexpr const char* kShardFormat = "tgboa-demo-sweep-shard";

std::string quote_arg(std::string_view s) { return "'" + core::printable(s, core::kQuoteMaxBytes) + "'"; }

bool word_char(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// Printable ASCII without blanks: what a value or a profile name may hold,
// so that it can go on one line, in a YAML scalar and in a file name.
bool plain_token(std::string_view s) noexcept {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c > ' ' && c < 0x7f; });
}

std::vector<std::string> split(std::string_view s, char sep) {
  std::vector<std::string> out;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t end = s.find(sep, begin);
    out.emplace_back(s.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin));
    if (end == std::string_view::npos) return out;
    begin = end + 1;
  }
}

bool parse_count(std::string_view s, long long max, long long& out) noexcept {
  if (s.empty() || s.size() > 9) return false;
  long long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + (c - '0');
  }
  if (v > max) return false;
  out = v;
  return true;
}

using detail::nullable_json;

void flatten_changes(const json& settings, const json* reference, const std::string& prefix, json& out) {
  for (auto it = settings.begin(); it != settings.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const json* ref = reference != nullptr && reference->is_object() && reference->contains(it.key())
                          ? &(*reference)[it.key()]
                          : nullptr;
    if (it->is_object()) {
      flatten_changes(*it, ref, key, out);
    } else if (ref == nullptr || *ref != *it) {
      out[key] = *it;
    }
  }
}

// The record's counts back into a RegionScore.
RegionScore region_score_of(const json& j) {
  RegionScore s;
  s.frames = j.at("frames").get<std::uint64_t>();
  s.unscored_frames = j.at("unscored_frames").get<std::uint64_t>();
  s.true_blocked = j.at("true_blocked").get<std::uint64_t>();
  s.false_blocked = j.at("false_blocked").get<std::uint64_t>();
  s.missed = j.at("missed").get<std::uint64_t>();
  s.true_free = j.at("true_free").get<std::uint64_t>();
  return s;
}

int cause_index_of(const json& cause) {
  if (cause.is_null()) return -1;
  const std::string name = cause.get<std::string>();
  for (std::size_t i = 0; i < std::size(kFailureCauses); ++i) {
    if (name == to_string(kFailureCauses[i])) return static_cast<int>(i);
  }
  throw SweepInputError("unknown failure cause " + quote_arg(name));
}

json cell_aggregate(const SweepSpec& spec, std::size_t cell, const std::vector<json>& flights, std::size_t first) {
  const auto worlds = static_cast<std::size_t>(spec.worlds_per_cell);
  int successes = 0, collisions = 0, timeouts = 0, baseline_successes = 0;
  std::array<int, std::size(kFailureCauses)> causes{};
  std::optional<RegionScore> regions;
  std::vector<double> times_s;
  for (std::size_t w = 0; w < worlds; ++w) {
    const json& rec = flights[first + w];
    const json& flight = rec.at("flight");
    const bool success = flight.at("success").get<bool>();
    successes += success ? 1 : 0;
    collisions += flight.at("collided").get<bool>() ? 1 : 0;
    timeouts += flight.at("timed_out").get<bool>() ? 1 : 0;
    baseline_successes += rec.at("baseline").at("success").get<bool>() ? 1 : 0;
    const int cause = cause_index_of(rec.at("cause"));
    if (cause >= 0) ++causes[static_cast<std::size_t>(cause)];
    if (rec.contains("regions")) {
      if (!regions) regions.emplace();
      regions->add(region_score_of(rec["regions"]));
    }
    if (success) times_s.push_back(flight.at("time_to_goal_s").get<double>());
  }
  const double n = static_cast<double>(worlds);
  return {{"cell_index", cell},
          {"values", spec.cell_values(cell)},
          {"worlds", worlds},
          {"successes", successes},
          {"success_rate", successes / n},
          {"collisions", collisions},
          {"timeouts", timeouts},
          {"causes", cause_counts_json(causes)},
          {"regions", regions ? region_score_json(*regions) : json(nullptr)},
          {"baseline_successes", baseline_successes},
          {"baseline_success_rate", baseline_successes / n},
          {"median_time_to_goal_s", nullable_json(median(times_s))}};
}

// Checks that a record is the spec's flight `index` (its place, profile,
// cell and seed).
void check_record(const SweepSpec& spec, std::size_t index, const json& rec) {
  const FlightKey key = spec.flight(index);
  if (!rec.is_object() || rec.value("index", json()) != json(index) ||
      rec.value("profile", json()) != json(spec.profiles[key.profile].name) ||
      rec.value("cell_index", json()) != json(key.cell) || rec.value("seed", json()) != json(key.seed) ||
      rec.value("cell", json()) != json(spec.cell_values(key.cell))) {
    throw SweepInputError(fmt::format("flight {} is not the sweep's flight {} (profile {}, cell {}, seed {})",
                                      rec.is_object() ? rec.value("index", json()).dump() : std::string("?"), index,
                                      spec.profiles[key.profile].name, key.cell, key.seed));
  }
}

// The first top-level key in which two objects differ, for messages.
std::string first_difference(const json& a, const json& b) {
  std::set<std::string> keys;
  for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
  for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
  for (const std::string& k : keys) {
    if (!a.contains(k) || !b.contains(k) || a[k] != b[k]) return k;
  }
  return "?";
}

std::string index_list(const std::vector<int>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 12; ++i) s += (i > 0 ? ", " : "") + std::to_string(v[i]);
  if (v.size() > 12) s += ", ...";
  return s;
}

}  // namespace

SweepAxis parse_sweep_axis(std::string_view arg) {
  const std::size_t eq = arg.find('=');
  if (eq == std::string_view::npos) {
    throw SweepInputError("--sweep " + quote_arg(arg) + ": expected KEY=V1,V2,... (KEY a setting such as render.object_level)");
  }
  SweepAxis axis;
  axis.key = std::string(arg.substr(0, eq));
  for (const std::string& word : split(axis.key, '.')) {
    if (word.empty() || !std::all_of(word.begin(), word.end(), word_char)) {
      throw SweepInputError("--sweep " + quote_arg(arg) + ": KEY must be a setting such as render.object_level");
    }
  }
  const std::string_view list = arg.substr(eq + 1);
  if (list.empty()) throw SweepInputError("--sweep " + quote_arg(arg) + ": no values after '=' (KEY=V1,V2,...)");
  for (std::string& v : split(list, ',')) {
    if (v.empty()) throw SweepInputError("--sweep " + quote_arg(arg) + ": an empty value");
    if (!plain_token(v)) {
      throw SweepInputError("--sweep " + quote_arg(arg) + ": values must be printable ASCII without blanks");
    }
    if (std::find(axis.values.begin(), axis.values.end(), v) != axis.values.end()) {
      throw SweepInputError("--sweep " + quote_arg(arg) + ": value " + quote_arg(v) + " is given twice");
    }
    axis.values.push_back(std::move(v));
  }
  return axis;
}

Shard parse_shard(std::string_view arg) {
  const std::size_t slash = arg.find('/');
  long long index = 0, count = 0;
  if (slash == std::string_view::npos || !parse_count(arg.substr(0, slash), 100'000'000, index) ||
      !parse_count(arg.substr(slash + 1), 100'000'000, count) || count < 1) {
    throw SweepInputError("--shard " + quote_arg(arg) + ": expected I/N, 0 <= I < N (shard I of N)");
  }
  if (index >= count) {
    throw SweepInputError("--shard " + quote_arg(arg) + ": I must be below N (shards are numbered 0 to N-1)");
  }
  return {static_cast<int>(index), static_cast<int>(count)};
}

void SweepSpec::validate() const {
  if (axes.empty() || axes.size() > kMaxSweepAxes) {
    throw SweepInputError(fmt::format("--sweep: 1 to {} keys (got {})", kMaxSweepAxes, axes.size()));
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (axes[i].values.empty()) throw SweepInputError("--sweep " + axes[i].key + ": no values");
    for (std::size_t j = 0; j < i; ++j) {
      if (axes[j].key == axes[i].key) throw SweepInputError("--sweep: key " + axes[i].key + " is swept twice");
    }
  }
  if (profiles.empty()) throw SweepInputError("--sweep: no profile to fly");
  for (std::size_t i = 0; i < profiles.size(); ++i) {
    const std::string& name = profiles[i].name;
    if (!plain_token(name) || name.find('/') != std::string::npos) {
      throw SweepInputError("--profile: the name " + quote_arg(name) +
                            " (the file stem) must be printable ASCII without blanks or '/'");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (profiles[j].name == name) {
        throw SweepInputError("--profile: two profiles are named " + quote_arg(name) + " (names are file stems)");
      }
    }
  }
  if (worlds_per_cell < 1) throw SweepInputError("--worlds: at least one world per cell");
  if (static_cast<std::uint64_t>(first_seed) + static_cast<std::uint64_t>(worlds_per_cell) - 1 >
      std::numeric_limits<std::uint32_t>::max()) {
    throw SweepInputError("--seed/--worlds: the last seed does not fit 32 bits");
  }
  // A bound that keeps every count and index far inside 64 bits and JSON's exact integers.
  double flights = static_cast<double>(profiles.size()) * worlds_per_cell;
  for (const SweepAxis& a : axes) flights *= static_cast<double>(a.values.size());
  if (flights > 1e9) throw SweepInputError("--sweep: more than 10^9 flights");
}

std::size_t SweepSpec::cell_count() const noexcept {
  std::size_t n = 1;
  for (const SweepAxis& a : axes) n *= a.values.size();
  return n;
}

std::size_t SweepSpec::flight_count() const noexcept {
  return profiles.size() * cell_count() * static_cast<std::size_t>(std::max(worlds_per_cell, 0));
}

std::vector<std::string> SweepSpec::cell_values(std::size_t cell) const {
  std::vector<std::string> values(axes.size());
  for (std::size_t i = axes.size(); i-- > 0;) {
    const std::size_t n = axes[i].values.size();
    values[i] = axes[i].values[cell % n];
    cell /= n;
  }
  return values;
}

FlightKey SweepSpec::flight(std::size_t index) const noexcept {
  const auto worlds = static_cast<std::size_t>(std::max(worlds_per_cell, 1));
  const std::size_t cells = cell_count();
  FlightKey k;
  k.world = index % worlds;
  k.cell = (index / worlds) % cells;
  k.profile = index / worlds / cells;
  k.seed = first_seed + static_cast<std::uint32_t>(k.world);
  return k;
}

json changed_settings(const json& settings, const json& reference) {
  json out = json::object();
  flatten_changes(settings, &reference, "", out);
  return out;
}

json spec_json(const SweepSpec& spec) {
  json axes = json::array();
  for (const SweepAxis& a : spec.axes) axes.push_back({{"key", a.key}, {"values", a.values}});
  json profiles = json::array();
  for (const SweepProfile& p : spec.profiles) profiles.push_back({{"name", p.name}, {"changed", p.changed}});
  const std::uint32_t last_seed = spec.first_seed + static_cast<std::uint32_t>(std::max(spec.worlds_per_cell, 1) - 1);
  return {{"axes", axes},
          {"profiles", profiles},
          {"first_seed", spec.first_seed},
          {"worlds_per_cell", spec.worlds_per_cell},
          {"seeds", {spec.first_seed, last_seed}},
          {"cells", spec.cell_count()},
          {"flights", spec.flight_count()},
          {"transport", "direct"}};
}

SweepSpec spec_from_json(const json& j) {
  SweepSpec spec;
  try {
    for (const json& a : j.at("axes")) {
      spec.axes.push_back({a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
    }
    for (const json& p : j.at("profiles")) {
      spec.profiles.push_back({p.at("name").get<std::string>(), p.at("changed")});
    }
    spec.first_seed = j.at("first_seed").get<std::uint32_t>();
    spec.worlds_per_cell = j.at("worlds_per_cell").get<int>();
  } catch (const json::exception& e) {
    throw SweepInputError(std::string("malformed sweep spec: ") + e.what());
  }
  spec.validate();
  if (spec_json(spec) != j) throw SweepInputError("malformed sweep spec: its counts do not match its keys and profiles");
  return spec;
}

std::vector<std::size_t> shard_flights(std::size_t flight_count, Shard shard) {
  std::vector<std::size_t> out;
  const auto n = static_cast<std::size_t>(shard.count);
  for (auto i = static_cast<std::size_t>(shard.index); i < flight_count; i += n) out.push_back(i);
  return out;
}

json flight_record_json(const SweepSpec& spec, std::size_t index, const WorldResult& r) {
  const FlightKey key = spec.flight(index);
  json j = {{"index", index},
            {"profile", spec.profiles[key.profile].name},
            {"cell_index", key.cell},
            {"cell", spec.cell_values(key.cell)},
            {"seed", key.seed},
            {"world", r.world},
            {"obstacles", r.obstacles},
            {"time_limit_s", r.time_limit_s},
            {"flight", outcome_json(r.flight)},
            {"replans", r.replans},
            {"escapes", r.escapes},
            {"baseline", outcome_json(r.baseline)}};
  j.update(cause_json(r));
  if (r.regions) j["regions"] = region_score_json(*r.regions);
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

json sweep_json(const SweepSpec& spec, std::vector<json> flights) {
  const std::size_t total = spec.flight_count();
  if (flights.size() != total) {
    throw SweepInputError(fmt::format("the sweep has {} flights, {} given", total, flights.size()));
  }
  for (const json& rec : flights) {
    if (!rec.is_object() || !rec.contains("index") || !rec["index"].is_number_unsigned()) {
      throw SweepInputError("a flight record without its index");
    }
  }
  std::sort(flights.begin(), flights.end(), [](const json& a, const json& b) {
    return a["index"].get<std::size_t>() < b["index"].get<std::size_t>();
  });
  for (std::size_t i = 0; i < total; ++i) check_record(spec, i, flights[i]);
  json results = json::array();
  const std::size_t cells = spec.cell_count();
  const auto worlds = static_cast<std::size_t>(spec.worlds_per_cell);
  for (std::size_t p = 0; p < spec.profiles.size(); ++p) {
    json rows = json::array();
    for (std::size_t c = 0; c < cells; ++c) {
      const std::size_t first = (p * cells + c) * worlds;
      try {
        rows.push_back(cell_aggregate(spec, c, flights, first));
      } catch (const json::exception& e) {
        throw SweepInputError(fmt::format("a malformed flight record among flights {}..{}: {}", first,
                                          first + worlds - 1, e.what()));
      } catch (const SweepInputError& e) {
        throw SweepInputError(fmt::format("flights {}..{}: {}", first, first + worlds - 1, e.what()));
      }
    }
    results.push_back({{"profile", spec.profiles[p].name}, {"changed", spec.profiles[p].changed}, {"cells", rows}});
  }
  return {{"format", kSweepFormat},
          {"version", kFormatVersion},
          {"spec", spec_json(spec)},
          {"results", results},
          {"flights", std::move(flights)}};
}

json shard_json(const SweepSpec& spec, Shard shard, std::vector<json> flights) {
  return {{"format", kShardFormat},
          {"version", kFormatVersion},
          {"spec", spec_json(spec)},
          {"shard", {{"index", shard.index}, {"count", shard.count}}},
          {"flights", std::move(flights)}};
}

std::string shard_file_name(Shard shard) { return fmt::format("sweep-shard-{}-of-{}.json", shard.index, shard.count); }

ShardFile read_shard_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SweepInputError(core::printable(path) + ": cannot read");
  std::stringstream ss;
  ss << in.rdbuf();
  ShardFile f;
  f.path = path;
  try {
    f.doc = json::parse(ss.str());
  } catch (const json::exception& e) {
    throw SweepInputError(core::printable(path) + ": not JSON (" + core::printable(e.what(), core::kQuoteMaxBytes) + ")");
  }
  if (!f.doc.is_object() || f.doc.value("format", json()) != json(kShardFormat)) {
    throw SweepInputError(core::printable(path) + ": not a sweep shard file (tgboa demo --sweep ... --shard I/N writes them)");
  }
  if (f.doc.value("version", json()) != json(kFormatVersion)) {
    throw SweepInputError(core::printable(path) + ": shard format version " + f.doc.value("version", json()).dump() +
                          ", this tgboa reads " + std::to_string(kFormatVersion));
  }
  return f;
}

json merge_shards(const std::vector<ShardFile>& shards) {
  if (shards.empty()) throw SweepInputError("no shard files given");
  const ShardFile& first = shards.front();
  SweepSpec spec;
  try {
    spec = spec_from_json(first.doc.at("spec"));
  } catch (const json::exception& e) {
    throw SweepInputError(core::printable(first.path) + ": " + e.what());
  } catch (const SweepInputError& e) {
    throw SweepInputError(core::printable(first.path) + ": " + e.what());
  }
  const std::size_t total = spec.flight_count();
  int count = 0;
  std::map<int, const ShardFile*> by_index;
  std::vector<json> flights;
  flights.reserve(total);
  for (const ShardFile& f : shards) {
    const std::string path = core::printable(f.path);
    const json& s = f.doc.value("shard", json());
    if (!s.is_object() || !s.contains("index") || !s.contains("count") || !s["index"].is_number_integer() ||
        !s["count"].is_number_integer() || !f.doc.contains("flights") || !f.doc["flights"].is_array() ||
        !f.doc.contains("spec")) {
      throw SweepInputError(path + ": a malformed shard file (no shard index, count, spec or flights)");
    }
    const Shard shard{s["index"].get<int>(), s["count"].get<int>()};
    if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
      throw SweepInputError(fmt::format("{}: shard {}/{} does not exist", path, shard.index, shard.count));
    }
    if (f.doc["spec"] != first.doc["spec"]) {
      throw SweepInputError(fmt::format("{} is not of the same sweep as {} (the specs differ in \"{}\")", path,
                                        core::printable(first.path), first_difference(f.doc["spec"], first.doc["spec"])));
    }
    if (count == 0) count = shard.count;
    if (shard.count != count) {
      throw SweepInputError(fmt::format("{} is shard {}/{}, {} one of {}", path, shard.index, shard.count,
                                        core::printable(first.path), count));
    }
    const auto [it, fresh] = by_index.emplace(shard.index, &f);
    if (!fresh) {
      throw SweepInputError(fmt::format("{} and {} are both shard {}/{}", core::printable(it->second->path), path,
                                        shard.index, count));
    }
    const std::vector<std::size_t> expected = shard_flights(total, shard);
    const json& held = f.doc["flights"];
    bool same = held.size() == expected.size();
    for (std::size_t i = 0; same && i < expected.size(); ++i) {
      same = held[i].is_object() && held[i].value("index", json()) == json(expected[i]);
    }
    if (!same) {
      throw SweepInputError(fmt::format("{}: shard {}/{} must hold the {} flights i with i % {} == {} of the sweep's "
                                        "{}; it holds {} that are not those (cut short or edited?)",
                                        path, shard.index, count, expected.size(), count, shard.index, total,
                                        held.size()));
    }
    for (const json& rec : held) flights.push_back(rec);
  }
  std::vector<int> missing;
  for (int i = 0; i < count; ++i) {
    if (by_index.find(i) == by_index.end()) missing.push_back(i);
  }
  if (!missing.empty()) {
    std::vector<int> have;
    for (const auto& [i, f] : by_index) have.push_back(i);
    throw SweepInputError(fmt::format("incomplete sweep: missing shard{} {} of {} (given {})",
                                      missing.size() == 1 ? "" : "s", index_list(missing), count, index_list(have)));
  }
  return sweep_json(spec, std::move(flights));
}

std::string sweep_table_text(const json& sweep) {
  const json& spec = sweep.at("spec");
  const json& axes = spec.at("axes");
  std::vector<std::size_t> widths;
  for (const json& a : axes) {
    std::size_t w = a.at("key").get<std::string>().size();
    for (const json& v : a.at("values")) w = std::max(w, v.get<std::string>().size());
    widths.push_back(w);
  }
  const json& seeds = spec.at("seeds");
  std::string s = fmt::format("sweep: {} cell{} x {} world{} (seeds {}..{}), {} profile{}, {} flights, direct transport\n",
                              spec.at("cells").get<std::size_t>(), spec.at("cells").get<std::size_t>() == 1 ? "" : "s",
                              spec.at("worlds_per_cell").get<int>(), spec.at("worlds_per_cell").get<int>() == 1 ? "" : "s",
                              seeds[0].get<std::uint32_t>(), seeds[1].get<std::uint32_t>(),
                              spec.at("profiles").size(), spec.at("profiles").size() == 1 ? "" : "s",
                              spec.at("flights").get<std::size_t>());
  for (const json& result : sweep.at("results")) {
    std::string changed;
    for (auto it = result.at("changed").begin(); it != result.at("changed").end(); ++it) {
      changed += (changed.empty() ? "" : ", ") + it.key() + "=" + (it->is_string() ? it->get<std::string>() : it->dump());
    }
    s += fmt::format("\nprofile {} ({})\n", result.at("profile").get<std::string>(),
                     changed.empty() ? "the demo profile" : "the demo profile with " + changed);
    for (std::size_t i = 0; i < axes.size(); ++i) {
      s += fmt::format("{:<{}}  ", axes[i].at("key").get<std::string>(), widths[i]);
    }
    s += fmt::format("{:>8} {:>10} {:>8} {:>9} {:>7} {:>9}  {}\n", "success", "collisions", "timeouts", "precision",
                     "recall", "baseline", "failure causes");
    for (const json& cell : result.at("cells")) {
      const json& values = cell.at("values");
      for (std::size_t i = 0; i < axes.size(); ++i) s += fmt::format("{:<{}}  ", values[i].get<std::string>(), widths[i]);
      std::string precision = "-", recall = "-";
      const json& regions = cell.at("regions");
      if (regions.is_object()) {
        if (regions.at("precision").is_number()) precision = fmt::format("{:.3f}", regions["precision"].get<double>());
        if (regions.at("recall").is_number()) recall = fmt::format("{:.3f}", regions["recall"].get<double>());
      }
      std::array<int, std::size(kFailureCauses)> causes{};
      for (std::size_t i = 0; i < causes.size(); ++i) {
        causes[i] = cell.at("causes").value(to_string(kFailureCauses[i]), 0);
      }
      s += fmt::format("{:>7.1f}% {:>10} {:>8} {:>9} {:>7} {:>8.1f}%  {}\n", 100.0 * cell.at("success_rate").get<double>(),
                       cell.at("collisions").get<int>(), cell.at("timeouts").get<int>(), precision, recall,
                       100.0 * cell.at("baseline_success_rate").get<double>(), cause_counts_text(causes));
    }
  }
  return s;
}

void write_json_file(const std::string& path, const json& j) {
  std::ofstream out(path, std::ios::binary);
  out << j.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  out.flush();
  if (!out) throw std::runtime_error(core::printable(path) + ": cannot write");
}

}  // namespace tgboa::demo
