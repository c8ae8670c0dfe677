// demo::SweepSpec and the sweep's data: the argument grammar and its bad
// forms, the cell and flight enumeration, the shard partition, the records,
// the per-cell aggregates, sweep.json, the merge of shard files (byte-equal
// to one process's sweep.json, refusing missing, duplicate and foreign
// shards), the table and the heat map. The flights here are made up
// (WorldResult values); tests/demo/closed_loop_flight_test.cpp flies real ones.

#include "tgboa/demo/sweep.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <tuple>

#include "support/run_process.hpp"
#include "tgboa/demo/sweep_heatmap.hpp"

namespace tgboa::demo {
namespace {

using nlohmann::json;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const SweepInputError& e) {
    return e.what();
  }
  return "";
}

TEST(SweepAxis, ParsesKeyAndValues) {
  const SweepAxis a = parse_sweep_axis("render.object_level=100,150.5,auto");
  EXPECT_EQ(a.key, "render.object_level");
  EXPECT_EQ(a.values, (std::vector<std::string>{"100", "150.5", "auto"}));
  EXPECT_EQ(parse_sweep_axis("vision.safety_margin_px=8").values.size(), 1u);
}

TEST(SweepAxis, BadSpecsAreOneLineErrorsNamingTheArgument) {
  struct Case {
    const char* arg;
    const char* fragment;
  };
  for (const Case& c : {Case{"foo", "expected KEY=V1,V2"}, Case{"k=", "no values"}, Case{"=1,2", "KEY must be"},
                        Case{"render..x=1", "KEY must be"}, Case{"render.x-y=1", "KEY must be"},
                        Case{"k=1,,2", "an empty value"}, Case{"k=1,", "an empty value"},
                        Case{"k=1,2,1", "'1' is given twice"}, Case{"k=a b", "printable ASCII"},
                        Case{"k=\x01", "printable ASCII"}}) {
    const std::string e = error_of([&] { (void)parse_sweep_axis(c.arg); });
    EXPECT_NE(e.find(c.fragment), std::string::npos) << c.arg << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_EQ(e.rfind("--sweep ", 0), 0u) << e;
  }
}

TEST(SweepShard, ParsesIOfNAndRejectsTheRest) {
  EXPECT_EQ(parse_shard("0/1").index, 0);
  EXPECT_EQ(parse_shard("3/4").index, 3);
  EXPECT_EQ(parse_shard("3/4").count, 4);
  EXPECT_NE(error_of([] { (void)parse_shard("2/2"); }).find("I must be below N"), std::string::npos);
  for (const char* bad : {"x", "1", "1/0", "-1/2", "1/", "/2", "1/2/3", "a/b", " 1/2", "1/2 ", "0x1/2",
                          "9999999999/99999999999"}) {
    const std::string e = error_of([&] { (void)parse_shard(bad); });
    EXPECT_NE(e.find("expected I/N"), std::string::npos) << bad << ": " << e;
  }
}

SweepSpec two_by_three(int worlds = 2, int profiles = 1) {
  SweepSpec s;
  s.axes = {{"render.object_level", {"100", "200"}}, {"vision.safety_margin_px", {"0", "8", "16"}}};
  for (int p = 0; p < profiles; ++p) s.profiles.push_back({"p" + std::to_string(p), {{"vision.tolerance", p}}});
  s.first_seed = 7;
  s.worlds_per_cell = worlds;
  s.validate();
  return s;
}

TEST(SweepSpec, CellsAreRowMajorFlightsProfileThenCellThenSeed) {
  const SweepSpec s = two_by_three(2, 2);
  EXPECT_EQ(s.cell_count(), 6u);
  EXPECT_EQ(s.flight_count(), 24u);
  EXPECT_EQ(s.cell_values(0), (std::vector<std::string>{"100", "0"}));
  EXPECT_EQ(s.cell_values(1), (std::vector<std::string>{"100", "8"}));
  EXPECT_EQ(s.cell_values(3), (std::vector<std::string>{"200", "0"}));
  EXPECT_EQ(s.cell_values(5), (std::vector<std::string>{"200", "16"}));
  std::set<std::tuple<std::size_t, std::size_t, std::uint32_t>> all;
  for (std::size_t i = 0; i < s.flight_count(); ++i) {
    const FlightKey k = s.flight(i);
    EXPECT_EQ(i, (k.profile * s.cell_count() + k.cell) * 2 + k.world);
    EXPECT_EQ(k.seed, 7u + k.world);  // the same seeds in every cell
    all.insert({k.profile, k.cell, k.seed});
  }
  EXPECT_EQ(all.size(), 24u);
}

