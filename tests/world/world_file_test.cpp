#include <gtest/gtest.h>

#include <filesystem>
#include <random>
#include <string>

#include "tgboa/core/config_error.hpp"
#include "tgboa/world/world_file.hpp"
#include "tgboa/world/world_generator.hpp"

namespace tgboa::world {
namespace {

const char* const kValid = R"(name: wall
start: [0, 0, 1.5]
goal: [60, 0, 1.5]
obstacles:
  - box: {center: [20, 0, 2], size: [0.5, 8, 4]}
  - pole: {base: [30, 1, 0], radius: 0.3, height: 5}
  - sphere: {center: [40, -1, 2], radius: 1.0}
)";

// The key of the ConfigError that parsing `text` throws ("<none>" if it parses).
std::string error_key(const std::string& text) {
  try {
    (void)parse_world_yaml(text, "test");
  } catch (const core::ConfigError& e) {
    return e.key();
  }
  return "<none>";
}

std::string error_message(const std::string& text) {
  try {
    (void)parse_world_yaml(text, "test");
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "<none>";
}

std::string with_obstacle(const std::string& entry) {
  return "start: [0, 0, 1]\ngoal: [10, 0, 1]\nobstacles:\n  - sphere: {center: [5, 0, 1], radius: 1}\n  - " + entry +
         "\n";
}

TEST(WorldFile, ParsesEveryShape) {
  const World w = parse_world_yaml(kValid, "test");
  EXPECT_EQ(w.name, "wall");
  EXPECT_EQ(w.start_m, Eigen::Vector3d(0, 0, 1.5));
  EXPECT_EQ(w.goal_m, Eigen::Vector3d(60, 0, 1.5));
  ASSERT_EQ(w.obstacles.size(), 3u);
  EXPECT_EQ(w.obstacles[0].shape, Obstacle::Shape::kBox);
  EXPECT_EQ(w.obstacles[0].half_extents_m, Eigen::Vector3d(0.25, 4, 2));
  EXPECT_EQ(w.obstacles[1].shape, Obstacle::Shape::kPole);
  EXPECT_EQ(w.obstacles[1].center_m.head<2>(), Eigen::Vector2d(30, 1));
  EXPECT_DOUBLE_EQ(w.obstacles[1].radius_m, 0.3);
  EXPECT_DOUBLE_EQ(w.obstacles[1].height_m, 5.0);
  EXPECT_EQ(w.obstacles[2].shape, Obstacle::Shape::kSphere);
  EXPECT_DOUBLE_EQ(w.obstacles[2].radius_m, 1.0);
}

TEST(WorldFile, RoundTripsExactly) {
  WorldGenParams p;
  p.density_per_100m2 = 10.0;
  World w = generate_world(p, 7);
  w.name = "odd \"name\" with \\ and: colon";
  const World back = parse_world_yaml(world_to_yaml(w), "round trip");
  EXPECT_EQ(back.name, w.name);
  EXPECT_EQ(back.start_m, w.start_m);
  EXPECT_EQ(back.goal_m, w.goal_m);
  ASSERT_EQ(back.obstacles.size(), w.obstacles.size());
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    const Obstacle& a = w.obstacles[i];
    const Obstacle& b = back.obstacles[i];
    EXPECT_EQ(a.shape, b.shape);
    if (a.shape == Obstacle::Shape::kPole) {
      EXPECT_NEAR((a.center_m.head<2>() - b.center_m.head<2>()).norm(), 0.0, 1e-9) << i;
    } else {
      EXPECT_NEAR((a.center_m - b.center_m).norm(), 0.0, 1e-9) << i;
    }
    EXPECT_NEAR((a.half_extents_m - b.half_extents_m).norm(), 0.0, 1e-9) << i;
    EXPECT_NEAR(a.radius_m, b.radius_m, 1e-9) << i;
    EXPECT_NEAR(a.height_m, b.height_m, 1e-9) << i;
  }
  World empty;
  empty.goal_m = {30, 0, 1.5};
  EXPECT_TRUE(parse_world_yaml(world_to_yaml(empty), "empty").obstacles.empty());
}

TEST(WorldFile, RejectsUnknownKeysNamingThem) {
  EXPECT_EQ(error_key(with_obstacle("box: {center: [5, 0, 1], size: [1, 1, 1], colour: red}")),
            "obstacles[1].box.colour");
  EXPECT_NE(error_message(with_obstacle("box: {center: [5, 0, 1], size: [1, 1, 1], colour: red}"))
                .find("unknown key 'colour'"),
            std::string::npos);
  EXPECT_EQ(error_key(std::string(kValid) + "wind: 3\n"), "wind");
  EXPECT_EQ(error_key(with_obstacle("cylinder: {center: [5, 0, 1], radius: 1}")), "obstacles[1].cylinder");
  const std::string two_shapes = "{box: {center: [5, 0, 1], size: [1, 1, 1]}, sphere: {center: [1, 0, 1], radius: 1}}";
  EXPECT_EQ(error_key(with_obstacle(two_shapes)), "obstacles[1]");
  EXPECT_EQ(error_key("start: [0, 0, 1]\nstart: [0, 0, 2]\ngoal: [1, 0, 1]\n"), "start");
}

TEST(WorldFile, RejectsBadValuesNamingTheKey) {
  EXPECT_EQ(error_key(with_obstacle("box: {center: [5, 0, 1], size: [1, -1, 1]}")), "obstacles[1].box.size");
  EXPECT_NE(error_message(with_obstacle("box: {center: [5, 0, 1], size: [1, -1, 1]}")).find("must be positive"),
            std::string::npos);
  EXPECT_EQ(error_key(with_obstacle("sphere: {center: [5, 0, 1], radius: 0}")), "obstacles[1].sphere.radius");
  EXPECT_EQ(error_key(with_obstacle("pole: {base: [5, 0, 1], radius: 1, height: 2}")), "obstacles[1].pole.base");
  EXPECT_EQ(error_key(with_obstacle("pole: {base: [5, 0, 0], radius: 1}")), "obstacles[1].pole.height");  // missing
  EXPECT_EQ(error_key(with_obstacle("sphere: {center: [5, 0, .nan], radius: 1}")), "obstacles[1].sphere.center");
  EXPECT_EQ(error_key(with_obstacle("sphere: {center: [5, 0, 1], radius: .inf}")), "obstacles[1].sphere.radius");
  EXPECT_EQ(error_key(with_obstacle("sphere: {center: [5, 0, 1], radius: 1e300}")), "obstacles[1].sphere.radius");
  EXPECT_EQ(error_key(with_obstacle("sphere: {center: [5, 0, 1], radius: 1e400}")), "obstacles[1].sphere.radius");
  EXPECT_EQ(error_key("start: [0, 0, 1]\ngoal: [1e7, 0, 1]\n"), "goal");
}

TEST(WorldFile, RejectsWrongTypesAndShapes) {
  EXPECT_EQ(error_key("start: [0, 0, 1]\ngoal: [1, 0]\n"), "goal");             // two numbers
  EXPECT_EQ(error_key("start: [0, 0, 1]\ngoal: {x: 1}\n"), "goal");             // a mapping
  EXPECT_EQ(error_key("start: [0, zero, 1]\ngoal: [1, 0, 1]\n"), "start");      // text
  EXPECT_EQ(error_key("start: [0, [0], 1]\ngoal: [1, 0, 1]\n"), "start");       // nested
  EXPECT_EQ(error_key("start: [0, 0, 1]\ngoal: [1, 0, 1]\nobstacles: 3\n"), "obstacles");
  EXPECT_EQ(error_key(with_obstacle("box: [1, 2, 3]")), "obstacles[1].box");
  EXPECT_EQ(error_key(with_obstacle("7")), "obstacles[1]");
  EXPECT_EQ(error_key("name: [a]\nstart: [0, 0, 1]\ngoal: [1, 0, 1]\n"), "name");
  EXPECT_EQ(error_key("[1, 2, 3]"), "");
  EXPECT_EQ(error_key(""), "");
  EXPECT_EQ(error_key("start: [0, 0, 1\n"), "");  // not YAML
}

TEST(WorldFile, RequiresStartAndGoal) {
  EXPECT_EQ(error_key("start: [0, 0, 1]\n"), "goal");
  EXPECT_EQ(error_key("goal: [0, 0, 1]\n"), "start");
  // Obstacles are optional, and may be empty.
  EXPECT_TRUE(parse_world_yaml("start: [0, 0, 1]\ngoal: [9, 0, 1]\nobstacles:\n", "test").obstacles.empty());
}

TEST(WorldFile, CapsTheObstacleCount) {
  std::string text = "start: [0, 0, 1]\ngoal: [1, 0, 1]\nobstacles:\n";
  for (std::size_t i = 0; i <= kMaxObstacles; ++i) text += "  - sphere: {center: [5, 0, 1], radius: 1}\n";
  EXPECT_EQ(error_key(text), "obstacles");
}

TEST(WorldFile, UnreadableFileIsOneClearLine) {
  const std::filesystem::path missing = "/nonexistent/tgboa/world.yaml";
  try {
    (void)load_world(missing);
    FAIL() << "loaded a missing file";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "");
    const std::string what = e.what();
    EXPECT_NE(what.find(missing.string()), std::string::npos);
    EXPECT_EQ(what.find('\n'), std::string::npos);
  }
  EXPECT_THROW((void)load_world(std::filesystem::temp_directory_path()), core::ConfigError);  // a directory
}

