#pragma once
// MAVLink 2 framing: the encoder (one per sending system/component, which
// owns the sequence number) and the stream parser (one per link). No
// threads, no allocation after construction, no exceptions on input.
//
// Wire format (MAVLink 2, unsigned): 0xFD, len, incompat_flags,
// compat_flags, seq, sysid, compid, msgid (24 bits, little endian), payload
// (len bytes, trailing zeros truncated by the sender), CRC-16/MCRF4XX over
// bytes 1.. of the header and the payload, then accumulated with the
// message's CRC_EXTRA (low byte first on the wire). A signed frame
// (incompat flag 0x01) carries 13 more bytes: link id, 48-bit timestamp,
// 48-bit signature.
//
// Threading: an Encoder or a Parser is used by one thread at a time.
#include <array>
#include <cstddef>
#include <cstdint>

#include "tgboa/mavlink/messages.hpp"

namespace tgboa::mavlink {

class Signer;  // signing.hpp

inline constexpr std::uint8_t kMagicV2 = 0xFD;
inline constexpr std::uint8_t kMagicV1 = 0xFE;
inline constexpr std::size_t kHeaderLength = 10;  // magic .. msgid
inline constexpr std::size_t kChecksumLength = 2;
inline constexpr std::size_t kSignatureLength = 13;
inline constexpr std::size_t kMaxPayloadLength = 255;
inline constexpr std::size_t kMaxFrameLength = kHeaderLength + kMaxPayloadLength + kChecksumLength + kSignatureLength;
inline constexpr std::uint8_t kIncompatSigned = 0x01;

// CRC-16/MCRF4XX (the X.25 polynomial 0x1021 reflected, init 0xFFFF, no
// final xor), as MAVLink's crc_accumulate.
[[nodiscard]] std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) noexcept;
[[nodiscard]] std::uint16_t crc16_mcrf4xx(const std::uint8_t* data, std::size_t n,
                                          std::uint16_t crc = 0xFFFF) noexcept;

// One received frame, payload zero-filled past payload_length to all of
// kMaxPayloadLength (so past the message's max_length too). Only frames of
// ids this codec knows are delivered.
struct Frame {
  std::uint8_t incompat_flags = 0;
  std::uint8_t compat_flags = 0;
  std::uint8_t seq = 0;
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint32_t msgid = 0;
  std::uint8_t payload_length = 0;  // as received (after the sender's truncation)
  std::array<std::uint8_t, kMaxPayloadLength> payload{};
  bool is_signed = false;
  std::array<std::uint8_t, kSignatureLength> signature{};  // when is_signed
  // The frame's bytes as received (header to checksum or signature), for
  // signature verification and relaying.
  std::array<std::uint8_t, kMaxFrameLength> raw{};
  std::size_t raw_length = 0;

  template <class M>
  [[nodiscard]] bool is() const noexcept { return msgid == M::kId; }
  // Decodes the payload as M; call only when is<M>().
  template <class M>
  [[nodiscard]] M as() const noexcept { return M::decode(payload.data()); }
};

// Builds frames from one system/component; owns its sequence number.
class Encoder {
 public:
  Encoder(std::uint8_t sysid, std::uint8_t compid) noexcept : sysid_(sysid), compid_(compid) {}

  // Encodes m as an unsigned MAVLink 2 frame into out (trailing payload zeros
  // truncated, at least one payload byte kept), returns the frame's length.
  template <class M>
  std::size_t encode(const M& m, std::array<std::uint8_t, kMaxFrameLength>& out) noexcept {
    std::array<std::uint8_t, kMaxPayloadLength> payload{};
    const std::size_t n = m.encode(payload.data());
    return frame(M::kId, M::kCrcExtra, payload.data(), n, out);
  }

  // The framing itself, for any message id (tests encode unknown ids with it).
  std::size_t frame(std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                    std::size_t payload_length, std::array<std::uint8_t, kMaxFrameLength>& out) noexcept;

  // Sign every frame from now on (nullptr: unsigned again). The signer must
  // outlive the encoder's use of it. A signed frame has incompat flag 0x01
  // (part of the CRC) and 13 more bytes (signing.hpp).
  void set_signer(Signer* signer) noexcept { signer_ = signer; }
  [[nodiscard]] bool signing() const noexcept { return signer_ != nullptr; }