TEST(SweepSpec, ValidateRejectsBadGrids) {
  SweepSpec s = two_by_three();
  s.axes.push_back({"a.b", {"1"}});
  s.axes.push_back({"a.c", {"1"}});
  EXPECT_NE(error_of([&] { s.validate(); }).find("1 to 3 keys (got 4)"), std::string::npos);
  s = two_by_three();
  s.axes.push_back(s.axes[0]);
  EXPECT_NE(error_of([&] { s.validate(); }).find("swept twice"), std::string::npos);
  s = two_by_three(1, 2);
  s.profiles[1].name = "p0";
  EXPECT_NE(error_of([&] { s.validate(); }).find("two profiles are named 'p0'"), std::string::npos);
  s.profiles[1].name = "a b";
  EXPECT_NE(error_of([&] { s.validate(); }).find("printable ASCII"), std::string::npos);
  s = two_by_three();
  s.first_seed = 0xffffffffu;
  EXPECT_NE(error_of([&] { s.validate(); }).find("32 bits"), std::string::npos);
  s.axes.clear();
  EXPECT_NE(error_of([&] { s.validate(); }).find("1 to 3 keys (got 0)"), std::string::npos);
}

TEST(SweepShards, PartitionTheFlightsDisjointAndComplete) {
  for (std::size_t total : {0u, 1u, 7u, 24u, 101u}) {
    for (int n = 1; n <= 6; ++n) {
      std::vector<int> hits(total, 0);
      for (int i = 0; i < n; ++i) {
        for (std::size_t f : shard_flights(total, {i, n})) {
          ASSERT_LT(f, total);
          EXPECT_EQ(static_cast<int>(f % static_cast<std::size_t>(n)), i);
          ++hits[f];
        }
      }
      for (std::size_t f = 0; f < total; ++f) EXPECT_EQ(hits[f], 1) << "flight " << f << " of " << total << ", " << n;
    }
  }
  EXPECT_EQ(shard_file_name({2, 5}), "sweep-shard-2-of-5.json");
}

TEST(SweepChangedSettings, FlattensWhatDiffers) {
  const json ref = {{"vision", {{"a", 1}, {"b", "x"}}}, {"plan", {{"c", 0.5}}}};
  const json mine = {{"vision", {{"a", 2}, {"b", "x"}}}, {"plan", {{"c", 0.5}}}, {"new", {{"d", true}}}};
  EXPECT_EQ(changed_settings(mine, ref), (json{{"vision.a", 2}, {"new.d", true}}));
  EXPECT_EQ(changed_settings(ref, ref), json::object());
}

// A made-up flight for index i: every kind of outcome, awkward doubles.
WorldResult made_up(const SweepSpec& s, std::size_t i) {
  const FlightKey k = s.flight(i);
  WorldResult r;
  r.world = "generated-" + std::to_string(k.seed);
  r.seed = k.seed;
  r.obstacles = 3 + i % 5;
  r.time_limit_s = 110.0 / 3.0;
  r.replans = i * 3;
  r.escapes = i % 2;
  switch (i % 6) {
    case 0:
      r.flight.reached = true;
      r.flight.time_to_goal_s = 10.0 + 0.1 * static_cast<double>(i) + 1e-13;
      break;
    case 1:
      r.flight.collided = true;
      r.flight.collided_obstacle = 2;
      r.flight.collided_sight = ObstacleSight::kBlocked;
      break;
    case 2:
      r.flight.collided = true;
      r.flight.collided_obstacle = 0;
      r.flight.collided_sight = ObstacleSight::kNeverInView;
      break;
    case 3:
      r.flight.timed_out = true;
      r.flight.held_at_end = true;
      break;
    case 4:
      r.flight.timed_out = true;
      break;
    default:
      r.error = "plan: boom";
      break;
  }
  r.flight.flight_time_s = 0.1 + 0.2 * static_cast<double>(i);
  r.flight.min_clearance_m = i % 3 == 0 ? std::numeric_limits<double>::infinity() : 1.0 / 3.0;
  r.flight.path_length_m = std::sqrt(2.0) * static_cast<double>(i);
  r.flight.final_position_m = {1.0 / 7.0, -2.5e-9, 1.5};
  r.baseline.collided = i % 2 == 0;
  r.baseline.reached = i % 2 == 1;
  r.baseline.time_to_goal_s = r.baseline.reached ? 30.0 : std::nan("");
  RegionScore score;
  score.frames = 100 + i;
  score.true_blocked = 10 + i;
  score.false_blocked = i % 4;
  score.missed = i % 3;
  score.true_free = 1000;
  r.regions = score;
  return r;
}

