// libFuzzer target: arbitrary bytes through the MAVLink 2 stream parser, fed
// in chunks whose sizes the input's first byte chooses, and byte by byte
// through push()/poll() into a second parser. Traps on:
//   - a byte in no ParserStats bucket (bytes == frame_bytes + dropped_bytes +
//     garbage_bytes + pending_bytes() after every chunk), or more held than a
//     frame (pending_bytes() > kMaxFrameLength);
//   - the chunked and the bytewise parser disagreeing (frames or stats): the
//     split must not matter;
//   - a delivered frame that is not a known message, whose lengths exceed
//     the message's or the frame's, or whose decoded value, encoded again,
//     does not give the same payload back and parse to the same message.
// Signed frames go through a verifier that accepts odd link ids, so both
// its answers are reached. Decoding every delivered message runs under UBSan
// in the fuzz build (floats come out finite, infinite or NaN: all valid).
//
// A third parser has the real SigningVerifier (key kFuzzKey, bytes 0..31;
// clock 0, so the first frame of a stream is never stale and later ones are
// judged by what was accepted; unsigned HEARTBEATs allowed), fed in the
// same chunks. The corpus holds frames signed with that key (signed-*), so
// mutations reach the signature, replay and stream-table paths. Traps on a
// delivered signed frame whose signature does not match the key or whose
// timestamp is not newer than its stream's last delivered one, a delivered
// unsigned frame that is not a HEARTBEAT, and on any byte unaccounted for.

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"
#include "tgboa/mavlink/signing.hpp"

namespace {

using namespace tgboa::mavlink;

class OddLinkVerifier : public SignatureVerifier {
 public:
  SignatureVerdict verify(const Frame& frame) noexcept override {
    if (!frame.is_signed || frame.raw_length != kHeaderLength + frame.payload_length + kChecksumLength + kSignatureLength) {
      __builtin_trap();
    }
    if ((frame.signature[0] & 1) != 0) return SignatureVerdict::kAccepted;
    return (frame.signature[0] & 2) != 0 ? SignatureVerdict::kReplayed : SignatureVerdict::kBadSignature;
  }
  // No verifier lets unsigned frames through unless asked; this one does, so
  // the unsigned paths of the other targets' checks stay reached.
  bool accept_unsigned(const Frame& frame) noexcept override {
    if (frame.is_signed) __builtin_trap();
    return true;
  }
};

constexpr SecretKey kFuzzKey = [] {
  SecretKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(i);
  return k;
}();

std::uint64_t zero_clock() noexcept { return 0; }

// What the SigningVerifier's parser delivered must be what it promises.
class SignedChecks {
 public:
  void check(const Frame& f) noexcept {
    if (!f.is_signed) {
      if (!f.is<Heartbeat>()) __builtin_trap();
      return;
    }
    const std::size_t signed_length = f.raw_length - kSignatureLength;
    const std::uint8_t* tail = f.raw.data() + signed_length;
    std::uint64_t t = 0;
    for (int i = 5; i >= 0; --i) t = (t << 8) | tail[1 + i];
    const auto sig = signature48(kFuzzKey, f.raw.data(), signed_length, tail[0], t);
    if (std::memcmp(sig.data(), tail + 7, sig.size()) != 0) __builtin_trap();
    for (std::size_t i = 0; i < count_; ++i) {
      Stream& s = streams_[i];
      if (s.sysid == f.sysid && s.compid == f.compid && s.link == tail[0]) {
        if (t <= s.last) __builtin_trap();
        s.last = t;
        return;
      }
    }
    if (count_ == streams_.size()) __builtin_trap();  // the verifier's table holds no more
    streams_[count_++] = Stream{f.sysid, f.compid, tail[0], t};
  }

