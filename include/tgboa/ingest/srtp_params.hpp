#pragma once
// SRTP (RFC 3711) settings shared by the receiver (IngestParams) and the
// sender (RtpSenderParams): GStreamer's srtpdec/srtpenc with one master key
// and salt read from a key file (core::read_key_file: owner-only mode,
// hex or raw). An empty key file means plain RTP, as before. docs/security.md
// explains the threat model and each suite.
#include <array>
#include <cstddef>
#include <string>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/params.hpp"

namespace tgboa::ingest {

// The cipher suites srtpdec/srtpenc offer (their "srtp-cipher" nicks). GCM
// is an AEAD: it authenticates by itself, so its auth must be null.
enum class SrtpCipher { kAes128Icm, kAes256Icm, kAes128Gcm, kAes256Gcm };
inline constexpr std::array<core::Choice<SrtpCipher>, 4> kSrtpCipherChoices{{
    {"aes-128-icm", SrtpCipher::kAes128Icm},
    {"aes-256-icm", SrtpCipher::kAes256Icm},
    {"aes-128-gcm", SrtpCipher::kAes128Gcm},
    {"aes-256-gcm", SrtpCipher::kAes256Gcm},
}};

// The authentication of an ICM suite ("srtp-auth" nicks). null is only
// for GCM (which authenticates itself); an ICM suite without auth would
// accept any packet, so it is refused.
enum class SrtpAuth { kHmacSha1_80, kHmacSha1_32, kNull };
inline constexpr std::array<core::Choice<SrtpAuth>, 3> kSrtpAuthChoices{{
    {"hmac-sha1-80", SrtpAuth::kHmacSha1_80},
    {"hmac-sha1-32", SrtpAuth::kHmacSha1_32},
    {"null", SrtpAuth::kNull},
}};

// Master key + master salt bytes of a suite (RFC 3711 / RFC 7714): the key
// file holds exactly this many bytes.
[[nodiscard]] constexpr std::size_t srtp_master_length_bytes(SrtpCipher cipher) noexcept {
  switch (cipher) {
    case SrtpCipher::kAes128Icm: return 16 + 14;
    case SrtpCipher::kAes256Icm: return 32 + 14;
    case SrtpCipher::kAes128Gcm: return 16 + 12;
    case SrtpCipher::kAes256Gcm: return 32 + 12;
  }
  return 0;
}

[[nodiscard]] constexpr bool srtp_is_gcm(SrtpCipher cipher) noexcept {
  return cipher == SrtpCipher::kAes128Gcm || cipher == SrtpCipher::kAes256Gcm;
}

// Checks the cipher/auth pair; `section` names the profile section in the
// error ("ingest" or "sender").
inline void validate_srtp(const std::string& section, SrtpCipher cipher, SrtpAuth auth) {
  if (srtp_is_gcm(cipher) && auth != SrtpAuth::kNull) {
    throw core::ConfigError(section + ".srtp_auth", "must be null with a GCM cipher (GCM authenticates itself)");
  }
  if (!srtp_is_gcm(cipher) && auth == SrtpAuth::kNull) {
    throw core::ConfigError(section + ".srtp_auth", "null is only for GCM; an ICM cipher without authentication "
                                                    "would accept forged packets");
  }
}

}  // namespace tgboa::ingest
