#include "tgboa/mavlink/codec.hpp"

#include "tgboa/mavlink/signing.hpp"

#include <algorithm>
#include <cstring>

namespace tgboa::mavlink {
namespace {

constexpr std::size_t kV1HeaderLength = 6;  // magic, len, seq, sysid, compid, msgid

std::uint32_t read_msgid_v2(const std::uint8_t* frame) noexcept {
  return static_cast<std::uint32_t>(frame[7]) | (static_cast<std::uint32_t>(frame[8]) << 8) |
         (static_cast<std::uint32_t>(frame[9]) << 16);
}

// The checksum of a frame whose checksummed part is frame[1, end): the
// header after the magic byte and the payload, then CRC_EXTRA.
std::uint16_t frame_crc(const std::uint8_t* frame, std::size_t end, std::uint8_t crc_extra) noexcept {
  return crc_accumulate(crc_extra, crc16_mcrf4xx(frame + 1, end - 1));
}

bool crc_matches(const std::uint8_t* frame, std::size_t end, std::uint8_t crc_extra) noexcept {
  const std::uint16_t crc = frame_crc(frame, end, crc_extra);
  return frame[end] == static_cast<std::uint8_t>(crc) && frame[end + 1] == static_cast<std::uint8_t>(crc >> 8);
}

}  // namespace

std::uint16_t crc_accumulate(std::uint8_t byte, std::uint16_t crc) noexcept {
  // MAVLink's checksum.h, in 8-bit steps.
  auto tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^
                                    (static_cast<std::uint16_t>(tmp) << 3) ^ (tmp >> 4));
}