std::vector<json> records(const SweepSpec& s, const std::vector<std::size_t>& indices) {
  std::vector<json> out;
  for (std::size_t i : indices) out.push_back(flight_record_json(s, i, made_up(s, i)));
  return out;
}

std::vector<std::size_t> all_of(const SweepSpec& s) { return shard_flights(s.flight_count(), {0, 1}); }

TEST(SweepJson, CellsAggregateTheirFlights) {
  const SweepSpec s = two_by_three(6, 1);  // six worlds: one of each made-up outcome per cell
  const json j = sweep_json(s, records(s, all_of(s)));
  EXPECT_EQ(j["format"], "tgboa-demo-sweep");
  EXPECT_EQ(j["spec"]["cells"], 6);
  EXPECT_EQ(j["spec"]["flights"], 36);
  EXPECT_EQ(j["spec"]["seeds"], (json{7, 12}));
  ASSERT_EQ(j["flights"].size(), 36u);
  ASSERT_EQ(j["results"].size(), 1u);
  const json& cell = j["results"][0]["cells"][4];
  EXPECT_EQ(cell["values"], (json{"200", "8"}));
  EXPECT_EQ(cell["worlds"], 6);
  EXPECT_EQ(cell["successes"], 1);
  EXPECT_DOUBLE_EQ(cell["success_rate"].get<double>(), 1.0 / 6.0);
  EXPECT_EQ(cell["collisions"], 2);
  EXPECT_EQ(cell["timeouts"], 2);
  for (const char* c : {"collision_seen", "collision_unseen", "timeout_holding", "timeout_moving", "error"}) {
    EXPECT_EQ(cell["causes"][c], 1) << c;
  }
  EXPECT_EQ(cell["causes"]["diverged"], 0);
  EXPECT_EQ(cell["causes"]["collision"], 0);
  EXPECT_EQ(cell["baseline_successes"], 3);
  std::uint64_t tb = 0, fb = 0;
  for (std::size_t i = 24; i < 30; ++i) {
    tb += 10 + i;
    fb += i % 4;
  }
  EXPECT_EQ(cell["regions"]["true_blocked"], tb);
  EXPECT_DOUBLE_EQ(cell["regions"]["precision"].get<double>(), static_cast<double>(tb) / static_cast<double>(tb + fb));
  // Every flight's record: place, outcome, cause, score, baseline; no latency.
  const json& f = j["flights"][25];
  EXPECT_EQ(f["index"], 25);
  EXPECT_EQ(f["cell"], (json{"200", "8"}));
  EXPECT_EQ(f["seed"], 8);
  EXPECT_EQ(f["cause"], "collision_seen");
  EXPECT_EQ(f["collided_sight"], "blocked");
  EXPECT_EQ(f["flight"]["collided_obstacle"], 2);
  EXPECT_TRUE(j["flights"][24]["cause"].is_null());
  EXPECT_EQ(j["flights"][29]["error"], "plan: boom");
  EXPECT_EQ(j.dump().find("latency"), std::string::npos);
}

TEST(SweepJson, RefusesAnIncompleteOrForeignSetOfFlights) {
  const SweepSpec s = two_by_three();
  std::vector<json> flights = records(s, all_of(s));
  flights.pop_back();
  EXPECT_NE(error_of([&] { (void)sweep_json(s, flights); }).find("has 12 flights, 11 given"), std::string::npos);
  flights = records(s, all_of(s));
  flights[3]["seed"] = 99;
  EXPECT_NE(error_of([&] { (void)sweep_json(s, flights); }).find("is not the sweep's flight 3"), std::string::npos);
}

