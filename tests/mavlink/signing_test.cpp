// MAVLink 2 message signing (signing.hpp): the 48-bit signature against an
// independent SHA-256 (OpenSSL's libcrypto, here only) and against a frame
// node-mavlink signed; Encoder + Signer frames through a Parser with a
// SigningVerifier; forged, replayed, stale, unsigned and over-many-stream
// frames each dropped into their own counter, with every byte of the
// stream still accounted for.
#include <gtest/gtest.h>
#include <openssl/evp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <random>
#include <set>
#include <thread>
#include <vector>

#include "tgboa/mavlink/codec.hpp"
#include "tgboa/mavlink/messages.hpp"
#include "tgboa/mavlink/signing.hpp"

// Its own namespace: codec_test.cpp, in the same binary, has helpers of the same names that frame differently.
namespace tgboa::mavlink::signing {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A clock tests set (Signer takes a plain function pointer). 10 us units.
std::atomic<std::uint64_t> g_clock{0};
std::uint64_t test_clock() noexcept { return g_clock.load(); }
std::atomic<std::uint64_t> g_peer_clock{0};
std::uint64_t peer_clock() noexcept { return g_peer_clock.load(); }

// 2026-12-16T00:00:00Z in signing units: a plausible "now".
constexpr std::uint64_t kNow = (1797379200ULL - kSigningEpochUnixS) * 100'000ULL;

SecretKey key_of(std::uint8_t fill) {
  SecretKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(fill + 7 * i);
  return k;
}

// SHA-256 from OpenSSL over key + frame + link id + timestamp (48-bit LE), first 6 bytes.
std::array<std::uint8_t, 6> reference_signature(const SecretKey& key, const std::uint8_t* frame, std::size_t n,
                                                std::uint8_t link_id, std::uint64_t timestamp) {
  Bytes message(key.begin(), key.end());
  message.insert(message.end(), frame, frame + n);
  message.push_back(link_id);
  for (int i = 0; i < 6; ++i) message.push_back(static_cast<std::uint8_t>(timestamp >> (8 * i)));
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EXPECT_EQ(EVP_Digest(message.data(), message.size(), digest.data(), &length, EVP_sha256(), nullptr), 1);
  EXPECT_EQ(length, 32U);
  std::array<std::uint8_t, 6> out{};
  std::copy_n(digest.begin(), out.size(), out.begin());
  return out;
}

std::uint64_t timestamp_of(const Bytes& frame) {
  std::uint64_t t = 0;
  const std::size_t at = frame.size() - kSignatureLength + 1;
  for (int i = 5; i >= 0; --i) t = (t << 8) | frame[at + static_cast<std::size_t>(i)];
  return t;
}

template <class M>
Bytes encode(Encoder& e, const M& m) {
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::size_t n = e.encode(m, out);
  return Bytes(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
}

std::vector<Frame> feed(Parser& p, const Bytes& b) {
  std::vector<Frame> got;
  p.feed(b.data(), b.size(), [&](const Frame& f) { got.push_back(f); });
  return got;
}

void expect_accounted(const Parser& p) {
  const ParserStats& s = p.stats();
  EXPECT_EQ(s.bytes, s.frame_bytes + s.dropped_bytes + s.garbage_bytes + p.pending_bytes());
}

// Recomputes the checksum after an edit of the header or payload (what a
// forger does, so that the frame reaches the signature check).
void reseal(Bytes& f, std::uint8_t crc_extra) {
  const std::size_t end = kHeaderLength + f[1];
  const std::uint16_t crc = crc_accumulate(crc_extra, crc16_mcrf4xx(f.data() + 1, end - 1));
  f[end] = static_cast<std::uint8_t>(crc);
  f[end + 1] = static_cast<std::uint8_t>(crc >> 8);
}

SetPositionTargetLocalNed setpoint(float vx) {
  SetPositionTargetLocalNed sp;
  sp.time_boot_ms = 1234;
  sp.vx = vx;
  sp.vy = -0.5F;
  sp.yaw = 0.25F;
  sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
  sp.target_system = 1;
  sp.target_component = 1;
  return sp;
}

Heartbeat heartbeat() {
  Heartbeat h;
  h.type = mav::kTypeQuadrotor;
  h.autopilot = mav::kAutopilotPx4;
  h.custom_mode = 6U << 16;
  h.base_mode = 0x81;
  return h;
}

class Signing : public ::testing::Test {
 protected:
  void SetUp() override {
    g_clock.store(kNow);
    g_peer_clock.store(kNow);
  }
};

TEST_F(Signing, Signature48IsTheFirst48BitsOfSha256OverKeyFrameLinkAndTimestamp) {
  std::mt19937 rng(7);
  for (int round = 0; round < 200; ++round) {
    SecretKey key{};
    for (auto& b : key) b = static_cast<std::uint8_t>(rng());
    Bytes frame(kHeaderLength + 1 + rng() % 255 + kChecksumLength);
    for (auto& b : frame) b = static_cast<std::uint8_t>(rng());
    const auto link = static_cast<std::uint8_t>(rng());
    const std::uint64_t timestamp = ((std::uint64_t{rng()} << 32) | rng()) & kTimestampMask;
    EXPECT_EQ(signature48(key, frame.data(), frame.size(), link, timestamp),
              reference_signature(key, frame.data(), frame.size(), link, timestamp))
        << "round " << round;
  }
}

// node-mavlink 2.3.0 signed this HEARTBEAT (sysid 1, compid 191, seq 10)
// with link 1, key 32 x 0x42, timestamp 2024-01-01 (codec_test.cpp has it too).
const Bytes kNodeSignedHeartbeat = {
    0xfd, 0x09, 0x01, 0x00, 0x0a, 0x01, 0xbf, 0x00, 0x00, 0x00, 0x00, 0x00, 0x06, 0x00, 0x02, 0x0c, 0x89,
    0x04, 0x03, 0xa0, 0xdc, 0x01, 0x00, 0x90, 0xd6, 0x50, 0xd4, 0x19, 0x15, 0xdd, 0xd8, 0x36, 0x9c, 0x7b,
};

TEST_F(Signing, NodeMavlinksSignedFrameVerifies) {
  SecretKey key{};
  key.fill(0x42);
  const std::size_t signed_part = kNodeSignedHeartbeat.size() - kSignatureLength;
  const std::uint64_t t = timestamp_of(kNodeSignedHeartbeat);
  const auto sig = signature48(key, kNodeSignedHeartbeat.data(), signed_part, 1, t);
  EXPECT_TRUE(std::equal(sig.begin(), sig.end(), kNodeSignedHeartbeat.end() - 6));

  g_clock.store(t + 100);  // a receiver whose clock is that day
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  const auto got = feed(p, kNodeSignedHeartbeat);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_TRUE(got[0].is_signed);
  EXPECT_EQ(verifier.stats().accepted, 1U);
  // Today the same frame is a capture over a minute old: refused.
  g_clock.store(kNow);
  Signer today(key, 0, &test_clock);
  SigningVerifier fresh(today, false);
  Parser q;
  q.set_verifier(&fresh);
  EXPECT_TRUE(feed(q, kNodeSignedHeartbeat).empty());
  EXPECT_EQ(q.stats().replayed, 1U);
  EXPECT_EQ(fresh.stats().stale_new_stream, 1U);
  expect_accounted(q);
}

TEST_F(Signing, EncoderSignsEveryFrameAndTheVerifierAcceptsThem) {
  const SecretKey key = key_of(3);
  Signer sender(key, 7, &peer_clock);
  Encoder e(1, 191);
  e.set_signer(&sender);
  EXPECT_TRUE(e.signing());
  Bytes stream;
  std::vector<Bytes> frames;
  for (int i = 0; i < 20; ++i) {
    frames.push_back(i % 2 == 0 ? encode(e, setpoint(static_cast<float>(i))) : encode(e, heartbeat()));
    stream.insert(stream.end(), frames.back().begin(), frames.back().end());
  }
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Bytes& f = frames[i];
    ASSERT_EQ(f[2], kIncompatSigned);
    ASSERT_EQ(f.size(), kHeaderLength + f[1] + kChecksumLength + kSignatureLength);
    EXPECT_EQ(f[f.size() - kSignatureLength], 7);  // link id
    const auto ref = reference_signature(key, f.data(), f.size() - kSignatureLength, 7, timestamp_of(f));
    EXPECT_TRUE(std::equal(ref.begin(), ref.end(), f.end() - 6)) << "frame " << i;
    // The clock does not move here: the signer counts up by one.
    EXPECT_EQ(timestamp_of(f), kNow + i);
  }
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  const auto got = feed(p, stream);
  ASSERT_EQ(got.size(), frames.size());
  for (const Frame& f : got) EXPECT_TRUE(f.is_signed);
  EXPECT_EQ(got[0].as<SetPositionTargetLocalNed>().vx, 0.0F);
  EXPECT_EQ(got[18].as<SetPositionTargetLocalNed>().vx, 18.0F);
  EXPECT_EQ(verifier.stats().accepted, frames.size());
  EXPECT_EQ(p.stats().frames, frames.size());
  EXPECT_EQ(p.stats().frame_bytes, stream.size());
  EXPECT_EQ(p.stats().sequence_gaps, 0U);
  // The receiver's own timestamp follows the newest accepted one.
  EXPECT_EQ(local.local_timestamp(), kNow + frames.size() - 1);
  expect_accounted(p);
  e.set_signer(nullptr);
  EXPECT_EQ(encode(e, heartbeat())[2], 0);
}

TEST_F(Signing, EveryTamperedBitIsABadSignature) {
  const SecretKey key = key_of(9);
  Signer sender(key, 2, &peer_clock);
  Encoder e(1, 1);
  e.set_signer(&sender);
  const Bytes good = encode(e, setpoint(1.5F));
  const std::size_t crc_at = kHeaderLength + good[1];
  int cases = 0;
  for (std::size_t byte = 1; byte < good.size(); ++byte) {
    if (byte == 2 || byte == 7 || byte == 8 || byte == 9 || byte == 1) continue;  // flags, id, length: other paths
    if (byte == crc_at || byte == crc_at + 1) continue;                         // the checksum itself
    for (int bit = 0; bit < 8; ++bit) {
      Bytes f = good;
      f[byte] ^= static_cast<std::uint8_t>(1U << bit);
      if (byte < crc_at) reseal(f, SetPositionTargetLocalNed::kCrcExtra);  // a forger fixes the CRC
      Signer local(key, 0, &test_clock);
      SigningVerifier verifier(local, false);
      Parser p;
      p.set_verifier(&verifier);
      EXPECT_TRUE(feed(p, f).empty()) << "byte " << byte << " bit " << bit;
      EXPECT_EQ(p.stats().bad_signature, 1U) << "byte " << byte << " bit " << bit;
      EXPECT_EQ(p.stats().dropped_bytes, f.size());
      EXPECT_EQ(verifier.stats().bad_signature, 1U);
      EXPECT_EQ(p.peer_count(), 0U);  // a forgery says nothing of the peer's sequence
      expect_accounted(p);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 8 * static_cast<int>(good.size() - 8));  // all but the magic, length, flags, id and CRC
  // The untouched frame passes the same check.
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  EXPECT_EQ(feed(p, good).size(), 1U);
}

TEST_F(Signing, AnotherKeyIsABadSignature) {
  Signer stranger(key_of(1), 0, &peer_clock);
  Encoder e(1, 1);
  e.set_signer(&stranger);
  const Bytes forged = encode(e, setpoint(9.0F));
  Signer local(key_of(2), 0, &test_clock);
  SigningVerifier verifier(local, true);
  Parser p;
  p.set_verifier(&verifier);
  EXPECT_TRUE(feed(p, forged).empty());
  EXPECT_EQ(p.stats().bad_signature, 1U);
  // Not even a HEARTBEAT signed with another key gets through, unsigned ones being allowed.
  EXPECT_TRUE(feed(p, encode(e, heartbeat())).empty());
  EXPECT_EQ(p.stats().bad_signature, 2U);
  EXPECT_EQ(verifier.stats().accepted, 0U);
  expect_accounted(p);
}

TEST_F(Signing, AReplayedFrameIsDroppedAsReplayed) {
  const SecretKey key = key_of(4);
  Signer sender(key, 0, &peer_clock);
  Encoder e(1, 1);
  e.set_signer(&sender);
  const Bytes first = encode(e, setpoint(1.0F));
  const Bytes second = encode(e, setpoint(2.0F));
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  EXPECT_EQ(feed(p, first).size(), 1U);
  EXPECT_TRUE(feed(p, first).empty());  // the same frame again: its timestamp is not newer
  EXPECT_EQ(p.stats().replayed, 1U);
  EXPECT_EQ(feed(p, second).size(), 1U);
  EXPECT_TRUE(feed(p, first).empty());  // an older one after a newer
  EXPECT_EQ(p.stats().replayed, 2U);
  EXPECT_EQ(verifier.stats().replayed, 2U);
  EXPECT_EQ(verifier.stats().accepted, 2U);
  EXPECT_EQ(p.stats().sequence_gaps, 0U);  // replays are not the peer's sequence
  expect_accounted(p);

  // The stream is (sysid, compid, link id): the same timestamp on another link is another stream.
  Signer other_link(key, 1, &peer_clock);
  g_peer_clock.store(kNow);  // the second signer starts from the same clock reading as the first did
  Encoder e2(1, 1);
  e2.set_signer(&other_link);
  const Bytes on_link_1 = encode(e2, setpoint(3.0F));
  EXPECT_EQ(timestamp_of(on_link_1), timestamp_of(first));
  EXPECT_EQ(feed(p, on_link_1).size(), 1U);
}

TEST_F(Signing, TimestampsStrictlyIncreaseWithAStuckOrBackwardClock) {
  Signer s(key_of(5), 0, &test_clock);
  std::uint64_t last = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint64_t t = s.next_timestamp();
    EXPECT_GT(t, last);
    EXPECT_GE(t, kNow);
    last = t;
  }
  g_clock.store(kNow - 500'000);  // NTP stepped the clock back 5 s
  const std::uint64_t after_step = s.next_timestamp();
  EXPECT_EQ(after_step, last + 1);
  g_clock.store(kNow + 10'000'000);  // and forward: the clock wins again
  EXPECT_EQ(s.next_timestamp(), kNow + 10'000'000);
  // An observed (accepted) timestamp ahead of the clock pulls the signer up.
  s.observe(kNow + 20'000'000);
  EXPECT_EQ(s.next_timestamp(), kNow + 20'000'001);
  s.observe(kNow);  // never down
  EXPECT_EQ(s.next_timestamp(), kNow + 20'000'002);
  // At the 48-bit end the timestamp stays there instead of wrapping to 0.
  s.observe(kTimestampMask);
  EXPECT_EQ(s.next_timestamp(), kTimestampMask);
  EXPECT_EQ(s.next_timestamp(), kTimestampMask);
}

TEST_F(Signing, TwoThreadsSharingASignerNeverGetTheSameTimestamp) {
  Signer s(key_of(6), 0, &test_clock);
  constexpr int kEach = 20000;
  std::vector<std::uint64_t> a(kEach), b(kEach);
  std::thread ta([&] {
    for (auto& t : a) t = s.next_timestamp();
  });
  std::thread tb([&] {
    for (int i = 0; i < kEach; ++i) {
      b[static_cast<std::size_t>(i)] = s.next_timestamp();
      if (i % 100 == 0) s.observe(kNow + static_cast<std::uint64_t>(i));  // the receive thread's observe()
    }
  });
  ta.join();
  tb.join();
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()) && std::adjacent_find(a.begin(), a.end()) == a.end());
  EXPECT_TRUE(std::is_sorted(b.begin(), b.end()) && std::adjacent_find(b.begin(), b.end()) == b.end());
  std::set<std::uint64_t> all(a.begin(), a.end());
  all.insert(b.begin(), b.end());
  EXPECT_EQ(all.size(), 2U * kEach);
}

