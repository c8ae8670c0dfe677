#include <gtest/gtest.h>

#include "tgboa/core/param_docs.hpp"
#include "tgboa/core/yaml_params.hpp"

namespace tgboa::core {
namespace {

enum class Mode { kA, kB };
constexpr std::array<Choice<Mode>, 2> kModes{{{"a", Mode::kA}, {"b", Mode::kB}}};

struct Inner {
  double gain = 1.5;
  template <class V>
  void visit(V& v) {
    v.real("gain", gain, {0.0, 10.0}, "1/s", "a gain");
  }
};

struct Sample {
  int count = 3;
  double speed_m_s = 2.0;
  double cx_px = 7.0;
  bool enabled = false;
  Mode mode = Mode::kA;
  Vec3Param dir{1.0, 0.0, 0.0};
  Inner inner;
  template <class V>
  void visit(V& v) {
    v.integer("count", count, {1, 10}, "", "a count");
    v.real("speed_m_s", speed_m_s, {0.0, 5.0}, "m/s", "a speed");
    v.real_or_auto("cx_px", cx_px, {-100.0, 100.0}, "px", "a centre");
    v.flag("enabled", enabled, "a flag");
    v.choice("mode", mode, kModes, "a mode");
    v.vec3("dir", dir, {-1.0, 1.0}, "", "a direction");
    v.section("inner", inner, "nested");
  }
  void validate() const {}
};

TEST(YamlParams, KeepsDefaultsWhenEmpty) {
  Sample s;
  read_yaml_text("", s);
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.inner.gain, 1.5);
}

TEST(YamlParams, ReadsEveryKind) {
  Sample s;
  read_yaml_text("count: 7\nspeed_m_s: 4.5\ncx_px: auto\nenabled: true\nmode: b\ndir: [0, 1, 0]\ninner:\n  gain: 2\n", s);
  EXPECT_EQ(s.count, 7);
  EXPECT_DOUBLE_EQ(s.speed_m_s, 4.5);
  EXPECT_TRUE(std::isnan(s.cx_px));
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.mode, Mode::kB);
  EXPECT_DOUBLE_EQ(s.dir[1], 1.0);
  EXPECT_DOUBLE_EQ(s.inner.gain, 2.0);
}

void expect_error(const std::string& yaml, const std::string& key, const std::string& fragment) {
  Sample s;
  try {
    read_yaml_text(yaml, s);
    FAIL() << "accepted: " << yaml;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "error must be one line: " << e.what();
  }
}

TEST(YamlParams, RejectsWithTheKeyNamed) {
  expect_error("count: 11\n", "count", "out of range");
  expect_error("count: 2.5\n", "count", "not an integer");
  expect_error("speed_m_s: fast\n", "speed_m_s", "not a number");
  expect_error("speed_m_s: .nan\n", "speed_m_s", "finite");
  expect_error("mode: c\n", "mode", "not one of: a, b");
  expect_error("dir: [1, 2]\n", "dir", "three numbers");
  expect_error("enabled: maybe\n", "enabled", "true or false");
  expect_error("colour: red\n", "colour", "unknown key");
  expect_error("inner:\n  gian: 1\n", "inner.gian", "unknown key");
  expect_error("inner: 3\n", "inner", "mapping");
  expect_error("inner:\n  gain: -1\n", "inner.gain", "out of range");
}

TEST(YamlParams, RejectsBrokenYamlWithLine) {
  Sample s;
  try {
    read_yaml_text("count: [1,\n", s, "x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("x.yaml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("line"), std::string::npos);
  }
  EXPECT_THROW(read_yaml_text("- 1\n- 2\n", s), ConfigError);
  EXPECT_THROW(read_yaml_file("/nonexistent/profile.yaml", s), ConfigError);
}

TEST(ParamDocs, MarkdownListsEveryKeyWithDefault) {
  MarkdownParamWriter w;
  Sample s;
  s.visit(w);
  const std::string md = w.markdown();
  for (const char* key : {"`count`", "`speed_m_s`", "`cx_px`", "`enabled`", "`mode`", "`dir`", "`gain`", "m/s"}) {
    EXPECT_NE(md.find(key), std::string::npos) << key << "\n" << md;
  }
}

TEST(ParamDocs, JsonRoundTripsThroughYaml) {
  Sample a;
  read_yaml_text("count: 9\nmode: b\ninner:\n  gain: 3\n", a);
  const std::string dumped = params_to_json(a).dump();
  Sample b;
  read_yaml_text(dumped, b);  // JSON is YAML
  EXPECT_EQ(b.count, 9);
  EXPECT_EQ(b.mode, Mode::kB);
  EXPECT_DOUBLE_EQ(b.inner.gain, 3.0);
}

}  // namespace
}  // namespace tgboa::core
