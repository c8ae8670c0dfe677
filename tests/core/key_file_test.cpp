#include "tgboa/core/key_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "tgboa/core/config_error.hpp"

namespace tgboa::core {
namespace {

namespace fs = std::filesystem;

class KeyFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tgboa_key_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& name, const std::string& content, mode_t mode) const {
    const std::string path = (dir_ / name).string();
    {
      std::ofstream out(path, std::ios::binary);
      out << content;
    }
    EXPECT_EQ(::chmod(path.c_str(), mode), 0);
    return path;
  }

  static std::string error_of(const std::string& path, std::size_t n) {
    try {
      (void)read_key_file(path, n, "test.key");
    } catch (const ConfigError& e) {
      return e.what();
    }
    return {};
  }

  fs::path dir_;
};

TEST_F(KeyFile, ReadsHexWithWhitespaceInEitherCase) {
  const std::string path = write("k", "  00112233445566778899AABBCCddeeff\n", 0600);
  const auto key = read_key_file(path, 16, "test.key");
  ASSERT_EQ(key.size(), 16U);
  for (std::size_t i = 0; i < key.size(); ++i) EXPECT_EQ(key[i], static_cast<std::uint8_t>(i * 0x11)) << i;
}

TEST_F(KeyFile, ReadsRawBytesOfExactlyTheKeyLength) {
  std::string raw;
  for (int i = 0; i < 30; ++i) raw.push_back(static_cast<char>(255 - i));
  const auto key = read_key_file(write("k", raw, 0400), 30, "test.key");
  ASSERT_EQ(key.size(), 30U);
  for (std::size_t i = 0; i < key.size(); ++i) EXPECT_EQ(key[i], 255 - i);
}

TEST_F(KeyFile, RefusesAKeyOthersCanReachWithTheModeInOneLine) {
  const std::string hex(60, 'a');
  for (const mode_t mode : {0644, 0640, 0604, 0620, 0602, 0610, 0601, 0666}) {
    const std::string err = error_of(write("k" + std::to_string(mode), hex, mode), 30);
    EXPECT_NE(err.find("test.key"), std::string::npos) << err;
    EXPECT_NE(err.find("chmod 600"), std::string::npos) << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
  EXPECT_EQ(error_of(write("ok", hex, 0600), 30), "");
}

TEST_F(KeyFile, RefusesWrongLengthsBadDigitsDirectoriesAndMissingFiles) {
  EXPECT_NE(error_of(write("short", std::string(58, 'a'), 0600), 30).find("58 hex digits"), std::string::npos);
  EXPECT_NE(error_of(write("long", std::string(62, 'a'), 0600), 30).find("62 hex digits"), std::string::npos);
  EXPECT_NE(error_of(write("odd", std::string(59, 'a'), 0600), 30).find("hex digits"), std::string::npos);
  EXPECT_NE(error_of(write("bad", std::string(58, 'a') + "zz", 0600), 30).find("non-hex"), std::string::npos);
  // Spaces may separate bytes, not split one.
  EXPECT_EQ(error_of(write("spaced", std::string(30, 'a') + " " + std::string(30, 'a'), 0600), 30), "");
  EXPECT_NE(error_of(write("split", std::string(31, 'a') + " " + std::string(29, 'a'), 0600), 30), "");
  EXPECT_NE(error_of(write("huge", std::string(100000, 'a'), 0600), 30).find("bytes is not a key"),
            std::string::npos);
  EXPECT_NE(error_of((dir_ / "missing").string(), 30).find("No such file"), std::string::npos);
  EXPECT_NE(error_of(dir_.string(), 30), "");
  EXPECT_NE(error_of("", 30), "");
}

TEST_F(KeyFile, AnErrorNeverShowsTheKey) {
  const std::string secret = "0123456789abcdef0123456789abcdef0123456789abcdef0123456789ab";
  const std::string err = error_of(write("k", secret, 0644), 30);
  EXPECT_EQ(err.find(secret.substr(0, 8)), std::string::npos) << err;
}

TEST_F(KeyFile, WritesFreshKeysReadableByTheOwnerOnly) {
  const mode_t old_umask = ::umask(0);  // a permissive umask must not widen the file
  const std::string a = (dir_ / "a.key").string();
  const std::string b = (dir_ / "b.key").string();
  write_key_file(a, 32, false, "keygen");
  write_key_file(b, 32, false, "keygen");
  ::umask(old_umask);
  struct stat st {};
  ASSERT_EQ(::stat(a.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  const auto ka = read_key_file(a, 32, "k");
  const auto kb = read_key_file(b, 32, "k");
  EXPECT_NE(ka, kb);
  // 64 hex digits and a newline, nothing else.
  EXPECT_EQ(fs::file_size(a), 65U);
  // 32 random bytes are not all one value.
  EXPECT_GT(std::set<std::uint8_t>(ka.begin(), ka.end()).size(), 4U);
  EXPECT_EQ(to_hex(ka.data(), 2).size(), 4U);
}

TEST_F(KeyFile, RefusesToReplaceAKeyUnlessForced) {
  const std::string a = (dir_ / "a.key").string();
  write_key_file(a, 30, false, "keygen");
  const auto first = read_key_file(a, 30, "k");
  EXPECT_THROW(write_key_file(a, 30, false, "keygen"), ConfigError);
  EXPECT_EQ(read_key_file(a, 30, "k"), first);
  write_key_file(a, 30, true, "keygen");
  EXPECT_NE(read_key_file(a, 30, "k"), first);
  // No temporary file is left beside it.
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1U);
}

TEST(Hex, IsLowerCaseTwoDigitsPerByte) {
  const std::uint8_t bytes[] = {0x00, 0x0f, 0xa5, 0xff};
  EXPECT_EQ(to_hex(bytes, 4), "000fa5ff");
}

}  // namespace
}  // namespace tgboa::core