TEST_F(Signing, ANewStreamMoreThanAMinuteBehindIsRefused) {
  const SecretKey key = key_of(8);
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  auto frame_at = [&](std::uint8_t sysid, std::uint64_t t) {
    g_peer_clock.store(t);
    Signer sender(key, 0, &peer_clock);
    Encoder e(sysid, 1);
    e.set_signer(&sender);
    return encode(e, setpoint(1.0F));
  };
  EXPECT_TRUE(feed(p, frame_at(1, kNow - kNewStreamMaxAge - 1)).empty());
  EXPECT_EQ(verifier.stats().stale_new_stream, 1U);
  EXPECT_EQ(p.stats().replayed, 1U);
  // Exactly one minute behind is still accepted, and the stream then exists:
  // its later frames only have to be newer than its last.
  EXPECT_EQ(feed(p, frame_at(2, kNow - kNewStreamMaxAge)).size(), 1U);
  EXPECT_EQ(feed(p, frame_at(2, kNow - kNewStreamMaxAge + 1)).size(), 1U);
  // The local time also moves up to the newest accepted timestamp: a peer a
  // minute ahead of this clock makes a stream at this clock's time stale.
  EXPECT_EQ(feed(p, frame_at(3, kNow + 2 * kNewStreamMaxAge)).size(), 1U);
  EXPECT_TRUE(feed(p, frame_at(4, kNow)).empty());
  EXPECT_EQ(verifier.stats().stale_new_stream, 2U);
  expect_accounted(p);
}

