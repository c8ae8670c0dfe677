#include "tgboa/world/world_file.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/params.hpp"
#include "tgboa/core/printable.hpp"

namespace tgboa::world {

namespace {

using core::ConfigError;

// Untrusted text quoted in a message or a key: one line, escaped, bounded length.
std::string printable(std::string_view text) { return core::printable(text, core::kQuoteMaxBytes); }

std::string index_key(std::string_view prefix, std::size_t i) { return fmt::format("{}[{}]", prefix, i); }

// A strict reader over one parsed document: every accessor either returns a
// checked value or throws ConfigError naming the exact key.
class Parser {
 public:
  explicit Parser(std::string_view origin) : origin_(core::printable(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw ConfigError(key, message + " (" + origin_ + ")");
  }

  // Splits a mapping into the allowed keys; unknown, duplicate and non-text
  // keys are errors, so a typo never silently keeps a default.
  template <std::size_t N>
  std::array<std::optional<YAML::Node>, N> fields(const YAML::Node& map, const std::string& path,
                                                  const std::array<std::string_view, N>& allowed) const {
    std::array<std::optional<YAML::Node>, N> out;
    // yaml-cpp iterators hand out pairs by value: hold each one, not references into it.
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(path, "keys must be plain words");
      const std::string key = kv.first.Scalar();
      std::size_t i = 0;
      while (i < N && allowed[i] != key) ++i;
      if (i == N) {
        std::string names;
        for (const auto a : allowed) names += (names.empty() ? "" : ", ") + std::string(a);
        fail(core::join_key(path, printable(key)), "unknown key '" + printable(key) + "'; expected one of: " + names);
      }
      if (out[i]) fail(core::join_key(path, printable(key)), "given twice");
      out[i] = kv.second;
    }
    return out;
  }

  double number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) fail(key, "expected a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "'" + printable(node.Scalar()) + "' is not a number");
    }
    if (!std::isfinite(value)) fail(key, "must be a finite number");
    if (std::abs(value) > kMaxCoordinateM) {
      fail(key, core::format_number(value) + " is larger than " + core::format_number(kMaxCoordinateM) + " m");
    }
    return value;
  }

  double positive(const YAML::Node& node, const std::string& key) const {
    const double value = number(node, key);
    if (!(value > 0.0)) fail(key, "must be positive, got " + core::format_number(value));
    return value;
  }

  Eigen::Vector3d vec3(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) fail(key, "expected a list of three numbers [x, y, z]");
    Eigen::Vector3d v;
    for (std::size_t i = 0; i < 3; ++i) v[static_cast<Eigen::Index>(i)] = number(node[i], key);
    return v;
  }

  Eigen::Vector3d positive_vec3(const YAML::Node& node, const std::string& key) const {
    const Eigen::Vector3d v = vec3(node, key);
    if (!(v.minCoeff() > 0.0)) fail(key, "must be positive in x, y and z");
    return v;
  }

  template <std::size_t N>
  const YAML::Node& required(const std::array<std::optional<YAML::Node>, N>& f, std::size_t i,
                             const std::string& key) const {
    if (!f[i]) fail(key, "is required");
    return *f[i];
  }

  Obstacle obstacle(const YAML::Node& entry, const std::string& path) const {
    if (!entry.IsMap() || entry.size() != 1) {
      fail(path, "expected exactly one of box: {...}, pole: {...} or sphere: {...}");
    }
    const auto kv = *entry.begin();  // by value: yaml-cpp's operator-> would dangle
    if (!kv.first.IsScalar()) fail(path, "expected box, pole or sphere");
    const std::string kind = kv.first.Scalar();
    const YAML::Node body = kv.second;
    const std::string key = core::join_key(path, printable(kind));
    if (kind != "box" && kind != "pole" && kind != "sphere") {
      fail(key, "unknown obstacle '" + printable(kind) + "'; expected box, pole or sphere");
    }
    if (!body.IsMap()) fail(key, "expected a mapping of its settings, for example {center: [x, y, z], ...}");
    if (kind == "box") {
      const auto f = fields<2>(body, key, {"center", "size"});
      const std::string center_key = core::join_key(key, "center");
      const std::string size_key = core::join_key(key, "size");
      return Obstacle::box(vec3(required(f, 0, center_key), center_key),
                           positive_vec3(required(f, 1, size_key), size_key));
    }
    if (kind == "pole") {
      const auto f = fields<3>(body, key, {"base", "radius", "height"});
      const std::string base_key = core::join_key(key, "base");
      const Eigen::Vector3d base = vec3(required(f, 0, base_key), base_key);
      if (base.z() != 0.0) fail(base_key, "poles stand on the ground: z must be 0");
      const double radius = positive(required(f, 1, core::join_key(key, "radius")), core::join_key(key, "radius"));
      const double height = positive(required(f, 2, core::join_key(key, "height")), core::join_key(key, "height"));
      return Obstacle::pole(base.x(), base.y(), radius, height);
    }
    const auto f = fields<2>(body, key, {"center", "radius"});
    const Eigen::Vector3d center = vec3(required(f, 0, core::join_key(key, "center")), core::join_key(key, "center"));
    const double radius = positive(required(f, 1, core::join_key(key, "radius")), core::join_key(key, "radius"));
    return Obstacle::sphere(center, radius);
  }

  World world(const YAML::Node& root) const {
    if (!root.IsMap()) fail("", "a world must be a YAML mapping with start, goal and obstacles");
    const auto f = fields<4>(root, "", {"name", "start", "goal", "obstacles"});
    World w;
    if (f[0] && !f[0]->IsNull()) {
      if (!f[0]->IsScalar()) fail("name", "expected text");
      w.name = f[0]->Scalar();
      if (w.name.size() > kMaxNameLength) fail("name", fmt::format("longer than {} characters", kMaxNameLength));
      for (const char c : w.name) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) fail("name", "must not contain control characters");
      }
    }
    w.start_m = vec3(required(f, 1, "start"), "start");
    w.goal_m = vec3(required(f, 2, "goal"), "goal");
    if (f[3] && !f[3]->IsNull()) {
      const YAML::Node& list = *f[3];
      if (!list.IsSequence()) fail("obstacles", "expected a list of obstacles");
      if (list.size() > kMaxObstacles) fail("obstacles", fmt::format("more than {} obstacles", kMaxObstacles));
      w.obstacles.reserve(list.size());
      for (std::size_t i = 0; i < list.size(); ++i) w.obstacles.push_back(obstacle(list[i], index_key("obstacles", i)));
    }
    return w;
  }

 private:
  std::string origin_;
};