// A message quotes keys, values and the origin escaped (core::printable): one
// line of printable ASCII, never cut at a NUL byte, never empty.
bool printable_line(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) return false;
  }
  return true;
}

TEST(WorldFile, MessagesQuoteInputPrintably) {
  using namespace std::string_literals;
  const std::string unknown = error_message("start: [0, 0, 1]\ngoal: [1, 0, 1]\n'\0\0\0c': 1\n"s);
  EXPECT_NE(unknown.find("unknown key '\\x00\\x00\\x00c'"), std::string::npos) << unknown;
  const std::string control = error_message(with_obstacle("box: {\"\\x01size\": [1, 1, 1]}"));
  EXPECT_EQ(error_key(with_obstacle("box: {\"\\x01size\": [1, 1, 1]}")), "obstacles[1].box.\\x01size");
  EXPECT_EQ(error_key(with_obstacle("sphere: {\"\\e[2J\": 1, center: [1, 2, 3]}")), "obstacles[1].sphere.\\x1b[2J");
  const std::string number = error_message(with_obstacle("sphere: {center: [\"1\\n2\", 0, 1], radius: 1}"));
  EXPECT_NE(number.find("'1\\n2' is not a number"), std::string::npos) << number;
  const std::string kind = error_message(with_obstacle("\"cub\\xe9\": {center: [1, 2, 3]}"));
  EXPECT_NE(kind.find("unknown obstacle 'cub\\xc3\\xa9'"), std::string::npos) << kind;  // UTF-8 as its bytes
  for (const std::string& m : {unknown, control, number, kind, error_message("\0"s), error_message("start: [\0"s)}) {
    EXPECT_TRUE(printable_line(m)) << m;
  }
  try {
    (void)parse_world_yaml("[1]", "dir/\nworld\x7f.yaml");
    FAIL();
  } catch (const core::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("(dir/\\nworld\\x7f.yaml)"), std::string::npos) << e.what();
  }
}

