// Bad input for a MAVLink receiver, one kind per datagram, each counted, and
// built so that the receiver's parser counter it must land in is known
// exactly (tgboa's: include/tgboa/mavlink/codec.hpp, ParserStats):
//
//   kind          what is sent                                        tgboa counter
//   random        1..48 random bytes, never 0xFD/0xFE                 garbage_bytes
//   bad_crc       LOCAL_POSITION_NED (x = 100 m), checksum wrong      bad_crc
//   cut           LOCAL_POSITION_NED (x = 100 m) cut in its payload   bad_crc (completed by the next datagram's bytes)
//   v1            LOCAL_POSITION_NED (x = 100 m) as MAVLink 1         v1_frames
//   unknown_id    SYS_STATUS (1), or a made-up id 0xBEEF42            unknown_id
//   signed        LOCAL_POSITION_NED (x = 100 m), signed              signed_dropped
//   overlong      HEARTBEAT (disarmed, POSCTL) with len 200 > 9       truncated
//   bad_incompat  LOCAL_POSITION_NED (x = 100 m), incompat flag 0x02  unknown_incompat
//   foreign       sysid 42: LOCAL_POSITION_NED (x = 100 m),           foreign_frames (delivered, not the target's)
//                 HEARTBEAT (disarmed, POSCTL), ATTITUDE (yaw 3)
//
// A parser rejects a bad_crc, cut, overlong or bad_incompat candidate and
// scans every byte after its start byte again; a magic byte in there would
// start a second candidate and be counted again (or, as v1 or unknown id,
// swallow the real frames behind it). So those frames, and the random
// bytes, are built without 0xFD/0xFE after the start byte (values nudged
// until they are): each one then lands in exactly one counter and all its
// bytes are garbage (garbage_bytes_expected). v1, unknown_id and signed
// frames are consumed whole by their length and need no such care; they
// carry the autopilot's own sequence numbers (a receiver tracks sequence
// over them), the rejected ones a separate counter.
//
// Every forged state claims the vehicle is 100 m north: a receiver that
// took one would fly from the wrong place, which the tests can see.
//
// With a signing key (autopilot.mjs --key), the kinds of an attacker on a
// signed link (SIGNED_KINDS; `all` means these then):
//
//   kind                what is sent                                     tgboa counter
//   unsigned            LOCAL_POSITION_NED (x = 100 m), not signed       unsigned_dropped
//   unsigned_heartbeat  HEARTBEAT (disarmed, POSCTL), not signed         unsigned_dropped, or with
//                                                                        accept_unsigned_heartbeat let
//                                                                        through and not believed
//   other_key           LOCAL_POSITION_NED (x = 100 m), signed with      bad_signature
//                       another key, a fresh timestamp
//   replay              a signed frame the autopilot sent before, again: replayed
//                       its first HEARTBEAT (POSCTL) and its position
//                       of >= 0.2 s ago, in turn
//
// They carry sequence numbers of their own: a receiver tracks the signed
// stream's sequence over what it accepted only.
import {
  MavLinkProtocolV1, MavLinkProtocolV2, MavLinkPacketSignature, x25crc, messageClass, makeMessage, Signer,
} from './lib.mjs';

export const KINDS = ['random', 'bad_crc', 'cut', 'v1', 'unknown_id', 'signed', 'overlong', 'bad_incompat', 'foreign'];
export const SIGNED_KINDS = ['unsigned', 'unsigned_heartbeat', 'other_key', 'replay'];
export const COUNTER = {
  unsigned: 'unsigned_dropped',
  unsigned_heartbeat: 'unsigned_dropped',
  other_key: 'bad_signature',
  replay: 'replayed',
  random: 'garbage_bytes',
  bad_crc: 'bad_crc',
  cut: 'bad_crc',
  v1: 'v1_frames',
  unknown_id: 'unknown_id',
  signed: 'signed_dropped',
  overlong: 'truncated',
  bad_incompat: 'unknown_incompat',
  foreign: 'foreign_frames',
};
// Rejected and rescanned: all of their bytes end as garbage.
const REJECTED = new Set(['random', 'bad_crc', 'cut', 'overlong', 'bad_incompat']);

export const FORGED_NORTH_M = 100;
const FOREIGN_SYSID = 42;
const MADE_UP_MSGID = 0xBEEF42;
const SIGNING_KEY = MavLinkPacketSignature.key('tgboa live_mavlink_test');