// The shard files as they would be written and read back.
std::vector<ShardFile> shards_of(const SweepSpec& s, int n) {
  std::vector<ShardFile> out;
  for (int i = 0; i < n; ++i) {
    const Shard shard{i, n};
    const json doc = shard_json(s, shard, records(s, shard_flights(s.flight_count(), shard)));
    out.push_back({shard_file_name(shard), json::parse(doc.dump(2))});
  }
  return out;
}

TEST(SweepMerge, EqualsTheOneProcessSweepByteForByte) {
  const SweepSpec s = two_by_three(3, 2);
  const std::string whole = sweep_json(s, records(s, all_of(s))).dump(2);
  for (int n : {1, 2, 5, 36, 40}) {  // 40: more shards than flights, some empty
    std::vector<ShardFile> shards = shards_of(s, n);
    std::reverse(shards.begin(), shards.end());  // any order
    EXPECT_EQ(merge_shards(shards).dump(2), whole) << n << " shards";
  }
}

TEST(SweepMerge, RefusesMissingDuplicateAndMismatchedShards) {
  const SweepSpec s = two_by_three();
  std::vector<ShardFile> shards = shards_of(s, 4);
  auto merge_error = [](const std::vector<ShardFile>& v) { return error_of([&] { (void)merge_shards(v); }); };

  std::vector<ShardFile> missing = {shards[0], shards[2]};
  EXPECT_NE(merge_error(missing).find("incomplete sweep: missing shards 1, 3 of 4 (given 0, 2)"), std::string::npos)
      << merge_error(missing);

  std::vector<ShardFile> duplicate = shards;
  duplicate.push_back(shards[2]);
  duplicate.back().path = "copy.json";
  EXPECT_NE(merge_error(duplicate).find("sweep-shard-2-of-4.json and copy.json are both shard 2/4"), std::string::npos)
      << merge_error(duplicate);

  std::vector<ShardFile> other_count = shards;
  other_count[1] = shards_of(s, 3)[1];
  EXPECT_NE(merge_error(other_count).find("is shard 1/3"), std::string::npos) << merge_error(other_count);

  std::vector<ShardFile> other_sweep = shards;
  SweepSpec t = two_by_three();
  t.first_seed = 8;
  other_sweep[3] = shards_of(t, 4)[3];
  EXPECT_NE(merge_error(other_sweep).find("not of the same sweep"), std::string::npos) << merge_error(other_sweep);
  EXPECT_NE(merge_error(other_sweep).find("first_seed"), std::string::npos) << merge_error(other_sweep);

  std::vector<ShardFile> cut = shards;
  cut[2].doc["flights"].erase(cut[2].doc["flights"].size() - 1);
  EXPECT_NE(merge_error(cut).find("shard 2/4 must hold the 3 flights"), std::string::npos) << merge_error(cut);

  std::vector<ShardFile> edited = shards;
  edited[0].doc["flights"][0]["profile"] = "someone-else";
  EXPECT_NE(merge_error(edited).find("is not the sweep's flight 0"), std::string::npos) << merge_error(edited);

  std::vector<ShardFile> bad_spec = shards;
  for (ShardFile& f : bad_spec) f.doc["spec"]["cells"] = 5;
  EXPECT_NE(merge_error(bad_spec).find("malformed sweep spec"), std::string::npos) << merge_error(bad_spec);

  EXPECT_NE(merge_error({}).find("no shard files"), std::string::npos);
}