TEST_F(Signing, AReceiverWithoutAClockJudgesNewStreamsByWhatItHasAccepted) {
  g_clock.store(0);  // before 2015: unset
  const SecretKey key = key_of(10);
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  Signer sender(key, 0, &peer_clock);
  Encoder e(1, 1);
  e.set_signer(&sender);
  EXPECT_EQ(feed(p, encode(e, heartbeat())).size(), 1U);  // anything is "recent" to a zero clock
  EXPECT_EQ(local.local_timestamp(), kNow);
  g_peer_clock.store(kNow - kNewStreamMaxAge - 1);
  Signer old(key, 0, &peer_clock);
  Encoder e2(2, 1);
  e2.set_signer(&old);
  EXPECT_TRUE(feed(p, encode(e2, heartbeat())).empty());
  EXPECT_EQ(verifier.stats().stale_new_stream, 1U);
}

TEST_F(Signing, AFullStreamTableRefusesNewStreamsButKeepsTheOld) {
  const SecretKey key = key_of(11);
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  Signer sender(key, 0, &peer_clock);
  std::vector<Encoder> encoders;
  for (std::size_t i = 0; i <= SigningVerifier::kMaxStreams; ++i) {
    encoders.emplace_back(static_cast<std::uint8_t>(1 + i), 1);
    encoders.back().set_signer(&sender);
  }
  for (std::size_t i = 0; i < SigningVerifier::kMaxStreams; ++i) {
    EXPECT_EQ(feed(p, encode(encoders[i], heartbeat())).size(), 1U) << "stream " << i;
  }
  Encoder& extra = encoders.back();
  EXPECT_TRUE(feed(p, encode(extra, heartbeat())).empty());
  EXPECT_EQ(verifier.stats().streams_full, 1U);
  EXPECT_EQ(p.stats().replayed, 1U);
  EXPECT_EQ(feed(p, encode(encoders[0], heartbeat())).size(), 1U);  // a known stream still passes
  EXPECT_EQ(feed(p, encode(encoders[31], heartbeat())).size(), 1U);
  EXPECT_TRUE(feed(p, encode(extra, heartbeat())).empty());
  EXPECT_EQ(verifier.stats().streams_full, 2U);
  EXPECT_EQ(verifier.stats().accepted, SigningVerifier::kMaxStreams + 2);
  expect_accounted(p);
}

