// core::printable and the messages built on it: a message that quotes user
// input is one line of printable ASCII and never empty (the profile fuzzer's
// NUL-in-a-key input: tests/fuzz/corpus/profile/regression-nul-in-key-empty-message.yaml).

#include <gtest/gtest.h>

#include <string>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/printable.hpp"
#include "tgboa/core/yaml_params.hpp"

namespace tgboa::core {
namespace {

using namespace std::string_literals;

bool is_one_printable_line(const std::string& s) {
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) return false;
  }
  return true;
}

TEST(Printable, KeepsPrintableAscii) {
  EXPECT_EQ(printable("vision.min_object_area_px"), "vision.min_object_area_px");
  EXPECT_EQ(printable(" ~!'\"[]{}"), " ~!'\"[]{}");
  EXPECT_EQ(printable(""), "");
}

TEST(Printable, EscapesNulControlAndHighBytes) {
  EXPECT_EQ(printable("\0\0\0c"s), "\\x00\\x00\\x00c");
  EXPECT_EQ(printable("a\nb\rc\td"), "a\\nb\\rc\\td");
  EXPECT_EQ(printable("\x01\x1b[31m\x1f"), "\\x01\\x1b[31m\\x1f");
  EXPECT_EQ(printable("\x7f\x80\xff"), "\\x7f\\x80\\xff");
  EXPECT_EQ(printable("caf\xc3\xa9"), "caf\\xc3\\xa9");  // UTF-8 shown as its bytes
}

TEST(Printable, IsItsOwnEscape) {
  const std::string once = printable("a\\b\0\n\xfe"s);
  EXPECT_EQ(once, "a\\b\\x00\\n\\xfe");
  EXPECT_EQ(printable(once), once);  // escaping at the throw and again at the print changes nothing
}

TEST(Printable, EveryByteGivesPrintableText) {
  for (int b = 0; b < 256; ++b) {
    const std::string out = printable(std::string(1, static_cast<char>(b)));
    EXPECT_FALSE(out.empty()) << b;
    EXPECT_TRUE(is_one_printable_line(out)) << b;
  }
}

TEST(Printable, BoundsTheInputItQuotes) {
  EXPECT_EQ(printable("abcdef", 3), "abc...");
  EXPECT_EQ(printable("abc", 3), "abc");
  EXPECT_EQ(printable("\n\n\n\n", 2), "\\n\\n...");  // counts input bytes, never cuts an escape
  EXPECT_EQ(printable(std::string(1000, 'k'), kQuoteMaxBytes).size(), kQuoteMaxBytes + 3);
}

TEST(ConfigErrorMessage, EscapesKeyAndMessageAndIsNeverEmpty) {
  const ConfigError e("\0k"s, "bad\nvalue");
  EXPECT_EQ(std::string(e.what()), "\\x00k: bad\\nvalue");
  EXPECT_EQ(e.key(), "\\x00k");
  EXPECT_EQ(std::string(ConfigError("", "").what()), "invalid setting");
  EXPECT_EQ(std::string(ConfigError("camera.fx_px", "").what()), "camera.fx_px: invalid setting");
  EXPECT_EQ(std::string(ConfigError("camera.fx_px", "must be positive").what()), "camera.fx_px: must be positive");
  EXPECT_EQ(ConfigError("camera.fx_px", "x").key(), "camera.fx_px");
}

struct Section {
  double gain = 1.0;
  template <class V>
  void visit(V& v) {
    v.real("gain", gain, {0.0, 10.0}, "", "a gain");
  }
};

struct Tiny {
  int count = 1;
  Section render;
  template <class V>
  void visit(V& v) {
    v.integer("count", count, {0, 10}, "", "a count");
    v.section("render", render, "a section");
  }
  void validate() const {}
};

std::string rejection(const std::string& yaml, const std::string& origin = "t.yaml") {
  Tiny t;
  try {
    read_yaml_text(yaml, t, origin);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<accepted>";
}

TEST(ConfigErrorMessage, YamlReaderQuotesInputPrintably) {
  // The fuzzer's input: a NUL-led key once made the whole message "" (what() stops at the NUL).
  const std::string nul_key = rejection("render:\n'\0\0\0c\n"s);
  EXPECT_NE(nul_key.find("\\x00\\x00\\x00c"), std::string::npos) << nul_key;
  EXPECT_NE(nul_key.find("unknown key"), std::string::npos) << nul_key;
  for (const std::string& yaml : {"count: \"1\\0\"\n"s, "count: \"\\x1b[2J\"\n"s, "\"a\\nb\": 1\n"s,
                                  "\"\": 1\n"s, "\"\\xff\\xfe\": 1\n"s, "count: [\n"s, "\0"s}) {
    const std::string what = rejection(yaml);
    EXPECT_FALSE(what.empty()) << yaml;
    EXPECT_NE(what, "<accepted>") << yaml;
    EXPECT_TRUE(is_one_printable_line(what)) << what;
  }
  EXPECT_NE(rejection("\"\": 1\n").find("\"\": unknown key"), std::string::npos);  // an empty key is still named
  EXPECT_EQ(rejection("count: x\n", "dir/\nname.yaml"), "count: 'x' is not an integer");
  EXPECT_TRUE(is_one_printable_line(rejection("[1, 2]\n", "dir/\nname\x01.yaml")));
  EXPECT_NE(rejection("[1, 2]\n", "dir/\nname.yaml").find("dir/\\nname.yaml"), std::string::npos);
  const std::string long_key = rejection(std::string(5000, 'q') + ": 1\n");
  EXPECT_LT(long_key.size(), 100u) << long_key;  // a quoted word is bounded
}

TEST(ConfigErrorMessage, UnreadableFileNamesThePathPrintably) {
  try {
    (void)read_text_file("/nonexistent/dir\n\x01/profile.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir\\n\\x01/profile.yaml: cannot open for reading");
  }
}

}  // namespace
}  // namespace tgboa::core
