#!/usr/bin/env node
// MAVLink 2 signing checked by node-mavlink (MavLinkPacketSignature), both ways.
//
//   signed.mjs verify --key HEX [--wrong-key HEX] FILE
//     Splits FILE's frames with MavLinkPacketSplitter/Parser and, for each,
//     prints {msgid, sysid, compid, seq, signed, link_id, timestamp,
//     matches, matches_wrong}: whether node-mavlink's
//     MavLinkPacketSignature.matches() holds for the key (and for the wrong
//     one). Then {summary: true, packets, crc_errors}.
//
//   signed.mjs sign --key HEX --other-key HEX [--link N (3)] [--sysid S (1)] [--compid C (1)]
//                   [--timestamp T (now, 10 us units since 2015)] FILE
//     Writes to FILE frames node-mavlink serializes with incompat flag 0x01
//     and signs (appendSignature: MavLinkPacketSignature.calculate over the
//     raw key), each line {case, key: "right"|"other", msgid, seq, link_id,
//     timestamp, frame_length}:
//       - "right": SET_POSITION_TARGET_LOCAL_NED, HEARTBEAT, COMMAND_LONG,
//         ATTITUDE, timestamps T, T+1, ..;
//       - "other": a SET_POSITION_TARGET_LOCAL_NED signed with --other-key
//         (a fresh timestamp): a receiver must refuse it;
//       - "same_ms": two frames node-mavlink's own protocol.sign() made in
//         one millisecond (link N+1): the same timestamp twice, so a
//         receiver accepts the first and must refuse the second as a replay.
//     Then {summary: true, frames, bytes}.
// Keys are 64 hex digits (a test's key, never a real one).
import { readFileSync, writeFileSync } from 'node:fs';
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, messageClass, makeMessage, parseArgs, stringify,
  keyFromHex, appendSignature, signingNow, SIGNING_EPOCH_MS,
} from './lib.mjs';

const usage = 'usage: signed.mjs verify --key HEX [--wrong-key HEX] FILE\n'
  + '       signed.mjs sign --key HEX --other-key HEX [--link N] [--sysid S] [--compid C] [--timestamp T] FILE\n';
const fail = (why) => {
  process.stderr.write(`signed.mjs: ${why}\n${usage}`);
  process.exit(2);
};
let opts;
try {
  opts = parseArgs(process.argv.slice(2), ['help']);
} catch (e) {
  fail(e.message);
}
if (opts.help) {
  process.stdout.write(usage);
  process.exit(0);
}
const [command, file] = opts._;
if (!file || opts._.length !== 2) fail('give a command and a FILE');
const emit = (obj) => process.stdout.write(`${stringify(obj)}\n`);
let key;
try {
  key = keyFromHex(opts.key ?? '');
} catch (e) {
  fail(`--key: ${e.message}`);
}

if (command === 'verify') {
  const wrong = opts['wrong-key'] ? keyFromHex(opts['wrong-key']) : null;
  let packets = 0;
  let crcErrors = 0;
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors += 1; } });
  const parser = new MavLinkPacketParser();
  splitter.pipe(parser);
  parser.on('data', (packet) => {
    packets += 1;
    const { header, signature } = packet;
    emit({
      msgid: header.msgid, sysid: header.sysid, compid: header.compid, seq: header.seq,
      signed: signature !== null,
      link_id: signature ? signature.linkId : null,
      timestamp: signature ? signature.timestamp : null,
      matches: signature ? signature.matches(key) : false,
      matches_wrong: signature && wrong ? signature.matches(wrong) : false,
    });
  });
  parser.on('end', () => emit({ summary: true, packets, crc_errors: crcErrors }));
  splitter.end(readFileSync(file));
} else if (command === 'sign') {
  let other;
  try {
    other = keyFromHex(opts['other-key'] ?? '');
  } catch (e) {
    fail(`--other-key: ${e.message}`);
  }
  const link = Number(opts.link ?? 3);
  const sysid = Number(opts.sysid ?? 1);
  const compid = Number(opts.compid ?? 1);
  if (![link].every((v) => Number.isInteger(v) && v >= 0 && v <= 254)) fail('--link: 0..254');
  if (![sysid, compid].every((v) => Number.isInteger(v) && v >= 1 && v <= 255)) fail('--sysid/--compid: 1..255');
  let t = opts.timestamp !== undefined ? Number(opts.timestamp) : signingNow();
  if (!Number.isInteger(t) || t < 0 || t >= 2 ** 48) fail('--timestamp: 10 us units, 0 .. 2^48');
  const protocol = new MavLinkProtocolV2(sysid, compid, MavLinkProtocolV2.IFLAG_SIGNED);
  let seq = 0;
  const frames = [];
  const add = (caseName, keyName, msgid, frame) => {
    frames.push(frame);
    const sigAt = frame.length - 13;
    emit({
      case: caseName, key: keyName, msgid, seq: frame[4], link_id: frame[sigAt],
      timestamp: frame.readUIntLE(sigAt + 1, 6), frame_length: frame.length,
    });
  };
  const serialize = (msgid, values) => protocol.serialize(makeMessage(messageClass(msgid), values), seq++);
  const right = [
    ['setpoint velocity+yaw', 84, { time_boot_ms: 1000, vx: 1.25, vy: -0.5, vz: 0.1, yaw: 0.5, type_mask: 2503,
      target_system: 1, target_component: 1, coordinate_frame: 1 }],
    ['heartbeat px4 offboard', 0, { custom_mode: 6 << 16, type: 2, autopilot: 12, base_mode: 129, system_status: 4,
      mavlink_version: 3 }],
    ['command do_set_mode', 76, { param1: 1, param2: 6, command: 176, target_system: 1, target_component: 1 }],
    ['attitude', 30, { time_boot_ms: 2000, roll: 0.1, pitch: -0.2, yaw: 1.5 }],
  ];
  for (const [name, msgid, values] of right) add(name, 'right', msgid, appendSignature(serialize(msgid, values), key, link, t++));
  add('setpoint signed with another key', 'other', 84,
    appendSignature(serialize(84, { time_boot_ms: 3000, vx: 100, type_mask: 3527, target_system: 1,
      target_component: 1, coordinate_frame: 1 }), other, link, t++));
  // node-mavlink's own sign(): milliseconds times 100, so one millisecond, one timestamp.
  const ms = SIGNING_EPOCH_MS + Math.floor(t / 100) + 1;
  for (let i = 0; i < 2; i++) {
    const b = serialize(84, { time_boot_ms: 4000 + i, vx: 0.5, type_mask: 3527, target_system: 1,
      target_component: 1, coordinate_frame: 1 });
    add(`node sign() in one millisecond #${i + 1}`, 'same_ms', 84, protocol.sign(b, link + 1, key, ms));
  }
  const all = Buffer.concat(frames);
  writeFileSync(file, all);
  emit({ summary: true, frames: frames.length, bytes: all.length });
} else {
  fail(`unknown command ${command}`);
}