 private:
  struct Stream {
    std::uint8_t sysid, compid, link;
    std::uint64_t last;
  };
  std::array<Stream, SigningVerifier::kMaxStreams> streams_{};
  std::size_t count_ = 0;
};

void check_accounting(const Parser& p) {
  const ParserStats& s = p.stats();
  if (s.bytes != s.frame_bytes + s.dropped_bytes + s.garbage_bytes + p.pending_bytes()) __builtin_trap();
  if (p.pending_bytes() > kMaxFrameLength) __builtin_trap();
  if (p.peer_count() > Parser::kMaxPeers) __builtin_trap();
}

template <class M>
void check_message(const Frame& f) {
  const M m = f.as<M>();
  std::array<std::uint8_t, kMaxPayloadLength> again{};
  if (m.encode(again.data()) != M::kMaxLength) __builtin_trap();
  // Decoding and encoding are inverse on the zero-filled payload: every bit
  // of a known message's payload is some field's.
  if (std::memcmp(again.data(), f.payload.data(), M::kMaxLength) != 0) __builtin_trap();
  Encoder enc(f.sysid, f.compid);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::size_t n = enc.encode(m, out);
  // Never longer than what came in (but at least the one byte a sender keeps).
  if (n > kMaxFrameLength || out[1] > (f.payload_length == 0 ? 1 : f.payload_length)) __builtin_trap();
  Parser p;
  int delivered = 0;
  p.feed(out.data(), n, [&](const Frame& g) {
    ++delivered;
    if (!g.is<M>() || g.sysid != f.sysid || g.compid != f.compid) __builtin_trap();
    if (std::memcmp(g.payload.data(), f.payload.data(), kMaxPayloadLength) != 0) __builtin_trap();
  });
  if (delivered != 1) __builtin_trap();
}

void check_frame(const Frame& f) {
  const MessageInfo* info = find_message(f.msgid);
  if (info == nullptr) __builtin_trap();  // unknown ids are dropped, never delivered
  if (f.payload_length > info->max_length || f.payload_length > kMaxPayloadLength) __builtin_trap();
  if (f.raw_length > kMaxFrameLength || f.raw[0] != kMagicV2 || f.raw[1] != f.payload_length) __builtin_trap();
  for (std::size_t i = f.payload_length; i < f.payload.size(); ++i) {
    if (f.payload[i] != 0) __builtin_trap();  // zero-filled
  }
  switch (f.msgid) {
    case Heartbeat::kId: check_message<Heartbeat>(f); break;
    case Attitude::kId: check_message<Attitude>(f); break;
    case LocalPositionNed::kId: check_message<LocalPositionNed>(f); break;
    case SetPositionTargetLocalNed::kId: check_message<SetPositionTargetLocalNed>(f); break;
    case ObstacleDistance::kId: check_message<ObstacleDistance>(f); break;
    case Odometry::kId: check_message<Odometry>(f); break;
    case CommandLong::kId: check_message<CommandLong>(f); break;
    case CommandAck::kId: check_message<CommandAck>(f); break;
    default: __builtin_trap();
  }
}

// A digest of the delivered frames, to compare two parsers without keeping them.
struct Digest {
  std::uint64_t frames = 0;
  std::uint16_t crc = 0xFFFF;
  void add(const Frame& f) {
    ++frames;
    crc = crc16_mcrf4xx(f.raw.data(), f.raw_length, crc);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0 || size > 64 * 1024) return 0;
  // The first byte picks the chunk sizes (1..64, from a small generator), the
  // rest is the stream.
  std::uint32_t state = 0x9E3779B9U ^ data[0];
  const std::uint8_t* stream = data + 1;
  const std::size_t n = size - 1;

  OddLinkVerifier verifier;
  Parser chunked;
  chunked.set_verifier(&verifier);
  Digest chunked_digest;
  Signer local(kFuzzKey, 0, &zero_clock);
  SigningVerifier signing(local, true);
  Parser verified;
  verified.set_verifier(&signing);
  SignedChecks signed_checks;
  std::size_t at = 0;
  while (at < n) {
    state = state * 1664525U + 1013904223U;
    std::size_t chunk = 1 + ((state >> 24) % 64);
    if (chunk > n - at) chunk = n - at;
    chunked.feed(stream + at, chunk, [&](const Frame& f) {
      check_frame(f);
      chunked_digest.add(f);
    });
    verified.feed(stream + at, chunk, [&](const Frame& f) {
      check_frame(f);
      signed_checks.check(f);
    });
    at += chunk;
    check_accounting(chunked);
    check_accounting(verified);
  }
  // The verifier's own counts and the parser's agree.
  const SigningStats& ss = signing.stats();
  const ParserStats& vs = verified.stats();
  if (ss.bad_signature != vs.bad_signature) __builtin_trap();
  if (ss.replayed + ss.stale_new_stream + ss.streams_full != vs.replayed) __builtin_trap();
  if (ss.unsigned_rejected != vs.unsigned_dropped) __builtin_trap();
  if (ss.accepted + ss.unsigned_accepted != vs.frames) __builtin_trap();

  Parser bytewise;
  bytewise.set_verifier(&verifier);
  Digest bytewise_digest;
  for (std::size_t i = 0; i < n; ++i) {
    if (bytewise.push(stream[i])) bytewise_digest.add(bytewise.frame());
    while (bytewise.poll()) bytewise_digest.add(bytewise.frame());
  }
  check_accounting(bytewise);
  if (bytewise_digest.frames != chunked_digest.frames || bytewise_digest.crc != chunked_digest.crc) __builtin_trap();
  if (std::memcmp(&bytewise.stats(), &chunked.stats(), sizeof(ParserStats)) != 0) __builtin_trap();
  if (chunked.stats().frames != chunked_digest.frames) __builtin_trap();
  return 0;
}