std::string number_text(double v) { return fmt::format("{}", v); }  // shortest text that reads back exactly

std::string vec_text(const Eigen::Vector3d& v) {
  return "[" + number_text(v.x()) + ", " + number_text(v.y()) + ", " + number_text(v.z()) + "]";
}

// A YAML double-quoted scalar: always valid whatever the name holds.
std::string yaml_quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\x{:02x}", u);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

World parse_world_yaml(std::string_view text, std::string_view origin) {
  const Parser parser(origin);
  if (text.size() > kMaxWorldFileBytes) parser.fail("", fmt::format("larger than {} bytes", kMaxWorldFileBytes));
  try {
    YAML::Node root;
    try {
      root = YAML::Load(std::string(text));
    } catch (const YAML::Exception& e) {
      parser.fail("", fmt::format("YAML parse error at line {}: {}", e.mark.line + 1,
                                  core::printable(e.msg, 4 * core::kQuoteMaxBytes)));
    }
    return parser.world(root);
  } catch (const YAML::Exception& e) {
    // Anything yaml-cpp throws while the document is walked (it should not).
    parser.fail("", std::string("malformed YAML: ") + e.what());
  }
}

World load_world(const std::filesystem::path& path) {
  const std::string where = core::printable(path.string());  // a path may hold any byte but /
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError("", where + ": not a readable world file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw ConfigError("", where + ": cannot read (" + ec.message() + ")");
  if (size > kMaxWorldFileBytes) {
    throw ConfigError("", where + fmt::format(": larger than {} bytes", kMaxWorldFileBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("", where + ": cannot open for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError("", where + ": read error");
  World w = parse_world_yaml(text.str(), where);
  if (w.name.empty()) w.name = path.stem().string();
  return w;
}

std::string world_to_yaml(const World& world) {
  std::string out;
  out += "name: " + yaml_quoted(world.name) + "\n";
  out += "start: " + vec_text(world.start_m) + "\n";
  out += "goal: " + vec_text(world.goal_m) + "\n";
  if (world.obstacles.empty()) return out + "obstacles: []\n";
  out += "obstacles:\n";
  for (const Obstacle& o : world.obstacles) {
    switch (o.shape) {
      case Obstacle::Shape::kBox:
        out += "  - box: {center: " + vec_text(o.center_m) + ", size: " + vec_text(2.0 * o.half_extents_m) + "}\n";
        break;
      case Obstacle::Shape::kPole:
        out += "  - pole: {base: " + vec_text(Eigen::Vector3d(o.center_m.x(), o.center_m.y(), 0.0)) +
               ", radius: " + number_text(o.radius_m) + ", height: " + number_text(o.height_m) + "}\n";
        break;
      case Obstacle::Shape::kSphere:
        out += "  - sphere: {center: " + vec_text(o.center_m) + ", radius: " + number_text(o.radius_m) + "}\n";
        break;
    }
  }
  return out;
}

}  // namespace tgboa::world
