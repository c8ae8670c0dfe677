// The stream parser: resynchronisation after garbage, the drop reasons,
// v1 and signed frames, sequence gaps, and byte accounting over random mixes.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <random>
#include <type_traits>
#include <vector>

#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"

namespace tgboa::mavlink {
namespace {

// The parser and encoder keep no heap state (the header promises no
// allocation): a cheap structural guard is that both are trivially
// destructible, which a std::vector or std::string member would break.
static_assert(std::is_trivially_destructible_v<Parser>);
static_assert(std::is_trivially_destructible_v<Encoder>);

using Bytes = std::vector<std::uint8_t>;

// node-mavlink 2.3.0, HEARTBEAT (type 2, autopilot 12, base_mode 0x89,
// custom_mode 6 << 16, status 4): MavLinkProtocolV1(1, 1) seq 9, and
// MavLinkProtocolV2(1, 191, incompat 0x01) seq 10 signed with link 1, key 32 x
// 0x42, timestamp 2024-01-01.
// v1 HEARTBEAT seq 9
constexpr std::array<std::uint8_t, 17> kV1HeartbeatFrame{{
    0xfe, 0x09, 0x09, 0x01, 0x01, 0x00, 0x00, 0x00, 0x06, 0x00, 0x02, 0x0c, 0x89, 0x04, 0x03, 0x19,
    0x26,
}};
// signed HEARTBEAT seq 10
constexpr std::array<std::uint8_t, 34> kSignedHeartbeatFrame{{
    0xfd, 0x09, 0x01, 0x00, 0x0a, 0x01, 0xbf, 0x00, 0x00, 0x00, 0x00, 0x00, 0x06, 0x00, 0x02, 0x0c,
    0x89, 0x04, 0x03, 0xa0, 0xdc, 0x01, 0x00, 0x90, 0xd6, 0x50, 0xd4, 0x19, 0x15, 0xdd, 0xd8, 0x36,
    0x9c, 0x7b,
}};
Bytes to_bytes(const std::uint8_t* p, std::size_t n) { return Bytes(p, p + n); }

template <class M>
Bytes encode(Encoder& e, const M& m) {
  std::array<std::uint8_t, kMaxFrameLength> out{};
  return to_bytes(out.data(), e.encode(m, out));
}

Bytes raw_frame(Encoder& e, std::uint32_t msgid, std::uint8_t crc_extra, const Bytes& payload) {
  std::array<std::uint8_t, kMaxFrameLength> out{};
  return to_bytes(out.data(), e.frame(msgid, crc_extra, payload.data(), payload.size(), out));
}

// Recomputes the checksum of an unsigned v2 frame after a header edit.
void reseal(Bytes& f, std::uint8_t crc_extra) {
  const std::size_t end = kHeaderLength + f[1];
  const std::uint16_t crc = crc_accumulate(crc_extra, crc16_mcrf4xx(f.data() + 1, end - 1));
  f[end] = static_cast<std::uint8_t>(crc);
  f[end + 1] = static_cast<std::uint8_t>(crc >> 8);
}

std::vector<Frame> feed(Parser& p, const Bytes& b) {
  std::vector<Frame> got;
  p.feed(b.data(), b.size(), [&](const Frame& f) { got.push_back(f); });
  return got;
}

Bytes cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& b : parts) out.insert(out.end(), b.begin(), b.end());
  return out;
}

void expect_accounted(const Parser& p) {
  const ParserStats& s = p.stats();
  EXPECT_EQ(s.bytes, s.frame_bytes + s.dropped_bytes + s.garbage_bytes + p.pending_bytes());
}

Heartbeat heartbeat(std::uint32_t custom_mode = 7) {
  Heartbeat h;
  h.type = mav::kTypeQuadrotor;
  h.autopilot = mav::kAutopilotArdupilotMega;
  h.custom_mode = custom_mode;
  h.system_status = mav::kStateStandby;
  return h;
}

Attitude attitude(std::uint32_t t_ms) {
  Attitude a;
  a.time_boot_ms = t_ms;
  a.roll = 0.1F;
  a.yaw = -1.0F;
  return a;
}