TEST_F(Signing, UnsignedFramesAreDroppedUnlessHeartbeatsAreAllowed) {
  Encoder plain(1, 1);
  const Bytes hb = encode(plain, heartbeat());
  const Bytes sp = encode(plain, setpoint(4.0F));
  {
    Signer local(key_of(12), 0, &test_clock);
    SigningVerifier strict(local, false);
    Parser p;
    p.set_verifier(&strict);
    EXPECT_TRUE(feed(p, hb).empty());
    EXPECT_TRUE(feed(p, sp).empty());
    EXPECT_EQ(p.stats().unsigned_dropped, 2U);
    EXPECT_EQ(p.stats().dropped_bytes, hb.size() + sp.size());
    EXPECT_EQ(strict.stats().unsigned_rejected, 2U);
    EXPECT_EQ(p.peer_count(), 0U);
    expect_accounted(p);
  }
  Signer local(key_of(12), 0, &test_clock);
  SigningVerifier lenient(local, true);
  Parser p;
  p.set_verifier(&lenient);
  const auto got = feed(p, hb);
  ASSERT_EQ(got.size(), 1U);
  EXPECT_FALSE(got[0].is_signed);  // the caller must not believe its mode
  EXPECT_TRUE(feed(p, sp).empty());
  EXPECT_EQ(p.stats().unsigned_dropped, 1U);
  EXPECT_EQ(lenient.stats().unsigned_accepted, 1U);
  EXPECT_EQ(lenient.stats().unsigned_rejected, 1U);
  EXPECT_EQ(p.peer_count(), 0U);  // let through, but not the signed stream's sequence
  expect_accounted(p);
  // Without a verifier, unsigned frames are delivered as before.
  Parser open;
  EXPECT_EQ(feed(open, sp).size(), 1U);
}

