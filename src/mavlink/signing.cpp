#include "tgboa/mavlink/signing.hpp"

#include <sodium.h>

#include <algorithm>
#include <chrono>
#include <cstring>

namespace tgboa::mavlink {

namespace {

void put_u48(std::uint8_t* out, std::uint64_t v) noexcept {
  for (int i = 0; i < 6; ++i) out[i] = static_cast<std::uint8_t>(v >> (8 * i));
}

std::uint64_t get_u48(const std::uint8_t* in) noexcept {
  std::uint64_t v = 0;
  for (int i = 5; i >= 0; --i) v = (v << 8) | in[i];
  return v;
}

}  // namespace

bool take_secret_key(std::vector<std::uint8_t>& bytes, SecretKey& key) noexcept {
  const bool ok = bytes.size() == key.size();
  if (ok) std::memcpy(key.data(), bytes.data(), key.size());
  if (!bytes.empty()) sodium_memzero(bytes.data(), bytes.size());
  return ok;
}

void wipe_secret_key(SecretKey& key) noexcept { sodium_memzero(key.data(), key.size()); }

std::uint64_t signing_clock_now() noexcept {
  const auto since_unix = std::chrono::system_clock::now().time_since_epoch();
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(since_unix).count();
  const std::int64_t epoch_us = static_cast<std::int64_t>(kSigningEpochUnixS) * 1'000'000;
  if (us <= epoch_us) return 0;
  return (static_cast<std::uint64_t>(us - epoch_us) / 10) & kTimestampMask;
}

std::array<std::uint8_t, 6> signature48(const SecretKey& key, const std::uint8_t* frame, std::size_t frame_length,
                                        std::uint8_t link_id, std::uint64_t timestamp) noexcept {
  // libsodium wants sodium_init() before any other call; once per process
  // (a magic static, so any thread may be first). It cannot fail where
  // SHA-256 is concerned (-1 only when no entropy source exists, which the
  // hash does not use).
  [[maybe_unused]] static const int sodium_ready = sodium_init();
  std::uint8_t tail[7];
  tail[0] = link_id;
  put_u48(tail + 1, timestamp);
  crypto_hash_sha256_state state;
  crypto_hash_sha256_init(&state);
  crypto_hash_sha256_update(&state, key.data(), key.size());
  crypto_hash_sha256_update(&state, frame, frame_length);
  crypto_hash_sha256_update(&state, tail, sizeof tail);
  std::uint8_t digest[crypto_hash_sha256_BYTES];
  crypto_hash_sha256_final(&state, digest);
  std::array<std::uint8_t, 6> out{};
  std::memcpy(out.data(), digest, out.size());
  // The state holds the key's compression; the digest's other 208 bits are
  // never sent, so neither outlives the call on the stack.
  sodium_memzero(&state, sizeof state);
  sodium_memzero(digest, sizeof digest);
  return out;
}

std::size_t sign_frame(Signer& signer, std::uint8_t* frame, std::size_t length) noexcept {
  const std::uint64_t timestamp = signer.next_timestamp();
  const auto sig = signature48(signer.key(), frame, length, signer.link_id(), timestamp);
  frame[length] = signer.link_id();
  put_u48(frame + length + 1, timestamp);
  std::memcpy(frame + length + 7, sig.data(), sig.size());
  return kSignatureLength;
}

Signer::Signer(const SecretKey& key, std::uint8_t link_id, Clock clock) noexcept
    : key_(key), link_id_(link_id), clock_(clock) {}

Signer::~Signer() { sodium_memzero(key_.data(), key_.size()); }

std::uint64_t Signer::next_timestamp() noexcept {
  const std::uint64_t now = clock_();
  std::uint64_t last = last_.load(std::memory_order_relaxed);
  std::uint64_t next = 0;
  do {
    // At the 48-bit end (a peer holding the key pushed the local time there)
    // it stays at the end rather than wrap to 0: a wrapped timestamp would
    // read as the oldest possible and mislead every check downstream.
    next = now > last ? now : std::min(last + 1, kTimestampMask);
  } while (!last_.compare_exchange_weak(last, next, std::memory_order_relaxed));
  return next;
}

std::uint64_t Signer::local_timestamp() const noexcept {
  const std::uint64_t now = clock_();
  const std::uint64_t last = last_.load(std::memory_order_relaxed);
  return now > last ? now : last;
}

void Signer::observe(std::uint64_t timestamp) noexcept {
  std::uint64_t last = last_.load(std::memory_order_relaxed);
  while (timestamp > last && !last_.compare_exchange_weak(last, timestamp, std::memory_order_relaxed)) {
  }
}

SigningVerifier::SigningVerifier(Signer& local, bool accept_unsigned_heartbeat) noexcept
    : local_(local), accept_unsigned_heartbeat_(accept_unsigned_heartbeat) {}

SignatureVerdict SigningVerifier::verify(const Frame& frame) noexcept {
  if (frame.raw_length < kHeaderLength + kChecksumLength + kSignatureLength) {
    ++stats_.bad_signature;
    return SignatureVerdict::kBadSignature;
  }
  const std::size_t signed_length = frame.raw_length - kSignatureLength;
  const std::uint8_t* tail = frame.raw.data() + signed_length;
  const std::uint8_t link_id = tail[0];
  const std::uint64_t timestamp = get_u48(tail + 1);
  const auto expected = signature48(local_.key(), frame.raw.data(), signed_length, link_id, timestamp);
  // Constant time: how many leading bytes matched must not leak.
  if (sodium_memcmp(expected.data(), tail + 7, expected.size()) != 0) {
    ++stats_.bad_signature;
    return SignatureVerdict::kBadSignature;
  }
  Stream* stream = nullptr;
  for (std::size_t i = 0; i < stream_count_; ++i) {
    Stream& s = streams_[i];
    if (s.sysid == frame.sysid && s.compid == frame.compid && s.link_id == link_id) {
      stream = &s;
      break;
    }
  }
  if (stream != nullptr) {
    if (timestamp <= stream->last_timestamp) {
      ++stats_.replayed;
      return SignatureVerdict::kReplayed;
    }
  } else {
    const std::uint64_t local = local_.local_timestamp();
    if (local > kNewStreamMaxAge && timestamp < local - kNewStreamMaxAge) {
      ++stats_.stale_new_stream;
      return SignatureVerdict::kReplayed;
    }
    if (stream_count_ == streams_.size()) {
      ++stats_.streams_full;
      return SignatureVerdict::kReplayed;
    }
    stream = &streams_[stream_count_++];
    stream->sysid = frame.sysid;
    stream->compid = frame.compid;
    stream->link_id = link_id;
  }
  stream->last_timestamp = timestamp;
  local_.observe(timestamp);
  ++stats_.accepted;
  return SignatureVerdict::kAccepted;
}

bool SigningVerifier::accept_unsigned(const Frame& frame) noexcept {
  if (accept_unsigned_heartbeat_ && frame.is<Heartbeat>()) {
    ++stats_.unsigned_accepted;
    return true;
  }
  ++stats_.unsigned_rejected;
  return false;
}

}  // namespace tgboa::mavlink