TEST(SweepMerge, ReadsOnlyShardFiles) {
  const std::string dir = tgboa::testing::make_temp_dir("sweep_shards");
  const SweepSpec s = two_by_three();
  write_json_file(dir + "/good.json", shard_json(s, {0, 1}, records(s, all_of(s))));
  EXPECT_EQ(read_shard_file(dir + "/good.json").doc["shard"]["count"], 1);
  write_json_file(dir + "/sweep.json", sweep_json(s, records(s, all_of(s))));
  EXPECT_NE(error_of([&] { (void)read_shard_file(dir + "/sweep.json"); }).find("not a sweep shard file"),
            std::string::npos);
  std::ofstream(dir + "/broken.json") << "{\"format\": ";
  EXPECT_NE(error_of([&] { (void)read_shard_file(dir + "/broken.json"); }).find("broken.json: not JSON"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)read_shard_file(dir + "/none.json"); }).find("none.json: cannot read"),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(SweepTable, OneRowPerCellPerProfile) {
  const SweepSpec s = two_by_three(6, 2);
  const std::string t = sweep_table_text(sweep_json(s, records(s, all_of(s))));
  EXPECT_NE(t.find("sweep: 6 cells x 6 worlds (seeds 7..12), 2 profiles, 72 flights"), std::string::npos) << t;
  EXPECT_NE(t.find("profile p1 (the demo profile with vision.tolerance=1)"), std::string::npos) << t;
  EXPECT_NE(t.find("render.object_level  vision.safety_margin_px   success collisions timeouts"), std::string::npos) << t;
  EXPECT_NE(t.find("collision_seen 1, collision_unseen 1, timeout_holding 1, timeout_moving 1, error 1"),
            std::string::npos)
      << t;
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 1 + 2 * (3 + 6)) << t;  // blank, name, header, cells
}

TEST(SweepHeatmap, OneRowAGridOrAGridPerValueOfTheThirdKey) {
  SweepSpec s;
  s.profiles = {{"demo", json::object()}};
  s.axes = {{"world.density_per_100m2", {"0", "1", "2", "4"}}};
  s.worlds_per_cell = 6;
  const cv::Mat one = sweep_heatmap(sweep_json(s, records(s, all_of(s))), 0);
  s.axes.push_back({"vision.safety_margin_px", {"0", "16"}});
  const cv::Mat two = sweep_heatmap(sweep_json(s, records(s, all_of(s))), 0);
  s.axes.push_back({"render.object_level", {"100", "150", "200", "250"}});
  const json three_json = sweep_json(s, records(s, all_of(s)));
  const cv::Mat three = sweep_heatmap(three_json, 0);
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one.type(), CV_8UC3);
  EXPECT_GT(two.rows, one.rows);                        // a second row of cells
  EXPECT_GT(three.cols, two.cols);                      // three grids side by side ...
  EXPECT_GT(three.rows, two.rows);                      // ... and a fourth below
  const std::string dir = tgboa::testing::make_temp_dir("sweep_heatmap");
  const std::vector<std::string> paths = write_sweep_heatmaps(three_json, dir);
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0], dir + "/heatmap-demo.png");
  const cv::Mat back = cv::imread(paths[0]);
  EXPECT_EQ(back.size(), three.size());
  std::filesystem::remove_all(dir);
}

TEST(SweepHeatmap, ColoursFollowTheSuccessRate) {
  // Two cells, 0 % and 100 %: their centres take the colour map's two ends.
  SweepSpec s;
  s.profiles = {{"demo", json::object()}};
  s.axes = {{"k.x", {"a", "b"}}};
  s.worlds_per_cell = 1;
  std::vector<json> flights = records(s, all_of(s));  // flight 0 succeeds, flight 1 collides (made_up)
  const cv::Mat img = sweep_heatmap(sweep_json(s, flights), 0);
  // Viridis: 0 is dark blue-purple (B > R, dark), 1 bright yellow (R, G high, B low).
  auto pixel_near = [&](int x, int y) { return img.at<cv::Vec3b>(y, x); };
  const int y = 58 + 4 + 6;  // inside the first row of cells, above the text
  bool found_bright = false, found_dark = false;
  for (int x = 0; x < img.cols - 80; ++x) {  // left of the colour bar
    const cv::Vec3b c = pixel_near(x, y);
    found_bright = found_bright || (c[2] > 200 && c[1] > 200 && c[0] < 80);
    found_dark = found_dark || (c[0] > c[2] && c[1] < 40 && c[2] > 40);
  }
  EXPECT_TRUE(found_bright);
  EXPECT_TRUE(found_dark);
}

}  // namespace
}  // namespace tgboa::demo