// On a signed link, MAVLink 1 and unsigned frames of unknown ids are
// dropped as before, but say nothing of a peer's sequence: anyone can send
// them in its name.
TEST_F(Signing, UnsignedFramesOfAnyKindStayOutOfTheSequenceCount) {
  const Bytes v1 = {0xfe, 0x09, 0x09, 0x01, 0x01, 0x00, 0x00, 0x00, 0x06, 0x00,
                    0x02, 0x0c, 0x89, 0x04, 0x03, 0x19, 0x26};  // HEARTBEAT seq 9 (codec_test.cpp)
  Encoder plain(1, 1);
  std::array<std::uint8_t, kMaxFrameLength> out{};
  const std::uint8_t payload[4] = {1, 2, 3, 4};
  const std::size_t n = plain.frame(0xBEEF42, 0, payload, sizeof payload, out);
  const Bytes unknown(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  Signer local(key_of(15), 0, &test_clock);
  SigningVerifier verifier(local, false);
  Parser p;
  p.set_verifier(&verifier);
  EXPECT_TRUE(feed(p, v1).empty());
  EXPECT_TRUE(feed(p, unknown).empty());
  EXPECT_EQ(p.stats().v1_frames, 1U);
  EXPECT_EQ(p.stats().unknown_id, 1U);
  EXPECT_EQ(p.peer_count(), 0U);
  expect_accounted(p);
  // Without a verifier both are tracked, as before.
  Parser open;
  EXPECT_TRUE(feed(open, v1).empty());
  EXPECT_TRUE(feed(open, unknown).empty());
  EXPECT_EQ(open.peer_count(), 1U);
}

// A live stream under attack, in random chunks: every kind of bad frame
// lands in its counter, the good ones all arrive, every byte is accounted.
TEST_F(Signing, AMixedStreamIsSortedIntoItsCountersInAnyChunking) {
  const SecretKey key = key_of(13);
  Signer sender(key, 1, &peer_clock);
  Encoder good(1, 1);
  good.set_signer(&sender);
  Signer stranger(key_of(14), 1, &peer_clock);
  Encoder forger(1, 1);
  forger.set_signer(&stranger);
  Encoder plain(1, 1);
  std::mt19937 rng(3);
  Bytes stream;
  std::vector<Bytes> sent_good;
  std::size_t n_good = 0, n_bad = 0, n_replayed = 0, n_unsigned = 0, n_unsigned_hb = 0;
  for (int i = 0; i < 600; ++i) {
    g_peer_clock.store(kNow + static_cast<std::uint64_t>(i) * 100);
    Bytes f;
    switch (rng() % 5) {
      case 0:
      case 1:
        f = encode(good, setpoint(static_cast<float>(i)));
        sent_good.push_back(f);
        ++n_good;
        break;
      case 2:
        f = encode(forger, setpoint(-100.0F));
        ++n_bad;
        break;
      case 3:
        if (sent_good.empty()) continue;
        f = sent_good[rng() % sent_good.size()];
        ++n_replayed;
        break;
      default:
        if (rng() % 2 == 0) {
          f = encode(plain, heartbeat());
          ++n_unsigned_hb;
        } else {
          f = encode(plain, setpoint(-100.0F));
          ++n_unsigned;
        }
        break;
    }
    stream.insert(stream.end(), f.begin(), f.end());
  }
  Signer local(key, 0, &test_clock);
  SigningVerifier verifier(local, true);
  Parser p;
  p.set_verifier(&verifier);
  std::size_t delivered_signed = 0, delivered_unsigned = 0;
  for (std::size_t at = 0; at < stream.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 97, stream.size() - at);
    p.feed(stream.data() + at, n, [&](const Frame& f) {
      if (f.is_signed) {
        ++delivered_signed;
        EXPECT_GE(f.as<SetPositionTargetLocalNed>().vx, 0.0F);  // the forgeries say -100
      } else {
        ++delivered_unsigned;
        EXPECT_TRUE(f.is<Heartbeat>());
      }
    });
    at += n;
    expect_accounted(p);
  }
  EXPECT_EQ(delivered_signed, n_good);
  EXPECT_EQ(delivered_unsigned, n_unsigned_hb);
  EXPECT_EQ(p.stats().bad_signature, n_bad);
  EXPECT_EQ(p.stats().replayed, n_replayed);
  EXPECT_EQ(p.stats().unsigned_dropped, n_unsigned);
  EXPECT_EQ(p.stats().garbage_bytes, 0U);
  EXPECT_EQ(p.stats().bad_crc, 0U);
  EXPECT_EQ(p.pending_bytes(), 0U);
  EXPECT_GT(n_good, 0U);
  EXPECT_GT(n_bad, 0U);
  EXPECT_GT(n_replayed, 0U);
  EXPECT_GT(n_unsigned, 0U);
}

}  // namespace
}  // namespace tgboa::mavlink::signing