// mulberry32: a small seeded PRNG, so a run's random bytes can be replayed.
function prng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6D2B79F5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

const isMagic = (b) => b === 0xFD || b === 0xFE;
const cleanFrom = (buf, from) => {
  for (let i = from; i < buf.length; i++) if (isMagic(buf[i])) return false;
  return true;
};

// parseKinds('all' | 'a,b', signing) -> kinds; throws on an unknown kind,
// and on a signing kind without a key.
export function parseKinds(text, signing = false) {
  if (text === 'all') return signing ? [...SIGNED_KINDS] : [...KINDS];
  const kinds = text.split(',').filter(Boolean);
  for (const k of kinds) {
    if (SIGNED_KINDS.includes(k) && !signing) throw new Error(`${k} needs --key`);
    if (!KINDS.includes(k) && !SIGNED_KINDS.includes(k)) {
      throw new Error(`unknown bad input kind ${k} (${[...KINDS, ...SIGNED_KINDS].join(', ')}, all)`);
    }
  }
  return kinds;
}

// The generator: next(now_s, seq) returns the next datagram(s) of the
// rotation ([{kind, bytes}]); summary() the counts. `mainSeq` hands out the
// autopilot's own sequence numbers (unknown ids are real traffic of the
// autopilot, as PX4's SYS_STATUS is). `signing` (with --key): {otherKey,
// linkId, firstHeartbeat(), capturedBefore(seconds)}: the key an attacker
// signs with, and the autopilot's own signed frames to replay.
export function makeBadInput({ kinds, seed, sysid, compid, mainSeq, signing = null }) {
  const rand = prng(seed);
  const counts = Object.fromEntries(kinds.map((k) => [k, { sent: 0, frames: 0, bytes: 0, counter: COUNTER[k] }]));
  let turn = 0;
  let badSeq = 0;
  let foreignSeq = 0;
  let foreignTurn = 0;
  let unknownTurn = 0;
  let garbageExpected = 0;

  const forgedPosition = (tMs, k) => ({
    time_boot_ms: (tMs + k) >>> 0, x: FORGED_NORTH_M + (k % 7) * 0.01, y: 0, z: -5, vx: 0, vy: 0, vz: 0,
  });
  // A frame of `protocol` whose bytes after the start byte hold no magic
  // byte (the sequence number and timestamp are nudged until they do not).
  const cleanFrame = (protocol, msgid, values, tMs, { check = (b) => cleanFrom(b, 1) } = {}) => {
    for (let k = 0; k < 4096; k++) {
      const seq = (badSeq + k) & 0xff;
      if (isMagic(seq)) continue;
      const frame = protocol.serialize(makeMessage(messageClass(msgid), values(tMs, k)), seq);
      if (check(frame)) {
        badSeq = (seq + 1) & 0xff;
        return frame;
      }
    }
    throw new Error(`no clean frame for message ${msgid}`);
  };
  const v2 = new MavLinkProtocolV2(sysid, compid);
  const v2Incompat = new MavLinkProtocolV2(sysid, compid, 0x02);
  const v2Signed = new MavLinkProtocolV2(sysid, compid, MavLinkProtocolV2.IFLAG_SIGNED);
  const v1 = new MavLinkProtocolV1(sysid, compid);
  const foreign = new MavLinkProtocolV2(FOREIGN_SYSID, 1);
  const attacker = signing ? new Signer(signing.otherKey, signing.linkId) : null;
  let replayTurn = 0;
  let attackSeq = 0;
  const nextAttackSeq = () => {
    const q = attackSeq;
    attackSeq = (attackSeq + 1) & 0xff;
    return q;
  };
  const disarmedPosctl = () => ({
    custom_mode: 3 << 16, type: 2, autopilot: 12, base_mode: 1, system_status: 4, mavlink_version: 3,
  });

  const build = {
    random: () => {
      const n = 1 + Math.floor(rand() * 48);
      const b = Buffer.alloc(n);
      for (let i = 0; i < n; i++) {
        let x = Math.floor(rand() * 256);
        if (isMagic(x)) x = 0x55;
        b[i] = x;
      }
      return [b];
    },
    bad_crc: (tMs) => {
      const f = cleanFrame(v2, 32, forgedPosition, tMs);
      const n = f.length;
      const good = f.readUInt16LE(n - 2);
      for (let x = 1; x < 0x10000; x++) {
        const crc = good ^ x;
        if (!isMagic(crc & 0xff) && !isMagic(crc >> 8)) {
          f.writeUInt16LE(crc, n - 2);
          return [f];
        }
      }
      throw new Error('no clean bad checksum');
    },
    cut: (tMs) => {
      const f = cleanFrame(v2, 32, forgedPosition, tMs);
      // Past the 10-byte header: the length and message id are the real
      // ones, so the parser waits for the rest and the checksum fails.
      return [Buffer.from(f.subarray(0, 10 + Math.floor(f[1] / 2)))];
    },
    // Consumed whole, so tracked by sequence: on the autopilot's own counter.
    v1: (tMs) => [v1.serialize(makeMessage(messageClass(32), forgedPosition(tMs, 0)), mainSeq())],
    unknown_id: (tMs) => {
      unknownTurn += 1;
      if (unknownTurn % 2 === 1) {
        const msg = makeMessage(messageClass(1), {
          onboard_control_sensors_present: 0x3fffff, voltage_battery: 16000, battery_remaining: 80, load: 300,
        });
        return [v2.serialize(msg, mainSeq())];
      }
      // An id no dialect has: framed by hand, CRC over its bytes with CRC_EXTRA 0.
      const payload = Buffer.from([1, 2, 3, 4, 5, 6, 7, 8]);
      const f = Buffer.alloc(10 + payload.length + 2);
      f.writeUInt8(0xFD, 0);
      f.writeUInt8(payload.length, 1);
      f.writeUInt8(mainSeq(), 4);
      f.writeUInt8(sysid, 5);
      f.writeUInt8(compid, 6);
      f.writeUIntLE(MADE_UP_MSGID, 7, 3);
      payload.copy(f, 10);
      f.writeUInt16LE(x25crc(f, 1, 2, 0), f.length - 2);
      return [f];
    },
    signed: (tMs) => {
      const f = v2Signed.serialize(makeMessage(messageClass(32), forgedPosition(tMs, 0)), mainSeq());
      return [v2Signed.sign(f, 1, SIGNING_KEY)];
    },
    overlong: (tMs) => {
      const f = cleanFrame(v2, 0, disarmedPosctl, tMs, {
        check: (b) => {
          const c = Buffer.from(b);
          c[1] = 200;
          return cleanFrom(c, 1);
        },
      });
      f[1] = 200;  // HEARTBEAT's max_length is 9
      return [f];
    },
    bad_incompat: (tMs) => [cleanFrame(v2Incompat, 32, forgedPosition, tMs)],
    foreign: (tMs) => {
      foreignTurn += 1;
      const seq = foreignSeq;
      foreignSeq = (foreignSeq + 1) & 0xff;
      switch (foreignTurn % 3) {
        case 0: return [foreign.serialize(makeMessage(messageClass(0), disarmedPosctl()), seq)];
        case 1: return [foreign.serialize(makeMessage(messageClass(32), forgedPosition(tMs, 0)), seq)];
        default: return [foreign.serialize(makeMessage(messageClass(30), { time_boot_ms: tMs, yaw: 3 }), seq)];
      }
    },
  };

  build.unsigned = (tMs) => [v2.serialize(makeMessage(messageClass(32), forgedPosition(tMs, 0)), nextAttackSeq())];
  build.unsigned_heartbeat = () => [v2.serialize(makeMessage(messageClass(0), disarmedPosctl()), nextAttackSeq())];
  build.other_key = (tMs) => [attacker.sign(
    v2Signed.serialize(makeMessage(messageClass(32), forgedPosition(tMs, 0)), nextAttackSeq()))];
  build.replay = () => {
    replayTurn += 1;
    const f = replayTurn % 2 === 1 ? signing.firstHeartbeat() : signing.capturedBefore(0.2);
    return f ? [Buffer.from(f)] : [];
  };

  return {
    next(tMs) {
      const kind = kinds[turn % kinds.length];
      turn += 1;
      const datagrams = build[kind](tMs);
      if (datagrams.length === 0) return [];  // nothing to replay yet: not sent, not counted
      const c = counts[kind];
      c.sent += 1;
      for (const d of datagrams) {
        c.bytes += d.length;
        if (kind !== 'random') c.frames += 1;
        if (REJECTED.has(kind)) garbageExpected += d.length;
      }
      return datagrams.map((bytes) => ({ kind, bytes }));
    },
    summary() {
      return { kinds: counts, garbage_bytes_expected: garbageExpected, forged_north_m: FORGED_NORTH_M,
        foreign_sysid: FOREIGN_SYSID };
    },
  };
}