  [[nodiscard]] std::uint8_t sysid() const noexcept { return sysid_; }
  [[nodiscard]] std::uint8_t compid() const noexcept { return compid_; }
  [[nodiscard]] std::uint8_t next_seq() const noexcept { return seq_; }

 private:
  std::uint8_t sysid_;
  std::uint8_t compid_;
  std::uint8_t seq_ = 0;
  Signer* signer_ = nullptr;
};

// Per-link counters. Every byte that arrives ends in exactly one of: a
// frame delivered (frame_bytes), a frame dropped whole (dropped_bytes), or
// garbage (garbage_bytes), or is still held for a frame not yet complete
// (Parser::pending_bytes()): bytes == frame_bytes + dropped_bytes +
// garbage_bytes + pending_bytes() at any time.
//
// A candidate frame is rejected (bad_crc, truncated, unknown_incompat) when
// its own bytes prove it is not a frame; then only its start byte counts as
// garbage and every byte after it is scanned again, because a real frame can
// begin inside a corrupted one. A frame that is consumed whole (delivered, or
// dropped as v1, unknown_id, signed_dropped, bad_signature) is one whose
// length the parser trusts: its bytes are not scanned again. The price of
// trusting it: an unknown id cannot be checked, so a frame the link cut
// inside its 10-byte header, whose message id then comes from the next
// frame's bytes, is usually skipped as unknown_id by its length, and the
// frames within those bytes with it (the reference C parser and pymavlink
// consume such frames too; rescanning every unknown frame instead would
// report a PX4 link's unknown traffic as garbage).
struct ParserStats {
  std::uint64_t bytes = 0;
  std::uint64_t frames = 0;           // delivered
  std::uint64_t frame_bytes = 0;      // bytes of delivered frames
  std::uint64_t dropped_bytes = 0;    // bytes of frames dropped whole
  std::uint64_t garbage_bytes = 0;    // not part of a frame (the start byte of a rejected candidate included)
  std::uint64_t bad_crc = 0;          // checksum mismatch (v2, or v1 of a known id): rejected, rescanned
  std::uint64_t unknown_id = 0;       // CRC cannot be checked without CRC_EXTRA: dropped whole by its length
  // len greater than the known message's max_length: the length byte cannot
  // be right (a frame the link cut short and whose bytes ran into the next
  // one usually shows as bad_crc instead: the parser cannot tell the missing
  // bytes from the next frame's). Rejected, rescanned. A frame cut off by the
  // end of the input is not counted: it stays pending until more bytes come.
  std::uint64_t truncated = 0;
  // MAVLink 1 (0xFE) frames, skipped whole by their length, never delivered;
  // one of a message this codec knows is skipped only when its CRC matches
  // (otherwise bad_crc and rescanned).
  std::uint64_t v1_frames = 0;
  std::uint64_t signed_dropped = 0;   // signed, CRC good, and no verifier configured: dropped whole
  std::uint64_t bad_signature = 0;    // signed, CRC good, rejected by the verifier: dropped whole
  std::uint64_t replayed = 0;         // signed with the key, refused for its timestamp (or a full stream table): dropped whole
  std::uint64_t unsigned_dropped = 0; // unsigned while a verifier requires signing (and refuses it): dropped whole
  std::uint64_t unknown_incompat = 0; // incompat flags other than signing: rejected, rescanned
  std::uint64_t sequence_gaps = 0;    // frames missing by sequence number, summed over peers
  std::uint64_t peers_overflow = 0;   // frames from more peers than the table holds (gaps not tracked)
};

// Sequence tracking for one (sysid, compid), over every frame consumed whole
// (delivered, v1, unknown id, signed without a verifier) but one whose
// signature the verifier rejected or refused (it may not be that peer's),
// and, with a verifier, but an unsigned or MAVLink 1 one (anyone can send
// it; a signed frame of an unknown id is still tracked, unchecked). A gap is
// (seq - last_seq - 1) mod 256, so a repeated sequence number counts 255.
struct PeerStats {
  std::uint8_t sysid = 0;
  std::uint8_t compid = 0;
  std::uint64_t frames = 0;
  std::uint64_t sequence_gaps = 0;
  std::uint8_t last_seq = 0;
};

