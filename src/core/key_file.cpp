#include "tgboa/core/key_file.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string_view>

#include "tgboa/core/config_error.hpp"

namespace tgboa::core {

namespace {

// Closes a descriptor on every path out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string mode_text(mode_t mode) {
  char text[8];
  std::snprintf(text, sizeof text, "%04o", static_cast<unsigned>(mode & 07777));
  return text;
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

}  // namespace

std::vector<std::uint8_t> read_key_file(const std::string& path, std::size_t length_bytes,
                                        const std::string& setting) {
  if (path.empty()) throw ConfigError(setting, "no key file given");
  Fd file;
  // O_NOFOLLOW is not used: a key linked from a secrets directory is
  // common; the mode checked is the target's, the file actually read.
  file.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY);
  if (file.fd < 0) throw ConfigError(setting, path + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) throw ConfigError(setting, path + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw ConfigError(setting, path + ": not a regular file");
  if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0) {
    throw ConfigError(setting, path + ": mode " + mode_text(st.st_mode) +
                                   " lets group or others at the key; make it readable by its owner only "
                                   "(chmod 600 " + path + ")");
  }
  // A key file is a line of hex at most; anything much larger is not one.
  const std::size_t limit = 4 * length_bytes + 64;
  if (static_cast<std::uint64_t>(st.st_size) > limit) {
    throw ConfigError(setting, path + ": " + std::to_string(st.st_size) + " bytes is not a key of " +
                                   std::to_string(length_bytes) + " bytes (raw) or " +
                                   std::to_string(2 * length_bytes) + " hex digits");
  }
  std::string content(limit + 1, '\0');
  std::size_t got = 0;
  while (got < content.size()) {
    const ssize_t n = ::read(file.fd, content.data() + got, content.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ConfigError(setting, path + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  content.resize(got);
  std::vector<std::uint8_t> key;
  if (content.size() == length_bytes) {
    key.assign(content.begin(), content.end());
  } else {
    key.reserve(length_bytes);
    int high = -1;
    for (const char c : content) {
      if (is_space(c)) {
        if (high >= 0) break;  // a space inside a byte: reported below as the wrong count
        continue;
      }
      const int v = hex_value(c);
      if (v < 0) {
        throw ConfigError(setting, path + ": neither " + std::to_string(length_bytes) + " raw bytes nor " +
                                       std::to_string(2 * length_bytes) + " hex digits (found a non-hex character)");
      }
      if (high < 0) {
        high = v;
      } else {
        key.push_back(static_cast<std::uint8_t>(high * 16 + v));
        high = -1;
      }
    }
    if (high >= 0 || key.size() != length_bytes) {
      throw ConfigError(setting, path + ": holds " + std::to_string(key.size() * 2 + (high >= 0 ? 1 : 0)) +
                                     " hex digits; a key of " + std::to_string(length_bytes) + " bytes is " +
                                     std::to_string(2 * length_bytes));
    }
  }
  std::memset(content.data(), 0, content.size());
  return key;
}

void write_key_file(const std::string& path, std::size_t length_bytes, bool overwrite, const std::string& setting) {
  if (path.empty()) throw ConfigError(setting, "no key file given");
  if (length_bytes == 0 || length_bytes > 1024) throw ConfigError(setting, "bad key length");
  struct stat st {};
  if (!overwrite && ::lstat(path.c_str(), &st) == 0) {
    throw ConfigError(setting, path + ": exists; refusing to replace a key (use --force)");
  }
  std::vector<std::uint8_t> key(length_bytes);
  std::size_t got = 0;
  while (got < key.size()) {
    const ssize_t n = ::getrandom(key.data() + got, key.size() - got, 0);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw ConfigError(setting, std::string("getrandom: ") + std::strerror(errno));
    }
    got += static_cast<std::size_t>(n);
  }
  std::string text = to_hex(key.data(), key.size()) + "\n";
  std::memset(key.data(), 0, key.size());
  // Written beside the target and renamed over it: the file has mode 0600
  // from its creation (fchmod undoes any umask), and a reader sees the old
  // key or the new one, never part of one.
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    Fd file;
    file.fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, 0600);
    if (file.fd < 0) throw ConfigError(setting, tmp + ": " + std::strerror(errno));
    const auto fail = [&](const char* what) {
      const std::string why = std::strerror(errno);
      ::unlink(tmp.c_str());
      return ConfigError(setting, path + ": " + what + ": " + why);
    };
    if (::fchmod(file.fd, 0600) != 0) throw fail("chmod");
    std::size_t put = 0;
    while (put < text.size()) {
      const ssize_t n = ::write(file.fd, text.data() + put, text.size() - put);
      if (n < 0) {
        if (errno == EINTR) continue;
        throw fail("write");
      }
      put += static_cast<std::size_t>(n);
    }
    if (::fsync(file.fd) != 0) throw fail("fsync");
  }
  std::memset(text.data(), 0, text.size());
  if (!overwrite && ::lstat(path.c_str(), &st) == 0) {
    ::unlink(tmp.c_str());
    throw ConfigError(setting, path + ": exists; refusing to replace a key (use --force)");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw ConfigError(setting, path + ": " + why);
  }
}

std::string to_hex(const std::uint8_t* data, std::size_t n) {
  static constexpr std::string_view kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    out.push_back(kDigits[data[i] >> 4]);
    out.push_back(kDigits[data[i] & 0x0f]);
  }
  return out;
}

}  // namespace tgboa::core
