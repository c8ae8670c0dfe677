#pragma once
// Secret key files (the SRTP master key + salt, the MAVLink 2 signing
// secret). A key file holds exactly the key's bytes, raw, or as hex digits
// (whitespace and a trailing newline allowed, upper or lower case), and is
// readable by its owner only: a file any group or other user may read,
// write or execute is refused, as ssh refuses such a private key, because a
// key others can read authenticates nobody.
//
// Threads: any; start-up code only (reads a file, may allocate).
// Errors: core::ConfigError naming `setting` (the profile key or the flag),
// one line, never the key's bytes.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tgboa::core {

// The key of `length_bytes` bytes from `path`. Refuses a missing or
// non-regular file, group/other permission bits, and content that is
// neither exactly length_bytes raw bytes nor 2 x length_bytes hex digits.
[[nodiscard]] std::vector<std::uint8_t> read_key_file(const std::string& path, std::size_t length_bytes,
                                                      const std::string& setting);

// Writes length_bytes fresh random bytes (getrandom(2), the kernel's CSPRNG)
// as one line of lower-case hex to `path`, created with mode 0600 (never
// widened by the umask). Refuses to replace an existing file unless
// `overwrite`; an existing file is then replaced by rename, so no reader sees
// it half written. Throws core::ConfigError.
void write_key_file(const std::string& path, std::size_t length_bytes, bool overwrite, const std::string& setting);

// Lower-case hex of bytes (for tools and tests; never printed by tgboa).
[[nodiscard]] std::string to_hex(const std::uint8_t* data, std::size_t n);

}  // namespace tgboa::core
