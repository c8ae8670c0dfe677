#pragma once
// MAVLink 2 message signing (mavlink.io, "Message Signing"): a frame with
// incompat flag 0x01 carries link id (1 byte), a 48-bit timestamp in 10 us
// units since 2015-01-01T00:00:00Z (little endian) and the first 48 bits of
//   SHA-256(secret_key[32] + header[10, from the 0xFD] + payload + CRC[2] +
//           link_id[1] + timestamp[6]).
// SHA-256 comes from libsodium (crypto_hash_sha256, state on the stack: no
// allocation); signatures are compared in constant time.
//
// The Signer signs what one system sends; the SigningVerifier (a
// SignatureVerifier for the Parser) accepts a signed frame only when its
// signature matches the key and its timestamp is newer than the last one
// accepted from its stream (sysid, compid, link id). A stream seen for the
// first time must not be more than one minute behind the local timestamp
// (the specification's rule against replaying an old capture to a freshly
// started system). The local timestamp is the larger of the clock and the
// newest timestamp accepted, so a system without a set clock still moves
// forward with its peers.
//
// Threads: a Signer is shared by the thread that sends (sign()) and the
// thread that receives (observe(), through the verifier): its timestamp is
// one atomic. A SigningVerifier is used by the parser's thread only; its
// stats() are read by that thread (copy them out under the caller's own
// synchronisation).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tgboa/mavlink/codec.hpp"

namespace tgboa::mavlink {

inline constexpr std::size_t kSecretKeyLength = 32;
using SecretKey = std::array<std::uint8_t, kSecretKeyLength>;

// Seconds from 1970-01-01 to 2015-01-01 (the signing epoch).
inline constexpr std::uint64_t kSigningEpochUnixS = 1420070400;
// One minute in signing units (10 us): how far behind the local timestamp
// the first frame of a new stream may be.
inline constexpr std::uint64_t kNewStreamMaxAge = 6'000'000;
inline constexpr std::uint64_t kTimestampMask = (std::uint64_t{1} << 48) - 1;

// The key out of a key file's bytes (core::read_key_file): false unless
// there are exactly kSecretKeyLength. The bytes are zeroed either way, so
// the only copy left is the one the Signer keeps (and zeroes).
[[nodiscard]] bool take_secret_key(std::vector<std::uint8_t>& bytes, SecretKey& key) noexcept;
// Zeroes a key copy that is done with (a store the compiler may not drop).
void wipe_secret_key(SecretKey& key) noexcept;

// The system clock in signing units (10 us since 2015-01-01); 0 when the
// clock is before 2015 (unset).
[[nodiscard]] std::uint64_t signing_clock_now() noexcept;

// The 48-bit signature of a frame: `frame` holds the header from the 0xFD
// through the CRC (frame_length bytes, the signature not included).
[[nodiscard]] std::array<std::uint8_t, 6> signature48(const SecretKey& key, const std::uint8_t* frame,
                                                      std::size_t frame_length, std::uint8_t link_id,
                                                      std::uint64_t timestamp) noexcept;

class Signer;

// Appends link id, the signer's next timestamp and the signature behind a
// frame of `length` bytes (header with the signed flag set, through the
// CRC); `frame` must have room for kSignatureLength more. Returns
// kSignatureLength. Encoder::frame() calls it for a signing encoder.
std::size_t sign_frame(Signer& signer, std::uint8_t* frame, std::size_t length) noexcept;

class Signer {
 public:
  // clock: the signing-unit clock (signing_clock_now by default; tests give a fixed one).
  using Clock = std::uint64_t (*)() noexcept;
  Signer(const SecretKey& key, std::uint8_t link_id, Clock clock = &signing_clock_now) noexcept;
  // Zeroes the key: a core dump or a reused page after the run shows no secret.
  ~Signer();
  Signer(const Signer&) = delete;
  Signer& operator=(const Signer&) = delete;

  // The next timestamp: max(clock, last + 1), so every frame this signer
  // signs carries a strictly larger one (until the 48-bit end, 2104 or a
  // keyholder's bogus timestamp, where it stays). Any thread.
  [[nodiscard]] std::uint64_t next_timestamp() noexcept;
  // The local timestamp: the larger of the clock and the last timestamp
  // used or observed. Any thread.
  [[nodiscard]] std::uint64_t local_timestamp() const noexcept;
  // An accepted incoming timestamp: the local one moves up to it. Any thread.
  void observe(std::uint64_t timestamp) noexcept;

  [[nodiscard]] const SecretKey& key() const noexcept { return key_; }
  [[nodiscard]] std::uint8_t link_id() const noexcept { return link_id_; }

 private:
  SecretKey key_;
  std::uint8_t link_id_;
  Clock clock_;
  std::atomic<std::uint64_t> last_{0};
};

// What the verifier saw, beyond the parser's own counters.
struct SigningStats {
  std::uint64_t accepted = 0;          // signed frames whose signature and timestamp passed
  std::uint64_t bad_signature = 0;     // signature does not match the key (a forger, or another key)
  std::uint64_t replayed = 0;          // good signature, timestamp not newer than the stream's last
  std::uint64_t stale_new_stream = 0;  // good signature, first of its stream, > 1 minute behind local time
  std::uint64_t streams_full = 0;      // good signature, new stream, the stream table is full: dropped
  std::uint64_t unsigned_accepted = 0; // unsigned frames let through by accept_unsigned (HEARTBEAT, if allowed)
  std::uint64_t unsigned_rejected = 0; // unsigned frames dropped
};

// Verdicts: kBadSignature for a signature that does not match; kReplayed
// for a good signature refused for its timestamp (not newer than its
// stream's last, or a new stream over a minute behind) or for a new stream
// when the table is full (stats() tells the three apart). Streams are never
// forgotten: only a holder of the key can add one.
class SigningVerifier final : public SignatureVerifier {
 public:
  static constexpr std::size_t kMaxStreams = 32;

  // local: the system's own signer, whose timestamp judges new streams and
  // follows accepted ones (the same key is used: one secret per link).
  // accept_unsigned_heartbeat: let unsigned HEARTBEAT frames through (the
  // caller must not believe their mode or arming).
  SigningVerifier(Signer& local, bool accept_unsigned_heartbeat) noexcept;

  [[nodiscard]] SignatureVerdict verify(const Frame& frame) noexcept override;
  [[nodiscard]] bool accept_unsigned(const Frame& frame) noexcept override;

  [[nodiscard]] const SigningStats& stats() const noexcept { return stats_; }

 private:
  struct Stream {
    std::uint8_t sysid = 0;
    std::uint8_t compid = 0;
    std::uint8_t link_id = 0;
    std::uint64_t last_timestamp = 0;
  };
  Signer& local_;
  bool accept_unsigned_heartbeat_;
  std::array<Stream, kMaxStreams> streams_{};
  std::size_t stream_count_ = 0;
  SigningStats stats_;
};

}  // namespace tgboa::mavlink