std::uint16_t crc16_mcrf4xx(const std::uint8_t* data, std::size_t n, std::uint16_t crc) noexcept {
  for (std::size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

std::size_t Encoder::frame(std::uint32_t msgid, std::uint8_t crc_extra, const std::uint8_t* payload,
                           std::size_t payload_length, std::array<std::uint8_t, kMaxFrameLength>& out) noexcept {
  // MAVLink 2 drops trailing zero bytes (the receiver restores them) but
  // keeps one, so an all-zero payload still has a byte.
  std::size_t n = std::min(payload_length, kMaxPayloadLength);
  while (n > 1 && payload[n - 1] == 0) --n;
  out[0] = kMagicV2;
  out[1] = static_cast<std::uint8_t>(n == 0 ? 1 : n);
  out[2] = signer_ != nullptr ? kIncompatSigned : 0;
  out[3] = 0;  // compat
  out[4] = seq_++;
  out[5] = sysid_;
  out[6] = compid_;
  out[7] = static_cast<std::uint8_t>(msgid);
  out[8] = static_cast<std::uint8_t>(msgid >> 8);
  out[9] = static_cast<std::uint8_t>(msgid >> 16);
  if (n == 0) {
    out[kHeaderLength] = 0;
  } else {
    std::memcpy(out.data() + kHeaderLength, payload, n);
  }
  const std::size_t end = kHeaderLength + out[1];
  const std::uint16_t crc = frame_crc(out.data(), end, crc_extra);
  out[end] = static_cast<std::uint8_t>(crc);
  out[end + 1] = static_cast<std::uint8_t>(crc >> 8);
  if (signer_ == nullptr) return end + kChecksumLength;
  return end + kChecksumLength + sign_frame(*signer_, out.data(), end + kChecksumLength);
}

bool Parser::push(std::uint8_t byte) noexcept {
  ++stats_.bytes;
  if (held_ == hold_.size()) {
    // Unreachable (what is held never exceeds kMaxFrameLength, see hold_);
    // kept so that a bug here costs a byte, not memory safety.
    ++stats_.garbage_bytes;
    drop_front(1);
    scan_ = 0;
    need_ = 0;
  }
  hold_[held_++] = byte;
  return run();
}

bool Parser::poll() noexcept { return run(); }

bool Parser::run() noexcept {
  while (scan_ < held_) {
    switch (step()) {
      case Outcome::kMore:
        break;
      case Outcome::kGarbage:
      case Outcome::kRejected:
        // Only the start byte is spent: the candidate's other bytes are
        // scanned again, since a real frame can start among them.
        ++stats_.garbage_bytes;
        drop_front(1);
        scan_ = 0;
        need_ = 0;
        break;
      case Outcome::kConsumed:
        stats_.dropped_bytes += need_;
        drop_front(need_);
        scan_ = 0;
        need_ = 0;
        break;
      case Outcome::kDelivered:
        ++stats_.frames;
        stats_.frame_bytes += need_;
        drop_front(need_);
        scan_ = 0;
        need_ = 0;
        return true;
    }
  }
  return false;
}

void Parser::drop_front(std::size_t n) noexcept {
  std::memmove(hold_.data(), hold_.data() + n, held_ - n);
  held_ -= n;
}

Parser::Outcome Parser::step() noexcept {
  const std::size_t i = scan_++;
  const std::uint8_t b = hold_[i];
  if (i == 0) return (b == kMagicV2 || b == kMagicV1) ? Outcome::kMore : Outcome::kGarbage;
  const bool v2 = hold_[0] == kMagicV2;
  if (v2) {
    // Decided as early as the byte allows, so a false start byte in noise
    // holds up the bytes behind it for as short a time as possible.
    if (i == 2 && (b & ~kIncompatSigned) != 0) {
      ++stats_.unknown_incompat;
      return Outcome::kRejected;
    }
    if (i == kHeaderLength - 1) {
      const std::size_t len = hold_[1];
      const MessageInfo* info = find_message(read_msgid_v2(hold_.data()));
      if (info != nullptr && len > info->max_length) {
        ++stats_.truncated;
        return Outcome::kRejected;
      }
      need_ = kHeaderLength + len + kChecksumLength + ((hold_[2] & kIncompatSigned) != 0 ? kSignatureLength : 0);
    }
  } else if (i == kV1HeaderLength - 1) {
    need_ = kV1HeaderLength + hold_[1] + kChecksumLength;
  }
  if (need_ != 0 && scan_ == need_) return v2 ? finish_v2() : finish_v1();
  return Outcome::kMore;
}

Parser::Outcome Parser::finish_v2() noexcept {
  const std::uint8_t* f = hold_.data();
  const std::size_t len = f[1];
  const std::uint32_t msgid = read_msgid_v2(f);
  const MessageInfo* info = find_message(msgid);
  if (info == nullptr) {
    // Its length is trusted (the header passed every check it can), so the
    // whole frame goes: a PX4 link carries many messages this codec does not
    // decode, and rescanning them would report their bytes as garbage.
    ++stats_.unknown_id;
    // On a signed link an unsigned frame is anyone's. A signed one is
    // tracked unchecked: verifying it would cost a hash for every unknown
    // frame of a PX4 link, for the sake of a counter.
    if (verifier_ == nullptr || (f[2] & kIncompatSigned) != 0) track_sequence(f[5], f[6], f[4]);
    return Outcome::kConsumed;
  }
  if (!crc_matches(f, kHeaderLength + len, info->crc_extra)) {
    ++stats_.bad_crc;
    return Outcome::kRejected;
  }
  frame_.incompat_flags = f[2];
  frame_.compat_flags = f[3];
  frame_.seq = f[4];
  frame_.sysid = f[5];
  frame_.compid = f[6];
  frame_.msgid = msgid;
  frame_.payload_length = static_cast<std::uint8_t>(len);
  frame_.payload.fill(0);
  std::memcpy(frame_.payload.data(), f + kHeaderLength, len);
  frame_.is_signed = (f[2] & kIncompatSigned) != 0;
  frame_.signature.fill(0);
  if (frame_.is_signed) {
    std::memcpy(frame_.signature.data(), f + kHeaderLength + len + kChecksumLength, kSignatureLength);
  }
  std::memcpy(frame_.raw.data(), f, need_);
  frame_.raw_length = need_;
  if (frame_.is_signed) {
    if (verifier_ == nullptr) {
      ++stats_.signed_dropped;
      track_sequence(frame_.sysid, frame_.compid, frame_.seq);
      return Outcome::kConsumed;
    }
    switch (verifier_->verify(frame_)) {
      case SignatureVerdict::kAccepted:
        break;
      case SignatureVerdict::kBadSignature:
        ++stats_.bad_signature;
        return Outcome::kConsumed;
      case SignatureVerdict::kReplayed:
        ++stats_.replayed;
        return Outcome::kConsumed;
    }
  } else if (verifier_ != nullptr) {
    // Not tracked, even when let through: anyone can send an unsigned frame
    // in the peer's name, and its sequence numbers would make gaps of the
    // signed stream's.
    if (!verifier_->accept_unsigned(frame_)) {
      ++stats_.unsigned_dropped;
      return Outcome::kConsumed;
    }
    return Outcome::kDelivered;
  }
  track_sequence(frame_.sysid, frame_.compid, frame_.seq);
  return Outcome::kDelivered;
}

Parser::Outcome Parser::finish_v1() noexcept {
  const std::uint8_t* f = hold_.data();
  const std::size_t len = f[1];
  const MessageInfo* info = find_message(f[5]);
  // A v1 frame is skipped by its length; one this codec could check is
  // checked first, so that a stray 0xFE in noise does not swallow the frames
  // behind it.
  if (info != nullptr && !crc_matches(f, kV1HeaderLength + len, info->crc_extra)) {
    ++stats_.bad_crc;
    return Outcome::kRejected;
  }
  ++stats_.v1_frames;
  // MAVLink 1 cannot be signed: on a signed link it is anyone's.
  if (verifier_ == nullptr) track_sequence(f[3], f[4], f[2]);
  return Outcome::kConsumed;
}

void Parser::track_sequence(std::uint8_t sysid, std::uint8_t compid, std::uint8_t seq) noexcept {
  for (std::size_t i = 0; i < peer_count_; ++i) {
    PeerStats& p = peers_[i];
    if (p.sysid == sysid && p.compid == compid) {
      const auto gap = static_cast<std::uint8_t>(seq - p.last_seq - 1);
      p.sequence_gaps += gap;
      stats_.sequence_gaps += gap;
      p.last_seq = seq;
      ++p.frames;
      return;
    }
  }
  if (peer_count_ == kMaxPeers) {
    ++stats_.peers_overflow;
    return;
  }
  PeerStats& p = peers_[peer_count_++];
  p.sysid = sysid;
  p.compid = compid;
  p.frames = 1;
  p.sequence_gaps = 0;
  p.last_seq = seq;
}

}  // namespace tgboa::mavlink