TEST(MavlinkParser, SkipsGarbageHoldingStartBytes) {
  Encoder e(1, 1);
  // 0xFD followed by an incompat byte no sender uses, and a start byte with
  // a known id (0: HEARTBEAT) and an impossible length (200).
  const Bytes garbage = {0x00, 0xFD, 0x80, 0x11, 0x55, 0xFD, 0xC8, 0x00, 0x00, 0x01,
                         0x02, 0x03, 0x00, 0x00, 0x00, 0x42, 0x17};
  const Bytes good = encode(e, heartbeat());
  Parser p;
  const auto got = feed(p, cat({garbage, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_TRUE(got[0].is<Heartbeat>());
  EXPECT_EQ(got[0].as<Heartbeat>().custom_mode, 7U);
  EXPECT_EQ(p.stats().garbage_bytes, garbage.size());
  EXPECT_EQ(p.stats().unknown_incompat, 1U);
  EXPECT_EQ(p.stats().truncated, 1U);  // len 0xC8 for HEARTBEAT (id 0)
  EXPECT_EQ(p.stats().frame_bytes, good.size());
  EXPECT_EQ(p.pending_bytes(), 0U);
  expect_accounted(p);
}

TEST(MavlinkParser, BadCrcFollowedImmediatelyByAGoodFrame) {
  Encoder e(1, 1);
  Bytes bad = encode(e, attitude(1000));
  bad[12] ^= 0x01;  // a payload bit
  const Bytes good = encode(e, attitude(1020));
  Parser p;
  const auto got = feed(p, cat({bad, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].as<Attitude>().time_boot_ms, 1020U);
  EXPECT_EQ(got[0].seq, 1);
  EXPECT_EQ(p.stats().bad_crc, 1U);
  EXPECT_EQ(p.stats().garbage_bytes, bad.size());
  expect_accounted(p);
}

TEST(MavlinkParser, FrameStartingInsideATruncatedOne) {
  Encoder e(1, 1);
  const Bytes cut = encode(e, attitude(1));
  const Bytes good = encode(e, attitude(2));
  // The first frame loses its last 15 bytes: the parser takes the good
  // frame's bytes as the rest of it, fails the checksum, and must find the
  // good frame from its start byte, which it had already taken in.
  Parser p;
  const auto got = feed(p, cat({Bytes(cut.begin(), cut.end() - 15), good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].as<Attitude>().time_boot_ms, 2U);
  EXPECT_EQ(p.stats().bad_crc, 1U);
  EXPECT_EQ(p.stats().garbage_bytes, cut.size() - 15);
  EXPECT_EQ(p.stats().sequence_gaps, 0U);  // seq 0 was never delivered: the peer starts at 1
  expect_accounted(p);
}

TEST(MavlinkParser, ManyFramesInsideALongCutFrameComeOutTogether) {
  Encoder e(3, 1);
  Odometry o;
  o.x = 1.0F;
  o.quality = 50;  // not truncated: the candidate is the full 245 bytes
  const Bytes odometry = encode(e, o);
  Bytes stream(odometry.begin(), odometry.begin() + 20);  // the link dropped the rest
  std::vector<Bytes> small;
  for (std::uint32_t t = 0; t < 12; ++t) small.push_back(encode(e, attitude(t)));  // 12 x 40 bytes
  for (const Bytes& b : small) stream.insert(stream.end(), b.begin(), b.end());

  // Byte by byte through push(): nothing comes out until the odometry
  // candidate is complete (225 more bytes), then its checksum fails and
  // every attitude frame inside it is found at once: the first from push(),
  // the rest from poll().
  Parser p;
  std::vector<std::uint32_t> times;
  std::size_t first_at = 0;
  for (std::size_t i = 0; i < stream.size(); ++i) {
    if (p.push(stream[i])) {
      if (times.empty()) first_at = i;
      times.push_back(p.frame().as<Attitude>().time_boot_ms);
    }
    while (p.poll()) times.push_back(p.frame().as<Attitude>().time_boot_ms);
    expect_accounted(p);
  }
  EXPECT_EQ(first_at, odometry.size() - 1);
  ASSERT_EQ(times.size(), small.size());
  for (std::uint32_t t = 0; t < times.size(); ++t) EXPECT_EQ(times[t], t);
  EXPECT_EQ(p.stats().bad_crc, 1U);
  EXPECT_EQ(p.stats().garbage_bytes, 20U);
  EXPECT_EQ(p.stats().frames, small.size());
  EXPECT_EQ(p.pending_bytes(), 0U);
  // The odometry frame and the 12 attitude frames are seq 0..12 of one
  // peer: seq 0 never arrived, so the first delivered frame starts the peer.
  EXPECT_EQ(p.stats().sequence_gaps, 0U);
}

TEST(MavlinkParser, PushAloneDeliversHeldFramesOnLaterBytes) {
  // Without poll() the frames found in a rescan come one per later push.
  Encoder e(3, 1);
  CommandLong c;
  c.confirmation = 1;
  const Bytes long_frame = encode(e, c);  // 45 bytes
  Bytes stream(long_frame.begin(), long_frame.begin() + 12);
  const Bytes h1 = encode(e, heartbeat(1));
  const Bytes h2 = encode(e, heartbeat(2));
  stream.insert(stream.end(), h1.begin(), h1.end());
  stream.insert(stream.end(), h2.begin(), h2.end());
  Parser p;
  std::vector<std::uint32_t> modes;
  for (const std::uint8_t b : stream) {
    if (p.push(b)) modes.push_back(p.frame().as<Heartbeat>().custom_mode);
  }
  for (int i = 0; i < 4; ++i) {
    if (p.push(0x00)) modes.push_back(p.frame().as<Heartbeat>().custom_mode);
  }
  ASSERT_EQ(modes.size(), 2U);
  EXPECT_EQ(modes[0], 1U);
  EXPECT_EQ(modes[1], 2U);
  expect_accounted(p);
}

TEST(MavlinkParser, LengthBeyondTheMessageIsRejectedAndRescanned) {
  Encoder e(1, 1);
  Bytes too_long = raw_frame(e, Heartbeat::kId, Heartbeat::kCrcExtra, Bytes(20, 0x33));
  const Bytes good = encode(e, heartbeat(9));
  Parser p;
  const auto got = feed(p, cat({too_long, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].as<Heartbeat>().custom_mode, 9U);
  EXPECT_EQ(p.stats().truncated, 1U);
  EXPECT_EQ(p.stats().bad_crc, 0U);
  EXPECT_EQ(p.stats().garbage_bytes, too_long.size());
  expect_accounted(p);
}

TEST(MavlinkParser, UnknownIdIsDroppedWholeAndCounted) {
  Encoder e(1, 1);
  // SYS_STATUS (1) and a 24-bit id: not decoded here, CRC not checkable.
  const Bytes sys_status = raw_frame(e, 1, 124, Bytes(31, 0xFD));
  const Bytes high = raw_frame(e, 0x123456, 0, Bytes{1, 2, 3});
  const Bytes good = encode(e, heartbeat());
  Parser p;
  const auto got = feed(p, cat({sys_status, high, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(p.stats().unknown_id, 2U);
  EXPECT_EQ(p.stats().dropped_bytes, sys_status.size() + high.size());
  EXPECT_EQ(p.stats().garbage_bytes, 0U);
  // Unknown frames still count for the sender's sequence.
  EXPECT_EQ(p.stats().sequence_gaps, 0U);
  ASSERT_EQ(p.peer_count(), 1U);
  EXPECT_EQ(p.peers()[0].frames, 3U);
  expect_accounted(p);
}

TEST(MavlinkParser, UnknownIncompatFlagsAreDropped) {
  Encoder e(1, 1);
  Bytes flagged = encode(e, heartbeat());
  flagged[2] = 0x02;
  reseal(flagged, Heartbeat::kCrcExtra);
  const Bytes good = encode(e, heartbeat(5));
  Parser p;
  const auto got = feed(p, cat({flagged, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].as<Heartbeat>().custom_mode, 5U);
  EXPECT_EQ(p.stats().unknown_incompat, 1U);
  EXPECT_EQ(p.stats().garbage_bytes, flagged.size());
  expect_accounted(p);
}

TEST(MavlinkParser, V1FramesAreSkippedWholeAndCounted) {
  Encoder e(1, 1);
  const Bytes v1(kV1HeartbeatFrame.begin(), kV1HeartbeatFrame.end());
  // A v1 frame of an id not known here (ATTITUDE_QUATERNION_COV's 61 is not
  // in this codec): skipped by its length, CRC unchecked.
  Bytes v1_unknown = {0xFE, 4, 0, 1, 1, 61, 0xFD, 0xFD, 0xFD, 0xFD, 0xAA, 0xBB};
  Bytes v1_bad = v1;
  v1_bad[8] ^= 0x40;
  const Bytes good = encode(e, heartbeat(11));
  Parser p;
  const auto got = feed(p, cat({v1, v1_unknown, v1_bad, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].as<Heartbeat>().custom_mode, 11U);
  EXPECT_EQ(p.stats().v1_frames, 2U);
  EXPECT_EQ(p.stats().dropped_bytes, v1.size() + v1_unknown.size());
  EXPECT_EQ(p.stats().bad_crc, 1U);  // the corrupted v1 frame of a known id is rescanned
  EXPECT_EQ(p.stats().garbage_bytes, v1_bad.size());
  expect_accounted(p);
}

class FixedVerifier : public SignatureVerifier {
 public:
  explicit FixedVerifier(bool accept) : accept_(accept) {}
  SignatureVerdict verify(const Frame& frame) noexcept override {
    ++calls;
    last_raw_length = frame.raw_length;
    return accept_ ? SignatureVerdict::kAccepted : SignatureVerdict::kBadSignature;
  }
  bool accept_unsigned(const Frame&) noexcept override { return true; }
  int calls = 0;
  std::size_t last_raw_length = 0;

 private:
  bool accept_;
};

TEST(MavlinkParser, SignedFrameWithoutAVerifierIsDropped) {
  Encoder e(1, 1);
  const Bytes signed_frame(kSignedHeartbeatFrame.begin(), kSignedHeartbeatFrame.end());
  const Bytes good = encode(e, heartbeat());
  Parser p;
  const auto got = feed(p, cat({signed_frame, good}));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_FALSE(got[0].is_signed);
  EXPECT_EQ(p.stats().signed_dropped, 1U);
  EXPECT_EQ(p.stats().dropped_bytes, signed_frame.size());
  EXPECT_EQ(p.stats().garbage_bytes, 0U);
  expect_accounted(p);
}

TEST(MavlinkParser, VerifierAcceptsOrRejectsSignedFrames) {
  const Bytes signed_frame(kSignedHeartbeatFrame.begin(), kSignedHeartbeatFrame.end());
  FixedVerifier yes(true);
  Parser accepting;
  accepting.set_verifier(&yes);
  const auto got = feed(accepting, signed_frame);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(yes.calls, 1);
  EXPECT_EQ(yes.last_raw_length, signed_frame.size());
  const Frame& f = got[0];
  EXPECT_TRUE(f.is_signed);
  EXPECT_EQ(f.incompat_flags, kIncompatSigned);
  EXPECT_EQ(f.seq, 10);
  EXPECT_EQ(f.raw_length, signed_frame.size());
  EXPECT_TRUE(std::equal(signed_frame.begin(), signed_frame.end(), f.raw.begin()));
  EXPECT_TRUE(std::equal(signed_frame.end() - kSignatureLength, signed_frame.end(), f.signature.begin()));
  EXPECT_EQ(f.signature[0], 1);  // link id
  EXPECT_EQ(f.as<Heartbeat>().custom_mode, 6U << 16);

  FixedVerifier no(false);
  Parser rejecting;
  rejecting.set_verifier(&no);
  EXPECT_TRUE(feed(rejecting, signed_frame).empty());
  EXPECT_EQ(no.calls, 1);
  EXPECT_EQ(rejecting.stats().bad_signature, 1U);
  EXPECT_EQ(rejecting.stats().dropped_bytes, signed_frame.size());
  expect_accounted(rejecting);

  // A signed frame whose checksum fails never reaches the verifier.
  Bytes corrupt = signed_frame;
  corrupt[12] ^= 0x10;
  FixedVerifier unused(true);
  Parser p;
  p.set_verifier(&unused);
  EXPECT_TRUE(feed(p, corrupt).empty());
  EXPECT_EQ(unused.calls, 0);
  EXPECT_EQ(p.stats().bad_crc, 1U);
}

TEST(MavlinkParser, SequenceGapsForTwoInterleavedPeers) {
  Encoder a(1, 1);
  Encoder b(2, 191);
  std::array<std::uint8_t, kMaxFrameLength> scratch{};
  auto lose = [&scratch](Encoder& e) { (void)e.encode(heartbeat(), scratch); };
  Bytes stream;
  auto send = [&stream](Encoder& e) {
    const Bytes f = encode(e, heartbeat());
    stream.insert(stream.end(), f.begin(), f.end());
  };
  send(a);  // a0
  send(b);  // b0
  send(a);  // a1
  lose(a);  // a2 lost
  send(a);  // a3
  send(b);  // b1
  lose(b);
  lose(b);
  send(b);  // b4
  Parser p;
  EXPECT_EQ(feed(p, stream).size(), 6U);
  EXPECT_EQ(p.stats().sequence_gaps, 3U);
  ASSERT_EQ(p.peer_count(), 2U);
  EXPECT_EQ(p.peers()[0].sysid, 1);
  EXPECT_EQ(p.peers()[0].compid, 1);
  EXPECT_EQ(p.peers()[0].frames, 3U);
  EXPECT_EQ(p.peers()[0].sequence_gaps, 1U);
  EXPECT_EQ(p.peers()[0].last_seq, 3);
  EXPECT_EQ(p.peers()[1].sysid, 2);
  EXPECT_EQ(p.peers()[1].compid, 191);
  EXPECT_EQ(p.peers()[1].sequence_gaps, 2U);
  EXPECT_EQ(p.peers()[1].last_seq, 4);
}

TEST(MavlinkParser, SequenceWrapsWithoutAGap) {
  Encoder e(1, 1);
  Bytes stream;
  for (int i = 0; i < 300; ++i) {
    const Bytes f = encode(e, heartbeat());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  Parser p;
  EXPECT_EQ(feed(p, stream).size(), 300U);
  EXPECT_EQ(p.stats().sequence_gaps, 0U);
  EXPECT_EQ(p.peers()[0].last_seq, 299 % 256);
}

TEST(MavlinkParser, PeersBeyondTheTableAreCountedNotTracked) {
  Bytes stream;
  for (std::size_t i = 0; i < Parser::kMaxPeers + 2; ++i) {
    Encoder e(static_cast<std::uint8_t>(10 + i), 1);
    const Bytes f = encode(e, heartbeat());
    stream.insert(stream.end(), f.begin(), f.end());
  }
  Parser p;
  EXPECT_EQ(feed(p, stream).size(), Parser::kMaxPeers + 2);
  EXPECT_EQ(p.peer_count(), Parser::kMaxPeers);
  EXPECT_EQ(p.stats().peers_overflow, 2U);
}

TEST(MavlinkParser, PartialFramesSurviveAcrossFeeds) {
  Encoder e(1, 1);
  const Bytes f = encode(e, attitude(77));
  Parser p;
  EXPECT_TRUE(feed(p, Bytes(f.begin(), f.begin() + 5)).empty());
  EXPECT_EQ(p.pending_bytes(), 5U);
  expect_accounted(p);
  const auto got = feed(p, Bytes(f.begin() + 5, f.end()));
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].as<Attitude>().time_boot_ms, 77U);
  expect_accounted(p);
}

// ---- Random mixes: every byte in one bucket, only real frames delivered ----

struct Mix {
  Bytes stream;
  std::vector<Bytes> good;  // every intact, deliverable frame, in order
};

// A random stream of good frames of every message, corrupted and cut frames,
// garbage, v1, signed and unknown-id frames. With clean set, garbage and
// payloads hold no start byte, so every good frame must come out.
Mix random_mix(std::mt19937& rng, int items, bool clean) {
  Encoder e(1, 1);
  Mix mix;
  auto byte = [&rng, clean]() {
    for (;;) {
      const auto b = static_cast<std::uint8_t>(rng());
      if (!clean || (b != kMagicV2 && b != kMagicV1)) return b;
    }
  };
  auto some_payload = [&](std::size_t max_length) {
    std::array<std::uint8_t, kMaxPayloadLength> p{};
    for (std::size_t i = 0; i < max_length; ++i) p[i] = (rng() % 3 == 0) ? 0 : byte();
    return p;
  };
  static constexpr std::uint32_t kIds[] = {Heartbeat::kId, Attitude::kId, LocalPositionNed::kId,
                                           SetPositionTargetLocalNed::kId, ObstacleDistance::kId,
                                           Odometry::kId, CommandLong::kId, CommandAck::kId};
  for (int item = 0; item < items; ++item) {
    const MessageInfo* info = find_message(kIds[rng() % 8]);
    const auto payload = some_payload(info->max_length);
    std::array<std::uint8_t, kMaxFrameLength> out{};
    const std::size_t n = e.frame(info->id, info->crc_extra, payload.data(), info->max_length, out);
    Bytes f = to_bytes(out.data(), n);
    // An encoder that emitted a start byte in its header (seq 0xFD) would
    // break the clean mix's premise: skip such a frame there.
    const bool header_has_magic = std::any_of(f.begin() + 1, f.begin() + kHeaderLength, [](std::uint8_t b) {
      return b == kMagicV2 || b == kMagicV1;
    }) || f[n - 1] == kMagicV2 || f[n - 1] == kMagicV1 || f[n - 2] == kMagicV2 || f[n - 2] == kMagicV1;
    switch (rng() % 8) {
      case 0: {  // garbage
        const std::size_t g = 1 + rng() % 40;
        for (std::size_t i = 0; i < g; ++i) mix.stream.push_back(byte());
        break;
      }
      case 1:  // corrupted
        f[kHeaderLength + rng() % f[1]] ^= static_cast<std::uint8_t>(1 + rng() % 255);
        if (clean && std::find(f.begin() + 1, f.end(), kMagicV2) != f.end()) break;
        if (clean && std::find(f.begin() + 1, f.end(), kMagicV1) != f.end()) break;
        mix.stream.insert(mix.stream.end(), f.begin(), f.end());
        break;
      case 2: {  // cut short
        // Cut inside the header, the candidate takes its message id from
        // the next bytes, usually an unknown one, and is then skipped by its
        // length with the frames behind it (ParserStats): the clean mix
        // cuts only after the header, where that cannot happen.
        const std::size_t keep = clean ? kHeaderLength + rng() % (n - kHeaderLength) : 1 + rng() % (n - 1);
        mix.stream.insert(mix.stream.end(), f.begin(), f.begin() + static_cast<std::ptrdiff_t>(keep));
        break;
      }
      case 3:  // v1
        if (!clean) mix.stream.insert(mix.stream.end(), kV1HeartbeatFrame.begin(), kV1HeartbeatFrame.end());
        break;
      case 4:  // signed, no verifier
        if (!clean) mix.stream.insert(mix.stream.end(), kSignedHeartbeatFrame.begin(), kSignedHeartbeatFrame.end());
        break;
      case 5: {  // unknown id
        const Bytes u = raw_frame(e, 1, 124, Bytes{1, 2, 3, 4});
        if (!clean || std::none_of(u.begin() + 1, u.end(), [](std::uint8_t b) { return b == 0xFD || b == 0xFE; })) {
          mix.stream.insert(mix.stream.end(), u.begin(), u.end());
        }
        break;
      }
      default:  // good
        if (clean && header_has_magic) break;
        mix.stream.insert(mix.stream.end(), f.begin(), f.end());
        mix.good.push_back(f);
        break;
    }
  }
  // A last good frame, then enough zeros to finish any candidate still open.
  const Bytes last = encode(e, heartbeat(1234));
  mix.stream.insert(mix.stream.end(), last.begin(), last.end());
  mix.good.push_back(last);
  mix.stream.insert(mix.stream.end(), kMaxFrameLength, 0);
  return mix;
}

void check_mix(const Mix& mix, std::mt19937& rng, bool clean) {
  Parser p;
  std::vector<Bytes> delivered;
  std::size_t at = 0;
  while (at < mix.stream.size()) {
    const std::size_t chunk = std::min<std::size_t>(1 + rng() % 300, mix.stream.size() - at);
    p.feed(mix.stream.data() + at, chunk,
           [&](const Frame& f) { delivered.emplace_back(f.raw.begin(), f.raw.begin() + f.raw_length); });
    at += chunk;
    const ParserStats& s = p.stats();
    ASSERT_EQ(s.bytes, at);
    ASSERT_EQ(s.bytes, s.frame_bytes + s.dropped_bytes + s.garbage_bytes + p.pending_bytes());
    ASSERT_LE(p.pending_bytes(), kMaxFrameLength);
  }
  EXPECT_EQ(p.stats().frames, delivered.size());
  // Only frames that were sent come out, in order.
  std::size_t next = 0;
  for (const Bytes& d : delivered) {
    while (next < mix.good.size() && mix.good[next] != d) ++next;
    ASSERT_LT(next, mix.good.size()) << "a frame that was never sent";
    ++next;
  }
  if (clean) {
    EXPECT_EQ(delivered, mix.good);
  }
}

TEST(MavlinkParserProperty, EveryByteInOneBucketOverRandomMixes) {
  std::mt19937 rng(20240601);
  for (int round = 0; round < 200; ++round) {
    const Mix mix = random_mix(rng, 40, false);
    check_mix(mix, rng, false);
    if (HasFatalFailure()) return;
  }
}

TEST(MavlinkParserProperty, CleanMixesDeliverEveryGoodFrame) {
  std::mt19937 rng(7);
  for (int round = 0; round < 200; ++round) {
    const Mix mix = random_mix(rng, 40, true);
    check_mix(mix, rng, true);
    if (HasFatalFailure()) return;
  }
}

TEST(MavlinkParserProperty, SplitDoesNotChangeTheResult) {
  std::mt19937 rng(99);
  const Mix mix = random_mix(rng, 200, false);
  Parser whole;
  std::size_t whole_frames = 0;
  whole.feed(mix.stream.data(), mix.stream.size(), [&](const Frame&) { ++whole_frames; });
  Parser bytewise;
  std::size_t bytewise_frames = 0;
  for (const std::uint8_t b : mix.stream) {
    if (bytewise.push(b)) ++bytewise_frames;
    while (bytewise.poll()) ++bytewise_frames;
  }
  EXPECT_EQ(whole_frames, bytewise_frames);
  EXPECT_EQ(std::memcmp(&whole.stats(), &bytewise.stats(), sizeof(ParserStats)), 0);
}

TEST(MavlinkEncoder, SequenceAdvancesAndWraps) {
  Encoder e(9, 8);
  EXPECT_EQ(e.sysid(), 9);
  EXPECT_EQ(e.compid(), 8);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  for (int i = 0; i < 256; ++i) {
    EXPECT_EQ(e.next_seq(), static_cast<std::uint8_t>(i));
    (void)e.encode(heartbeat(), out);
    EXPECT_EQ(out[4], static_cast<std::uint8_t>(i));
  }
  EXPECT_EQ(e.next_seq(), 0);
  // The 24-bit message id goes out little endian.
  (void)e.frame(0x0A0B0C, 0, Bytes{1}.data(), 1, out);
  EXPECT_EQ(out[7], 0x0C);
  EXPECT_EQ(out[8], 0x0B);
  EXPECT_EQ(out[9], 0x0A);
}

}  // namespace
}  // namespace tgboa::mavlink