// What a SignatureVerifier says of a signed frame whose CRC is good.
enum class SignatureVerdict : std::uint8_t {
  kAccepted,      // delivered
  kBadSignature,  // not signed with the key: ParserStats::bad_signature
  kReplayed,      // signed with the key, but not newer than its stream allows: ParserStats::replayed
};

// MAVLink 2 signing policy for a Parser (SigningVerifier in signing.hpp is
// the implementation). With one set, signed frames are verified and
// unsigned frames are delivered only when accept_unsigned() says so.
// Called from the parser's thread, never allocates or throws.
class SignatureVerifier {
 public:
  virtual ~SignatureVerifier() = default;
  // frame.raw holds the whole frame including its signature.
  [[nodiscard]] virtual SignatureVerdict verify(const Frame& frame) noexcept = 0;
  // An unsigned frame (CRC good, known id) while signing is required.
  [[nodiscard]] virtual bool accept_unsigned(const Frame& frame) noexcept = 0;
};

// The stream parser. Its state is fixed arrays (no std::vector or string,
// no allocation at all), and no input makes it throw.
class Parser {
 public:
  static constexpr std::size_t kMaxPeers = 16;

  // Feeds bytes; calls on_frame(const Frame&) for every valid frame, in
  // order. Partial frames are kept across calls.
  template <class F>
  void feed(const std::uint8_t* data, std::size_t n, F&& on_frame) {
    for (std::size_t i = 0; i < n; ++i) {
      if (push(data[i])) on_frame(frame_);
      while (poll()) on_frame(frame_);
    }
  }

  // One byte; true when it completed a valid frame (then frame() holds it
  // until the next push or poll).
  bool push(std::uint8_t byte) noexcept;
  // After a rejected candidate the bytes behind its start byte are scanned
  // again, and they can hold more than one complete frame, while push()
  // reports one: a caller of push() calls poll() until it returns false to
  // get the others now (push() would deliver them one per byte otherwise).
  // feed() does this itself.
  bool poll() noexcept;
  [[nodiscard]] const Frame& frame() const noexcept { return frame_; }

  void set_verifier(SignatureVerifier* verifier) noexcept { verifier_ = verifier; }

  [[nodiscard]] const ParserStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const PeerStats* peers() const noexcept { return peers_.data(); }
  [[nodiscard]] std::size_t peer_count() const noexcept { return peer_count_; }
  // Bytes received but not yet in a ParserStats bucket: an incomplete frame,
  // and bytes waiting to be scanned again.
  [[nodiscard]] std::size_t pending_bytes() const noexcept { return held_; }

 private:
  enum class Outcome : std::uint8_t { kMore, kDelivered, kConsumed, kRejected, kGarbage };
  // Advances over hold_[scan_]; what became of the candidate.
  Outcome step() noexcept;
  Outcome finish_v2() noexcept;
  Outcome finish_v1() noexcept;
  // Runs step() over the unscanned bytes until a frame is delivered or none are left.
  bool run() noexcept;
  void drop_front(std::size_t n) noexcept;
  void track_sequence(std::uint8_t sysid, std::uint8_t compid, std::uint8_t seq) noexcept;

  // hold_[0, scan_) is the candidate frame so far (hold_[0] its start byte),
  // hold_[scan_, held_) bytes received but not scanned yet (after a
  // rejection). A candidate never exceeds kMaxFrameLength, and neither does
  // what is held (each delivery frees at least a whole frame).
  std::array<std::uint8_t, kMaxFrameLength + 1> hold_{};
  std::size_t held_ = 0;
  std::size_t scan_ = 0;
  std::size_t need_ = 0;  // the candidate's total length, once its header says (0 before)
  Frame frame_;
  SignatureVerifier* verifier_ = nullptr;
  ParserStats stats_;
  std::array<PeerStats, kMaxPeers> peers_{};
  std::size_t peer_count_ = 0;
};

}  // namespace tgboa::mavlink