TEST(WorldFile, BuiltInWorldsLoadAndNameThemselves) {
  const std::filesystem::path dir = std::filesystem::path(TGBOA_SOURCE_DIR) / "pipelines" / "worlds";
  for (const char* name : {"wall", "empty", "forest"}) {
    const World w = load_world(dir / (std::string(name) + ".yaml"));
    EXPECT_EQ(w.name, name);
    EXPECT_GT((w.goal_m - w.start_m).norm(), 20.0) << name;
    EXPECT_GT(clearance_m(w, w.start_m), 2.0) << name;
    EXPECT_GT(clearance_m(w, w.goal_m), 2.0) << name;
  }
  const World wall = load_world(dir / "wall.yaml");
  EXPECT_TRUE(segment_collides(wall, wall.start_m, wall.goal_m, 0.25));  // it has to be avoided
  const World empty = load_world(dir / "empty.yaml");
  EXPECT_TRUE(empty.obstacles.empty());
  EXPECT_DOUBLE_EQ((empty.goal_m - empty.start_m).norm(), 30.0);
}

TEST(WorldFile, DeepNestingIsRejectedWithoutOverflowingTheStack) {
  EXPECT_EQ(error_key("start: " + std::string(100000, '[')), "");
  EXPECT_EQ(error_key("start: " + std::string(100000, '{')), "");
  std::string block = "start:\n";
  for (int i = 1; i < 3000; ++i) block += std::string(static_cast<std::size_t>(i), ' ') + "-\n";
  EXPECT_EQ(error_key(block), "");
}

TEST(WorldFile, EveryMutationEitherParsesOrThrowsConfigError) {
  // A poor man's fuzzer until the libFuzzer target exists: seeded edits of a
  // valid file must give a World or a ConfigError, never another exception,
  // a crash or (under ASan/UBSan) undefined behaviour.
  static constexpr char kAlphabet[] = "[]{}:,-#&*!|>'\"%@` \n\t0123456789.eE+-nainf~?xyz";
  std::mt19937 rng(2024);
  int parsed = 0;
  for (int i = 0; i < 3000; ++i) {
    std::string text = kValid;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0: text[at] = kAlphabet[rng() % (sizeof(kAlphabet) - 1)]; break;
        case 1: text.insert(at, 1, kAlphabet[rng() % (sizeof(kAlphabet) - 1)]); break;
        case 2: text.erase(at, 1 + rng() % 8); break;
        default: text[at] = static_cast<char>(rng() & 0xff); break;
      }
    }
    try {
      (void)parse_world_yaml(text, "mutant");
      ++parsed;
    } catch (const core::ConfigError&) {
    }
  }
  EXPECT_GT(parsed, 0);  // the mutations do not all break the file
}

}  // namespace
}  // namespace tgboa::world
