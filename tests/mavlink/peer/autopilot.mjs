#!/usr/bin/env node
// A minimal autopilot that speaks MAVLink 2 over UDP the way PX4 SITL does,
// built on node-mavlink, to test tgboa's vehicle link against. Loopback only.
//
//   autopilot.mjs --listen PORT | --connect HOST:PORT
//                 [--seconds S (10)] [--auto-offboard] [--sysid N (1)] [--compid N (1)]
//                 [--key FILE [--link-id N (1)]]
//                 [--bad-input KINDS|all [--bad-rate HZ (20)] [--bad-seed N (1)]
//                  [--bad-start S (0)] [--bad-stop S (none)]]
//
// --listen PORT binds 127.0.0.1:PORT (the peer tgboa reaches with
// `--mavlink udpout://127.0.0.1:PORT`; 0 picks a free port) and, like PX4's
// server mode, sends to whoever sent the last datagram. --connect HOST:PORT
// sends to HOST:PORT (a tgboa `udpin://`) from an ephemeral port.
//
// It sends HEARTBEAT at 1 Hz (MAV_TYPE_QUADROTOR, MAV_AUTOPILOT_PX4,
// base_mode CUSTOM_MODE_ENABLED|SAFETY_ARMED, custom_mode = PX4 main mode
// POSCTL (3 << 16), or OFFBOARD (6 << 16) once setpoints have streamed for
// >= 0.5 s with --auto-offboard, or after MAV_CMD_DO_SET_MODE), and
// LOCAL_POSITION_NED and ATTITUDE at 50 Hz from a kinematic model: as PX4,
// it follows SET_POSITION_TARGET_LOCAL_NED only in OFFBOARD, velocity (or a
// P step toward the commanded position, 1/s, at most 5 m/s) and yaw (or yaw
// rate) from the latest setpoint, and holds when setpoints stop for 0.5 s
// (and leaves OFFBOARD for POSCTL, PX4's offboard-loss failsafe).
// COMMAND_LONG addressed to it gets a COMMAND_ACK (DO_SET_MODE and
// COMPONENT_ARM_DISARM act; SET_MESSAGE_INTERVAL and REQUEST_MESSAGE are
// accepted and ignored; anything else is UNSUPPORTED).
//
// stderr: one JSON line {ready: true, port, ...} once the socket is bound.
// stdout: one JSON summary when it stops (after --seconds, or on SIGTERM /
// SIGINT): messages received per id, CRC errors, setpoints, OBSTACLE_DISTANCE
// samples, heartbeats, commands, mode changes, the final state. Exit 0.
//
// --key FILE (a `tgboa keygen mavlink` file: 32 bytes, raw or hex) signs
// every frame it sends with node-mavlink's MavLinkPacketSignature (link id
// --link-id, 1 by default; timestamps in 10 us units, never repeated) and
// verifies what it hears by the specification's rules (lib.mjs Verifier):
// a frame that is unsigned, signed with another key, or not newer than its
// stream's last is counted (summary `signing`) and not acted on, as a
// signing PX4 ignores it. The signing kinds of --bad-input need it.
//
// --bad-input interleaves bad datagrams into what it sends, HZ of them a
// second, the kinds in turn (bad_input.mjs lists them and the receiver
// counter each must land in), from --bad-start to --bad-stop seconds after
// the first datagram heard (so that a receiver that is still starting, or
// already stopping, misses none of it); the summary's bad_input counts what
// was sent.
import dgram from 'node:dgram';
import { createHash } from 'node:crypto';
import {
  MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, REGISTRY, messageClass, makeMessage,
  fieldsToJson, parseArgs, stringify, readKeyFile, Signer, Verifier,
} from './lib.mjs';
import { makeBadInput, parseKinds } from './bad_input.mjs';

const usage = 'usage: autopilot.mjs --listen PORT | --connect HOST:PORT [--seconds S] [--auto-offboard] '
  + '[--sysid N] [--compid N] [--key FILE [--link-id N]] '
  + '[--bad-input KINDS|all [--bad-rate HZ] [--bad-seed N] [--bad-start S] [--bad-stop S]]\n';
let opts;
try {
  opts = parseArgs(process.argv.slice(2), ['auto-offboard', 'help']);
} catch (e) {
  process.stderr.write(`autopilot.mjs: ${e.message}\n${usage}`);
  process.exit(2);
}
if (opts.help) {
  process.stdout.write(usage);
  process.exit(0);
}
const fail = (why) => {
  process.stderr.write(`autopilot.mjs: ${why}\n${usage}`);
  process.exit(2);
};
if (opts._.length || (opts.listen === undefined) === (opts.connect === undefined)) {
  fail('give exactly one of --listen PORT or --connect HOST:PORT');
}
const seconds = Number(opts.seconds ?? 10);
if (!(seconds > 0 && seconds <= 3600)) fail('--seconds must be in (0, 3600]');
const sysid = Number(opts.sysid ?? 1);
const compid = Number(opts.compid ?? 1);
if (![sysid, compid].every((v) => Number.isInteger(v) && v >= 1 && v <= 255)) fail('--sysid/--compid: 1..255');
let signingKey = null;
if (opts.key !== undefined) {
  try {
    signingKey = readKeyFile(opts.key);
  } catch (e) {
    fail(`--key: ${e.message}`);
  }
}
const linkId = Number(opts['link-id'] ?? 1);
if (!Number.isInteger(linkId) || linkId < 0 || linkId > 255) fail('--link-id: 0..255');
let badKinds = [];
if (opts['bad-input'] !== undefined) {
  try {
    badKinds = parseKinds(opts['bad-input'], signingKey !== null);
  } catch (e) {
    fail(`--bad-input: ${e.message}`);
  }
}
const badRate = Number(opts['bad-rate'] ?? 20);
// Bounded so the bad input never crowds out the 50 Hz telemetry it is mixed into.
if (!(badRate > 0 && badRate <= 200)) fail('--bad-rate must be in (0, 200]');
const badSeed = Number(opts['bad-seed'] ?? 1);
if (!Number.isInteger(badSeed) || badSeed < 0) fail('--bad-seed: a non-negative integer');
const badStart = Number(opts['bad-start'] ?? 0);
const badStop = Number(opts['bad-stop'] ?? Infinity);
if (!(badStart >= 0 && badStop > badStart)) fail('--bad-start/--bad-stop: 0 <= start < stop');
const parsePort = (text) => {
  const p = Number(text);
  if (!Number.isInteger(p) || p < 0 || p > 65535) fail(`bad port ${text}`);
  return p;
};
let remote = null;  // {address, port}
let listenPort = null;
if (opts.listen !== undefined) {
  listenPort = parsePort(opts.listen);
} else {
  const m = /^(.*):(\d+)$/.exec(opts.connect);
  if (!m) fail('--connect needs HOST:PORT');
  const host = m[1] === 'localhost' ? '127.0.0.1' : m[1];
  // Test traffic stays on this machine.
  if (!/^127\.\d+\.\d+\.\d+$/.test(host)) fail('--connect: loopback addresses (127.x.x.x, localhost) only');
  remote = { address: host, port: parsePort(m[2]) };
  if (remote.port === 0) fail('--connect: port 0');
}

// PX4 constants (px4_custom_mode.h) and MAVLink enums used here.
const PX4_POSCTL = 3 << 16;
const PX4_OFFBOARD = 6 << 16;
const MODE_FLAG_CUSTOM = 1;
const MODE_FLAG_ARMED = 128;
const SETPOINT_TIMEOUT_S = 0.5;
const OFFBOARD_AFTER_S = 0.5;
const MAX_SPEED = 5;  // m/s toward a position setpoint
const MAX_RECORDED_SETPOINTS = 20000;
const RATE_HZ = 50;

const t0 = process.hrtime.bigint();
const now = () => Number(process.hrtime.bigint() - t0) / 1e9;
const round3 = (x) => Math.round(x * 1000) / 1000;

// --- State.
const state = { x: 0, y: 0, z: 0, vx: 0, vy: 0, vz: 0, yaw: 0, yawspeed: 0 };
let customMode = PX4_POSCTL;
let armed = true;
const modeChanges = [];
let setpoint = null;          // latest applicable setpoint: {fields, t, origin}
let streamStart = null;       // first setpoint of the current uninterrupted stream
const received = {};
const sent = {};
let crcErrors = 0;
let setpointCount = 0;
let setpointsDropped = 0;
let setpointMaxGap = 0;
let lastSetpointT = null;
const setpoints = [];
const MAX_RECORDED_OBSTACLES = 2000;
const obstacle = { count: 0, first: null, last: null, max_gap: 0, samples: [] };
const heartbeats = { count: 0, distinct: [] };
let startPosition = null;   // where the model was when the first setpoint came
let lastSetpointPosition = null;  // ... and when the last one came
const commands = [];
let acksReceived = 0;

const setMode = (mode, why) => {
  if (mode === customMode) return;
  customMode = mode;
  modeChanges.push({ t: round3(now()), custom_mode: mode, why });
};

// --- Sending.
const socket = dgram.createSocket('udp4');
const protocol = new MavLinkProtocolV2(sysid, compid, signingKey ? MavLinkProtocolV2.IFLAG_SIGNED : 0);
const signer = signingKey ? new Signer(signingKey, linkId) : null;
const verifier = signingKey ? new Verifier(signingKey) : null;
const signingCounts = { ok: 0, unsigned: 0, bad_signature: 0, replayed: 0, stale: 0 };
// The autopilot's own signed frames, for --bad-input replay: its first
// HEARTBEAT (POSCTL: a receiver that took it again would think the mode
// changed) and the last second of positions, with when they went out.
let firstHeartbeat = null;
const recentPositions = [];
let seq = 0;
const nextSeq = () => {
  const s = seq;
  seq = (seq + 1) & 0xff;
  return s;
};
const send = (msgid, values) => {
  if (!remote) return;  // listening, and nobody has spoken yet
  let frame = protocol.serialize(makeMessage(messageClass(msgid), values), nextSeq());
  if (signer) {
    frame = signer.sign(frame);
    if (msgid === 0 && firstHeartbeat === null) firstHeartbeat = frame;
    if (msgid === 32) {
      recentPositions.push({ t: now(), frame });
      if (recentPositions.length > RATE_HZ) recentPositions.shift();
    }
  }
  sent[msgid] = (sent[msgid] ?? 0) + 1;
  socket.send(frame, remote.port, remote.address);
};
const capturedBefore = (seconds) => {
  const t = now() - seconds;
  for (let i = recentPositions.length - 1; i >= 0; i--) if (recentPositions[i].t <= t) return recentPositions[i].frame;
  return null;
};
const signingBad = signingKey ? {
  // An attacker's key: not the link's.
  otherKey: createHash('sha256').update('not the link key').digest(),
  linkId,
  firstHeartbeat: () => firstHeartbeat,
  capturedBefore,
} : null;
const badInput = badKinds.length ? makeBadInput({
  kinds: badKinds, seed: badSeed, sysid, compid, mainSeq: nextSeq, signing: signingBad,
}) : null;
let firstHeardT = null;  // the first datagram from the peer
const sendBadInput = () => {
  if (!remote || !badInput) return;
  const since = firstHeardT === null ? -1 : now() - firstHeardT;
  if (since < badStart || since >= badStop) return;
  for (const { bytes } of badInput.next(timeBootMs())) socket.send(bytes, remote.port, remote.address);
};
const timeBootMs = () => Math.floor(now() * 1000) >>> 0;

const sendHeartbeat = () => send(0, {
  custom_mode: customMode, type: 2, autopilot: 12,
  base_mode: MODE_FLAG_CUSTOM | (armed ? MODE_FLAG_ARMED : 0), system_status: 4, mavlink_version: 3,
});
const sendTelemetry = () => {
  const t = timeBootMs();
  send(32, { time_boot_ms: t, x: state.x, y: state.y, z: state.z, vx: state.vx, vy: state.vy, vz: state.vz });
  send(30, { time_boot_ms: t, roll: 0, pitch: 0, yaw: state.yaw, rollspeed: 0, pitchspeed: 0, yawspeed: state.yawspeed });
};

// --- Receiving.
const forUs = (targetSystem, targetComponent) =>
  (targetSystem === 0 || targetSystem === sysid) && (targetComponent === 0 || targetComponent === compid);

const BODY_FRAMES = new Set([8, 9, 12]);  // BODY_NED, BODY_OFFSET_NED, BODY_FRD: yaw-rotated
const OFFSET_FRAMES = new Set([7, 8, 9, 12]);  // positions relative to the vehicle at receipt

const position = () => ({ x: state.x, y: state.y, z: state.z });

function onSetpoint(f, t, header) {
  setpointCount += 1;
  if (!startPosition) startPosition = position();
  lastSetpointPosition = position();
  if (lastSetpointT !== null) setpointMaxGap = Math.max(setpointMaxGap, t - lastSetpointT);
  if (lastSetpointT === null || t - lastSetpointT > SETPOINT_TIMEOUT_S) streamStart = t;
  lastSetpointT = t;
  const record = {
    t: round3(t), sysid: header.sysid, compid: header.compid, type_mask: f.type_mask, frame: f.coordinate_frame,
    target_system: f.target_system, target_component: f.target_component,
    x: f.x, y: f.y, z: f.z, vx: f.vx, vy: f.vy, vz: f.vz, afx: f.afx, afy: f.afy, afz: f.afz,
    yaw: f.yaw, yaw_rate: f.yaw_rate, offboard: customMode === PX4_OFFBOARD,
  };
  if (setpoints.length < MAX_RECORDED_SETPOINTS) setpoints.push(record); else setpointsDropped += 1;
  if (!forUs(f.target_system, f.target_component)) return;
  setpoint = { f, t, origin: { x: state.x, y: state.y, z: state.z, yaw: state.yaw } };
}

function onCommand(f, header, t) {
  commands.push({
    t: round3(t), sysid: header.sysid, compid: header.compid, command: f.command,
    params: [f.param1, f.param2, f.param3, f.param4, f.param5, f.param6, f.param7],
    target_system: f.target_system, target_component: f.target_component, confirmation: f.confirmation,
  });
  if (!forUs(f.target_system, f.target_component)) return;
  let result = 3;  // MAV_RESULT_UNSUPPORTED
  if (f.command === 176) {  // MAV_CMD_DO_SET_MODE: param1 base mode, param2 PX4 main mode, param3 sub mode
    if ((f.param1 & MODE_FLAG_CUSTOM) && (f.param2 === 3 || f.param2 === 6)) {
      setMode(((f.param2 & 0xff) << 16) | ((f.param3 & 0xff) << 24), 'DO_SET_MODE');
      result = 0;
    } else {
      result = 2;  // DENIED: not a mode this model has
    }
  } else if (f.command === 400) {  // MAV_CMD_COMPONENT_ARM_DISARM
    armed = f.param1 === 1;
    result = 0;
  } else if (f.command === 511 || f.command === 512) {  // SET_MESSAGE_INTERVAL, REQUEST_MESSAGE
    result = 0;
  }
  send(77, { command: f.command, result, target_system: header.sysid, target_component: header.compid });
}

const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors += 1; } });
const parser = new MavLinkPacketParser();
splitter.pipe(parser);
parser.on('data', (packet) => {
  const { header } = packet;
  if (verifier) {
    const verdict = verifier.check(packet);
    signingCounts[verdict] += 1;
    if (verdict !== 'ok') return;  // not the key's, or a replay: not acted on
  }
  received[header.msgid] = (received[header.msgid] ?? 0) + 1;
  const clazz = REGISTRY[header.msgid];
  if (!clazz) return;
  const f = fieldsToJson(clazz, packet.protocol.data(packet.payload, clazz));
  const t = now();
  switch (header.msgid) {
    case 0: {
      heartbeats.count += 1;
      const key = (d) => d.sysid === header.sysid && d.compid === header.compid && d.type === f.type
        && d.autopilot === f.autopilot;
      const d = heartbeats.distinct.find(key);
      if (d) {
        d.count += 1;
        d.max_gap = round3(Math.max(d.max_gap, t - d.last_t));
        d.last_t = round3(t);
      } else if (heartbeats.distinct.length < 32) {
        heartbeats.distinct.push({
          sysid: header.sysid, compid: header.compid, type: f.type, autopilot: f.autopilot,
          base_mode: f.base_mode, system_status: f.system_status, mavlink_version: f.mavlink_version, count: 1,
          first_t: round3(t), last_t: round3(t), max_gap: 0,
        });
      }
      break;
    }
    case 84: onSetpoint(f, t, header); break;
    case 330: {
      obstacle.count += 1;
      const sample = { t: round3(t), sysid: header.sysid, compid: header.compid, ...f };
      if (obstacle.last) obstacle.max_gap = round3(Math.max(obstacle.max_gap, t - obstacle.last.t));
      if (!obstacle.first) obstacle.first = sample;
      obstacle.last = sample;
      if (obstacle.samples.length < MAX_RECORDED_OBSTACLES) obstacle.samples.push(sample);
      break;
    }
    case 76: onCommand(f, header, t); break;
    case 77: acksReceived += 1; break;
    default: break;
  }
});

socket.on('message', (msg, rinfo) => {
  if (firstHeardT === null) firstHeardT = now();
  if (listenPort !== null) remote = { address: rinfo.address, port: rinfo.port };
  splitter.write(msg);
});
socket.on('error', (err) => {
  process.stderr.write(`autopilot.mjs: ${err.message}\n`);
  process.exit(1);
});

// --- The model, at 50 Hz.
const wrap = (a) => Math.atan2(Math.sin(a), Math.cos(a));
let lastTick = now();
function step() {
  const t = now();
  const dt = Math.min(t - lastTick, 0.2);
  lastTick = t;
  const fresh = setpoint !== null && t - setpoint.t <= SETPOINT_TIMEOUT_S;
  if (opts['auto-offboard'] && customMode !== PX4_OFFBOARD && fresh && streamStart !== null
      && t - streamStart >= OFFBOARD_AFTER_S) {
    setMode(PX4_OFFBOARD, 'setpoints for 0.5 s (--auto-offboard)');
  }
  if (customMode === PX4_OFFBOARD && !fresh) setMode(PX4_POSCTL, 'offboard setpoints lost');

  let v = [0, 0, 0];
  let yawspeed = 0;
  if (customMode === PX4_OFFBOARD && fresh && armed) {
    const { origin } = setpoint;
    // NaN (which senders use for "ignored") and infinities act as zero here.
    const f = Object.fromEntries(Object.entries(setpoint.f)
      .map(([k, x]) => [k, typeof x === 'number' && Number.isFinite(x) ? x : 0]));
    const yawGiven = typeof setpoint.f.yaw === 'number' && Number.isFinite(setpoint.f.yaw);
    const mask = f.type_mask;
    const body = BODY_FRAMES.has(f.coordinate_frame);
    const c = Math.cos(body ? state.yaw : 0);
    const s = Math.sin(body ? state.yaw : 0);
    const rotate = (a, b) => [c * a - s * b, s * a + c * b];
    if ((mask & (8 | 16 | 32)) === 0) {
      const [n, e] = rotate(f.vx, f.vy);
      v = [n, e, f.vz];
    } else if ((mask & (1 | 2 | 4)) === 0) {
      let target = [f.x, f.y, f.z];
      if (OFFSET_FRAMES.has(f.coordinate_frame)) {
        const co = Math.cos(origin.yaw);
        const so = Math.sin(origin.yaw);
        const [n, e] = body ? [co * f.x - so * f.y, so * f.x + co * f.y] : [f.x, f.y];
        target = [origin.x + n, origin.y + e, origin.z + f.z];
      }
      v = [target[0] - state.x, target[1] - state.y, target[2] - state.z];
      const norm = Math.hypot(...v);
      if (norm > MAX_SPEED) v = v.map((x) => (x * MAX_SPEED) / norm);
    }
    if ((mask & 1024) === 0 && yawGiven) {
      // Yaw follows the commanded yaw, first order with a 0.2 s time constant.
      const err = wrap(f.yaw - state.yaw);
      yawspeed = dt > 0 ? (err * Math.min(1, dt / 0.2)) / dt : 0;
    } else if ((mask & 2048) === 0) {
      yawspeed = f.yaw_rate;
    }
  }
  [state.vx, state.vy, state.vz] = v;
  state.x += v[0] * dt;
  state.y += v[1] * dt;
  state.z += v[2] * dt;
  state.yawspeed = yawspeed;
  state.yaw = wrap(state.yaw + yawspeed * dt);
  sendTelemetry();
}

let ticks = 0;
let timer = null;
let badTimer = null;
let stopped = false;
function stop(why) {
  if (stopped) return;
  stopped = true;
  if (timer) clearInterval(timer);
  if (badTimer) clearInterval(badTimer);
  const summary = {
    stopped_by: why,
    seconds: round3(now()),
    sysid, compid,
    listen: listenPort !== null ? socket.address().port : null,
    remote: remote ? `${remote.address}:${remote.port}` : null,
    received,
    received_total: Object.values(received).reduce((a, b) => a + b, 0),
    crc_errors: crcErrors,
    unknown: splitter.unknownPackagesCount,
    sent,
    heartbeats,
    setpoints: {
      count: setpointCount, recorded: setpoints.length, dropped: setpointsDropped,
      max_gap: round3(setpointMaxGap), samples: setpoints,
    },
    obstacle_distance: obstacle,
    commands,
    acks_received: acksReceived,
    mode: { custom_mode: customMode, armed, changes: modeChanges },
    state: { ...state },
    // NED, metres, of the model: where it stood at the first setpoint, at
    // the last one (the sender's last view of it), and at the end.
    start_position: startPosition,
    position_at_last_setpoint: lastSetpointPosition,
    final_position: position(),
    signing: signingKey ? { enabled: true, link_id: linkId, ...signingCounts } : { enabled: false },
    bad_input: badInput ? {
      rate_hz: badRate, seed: badSeed, start_s: badStart, stop_s: Number.isFinite(badStop) ? badStop : null,
      ...badInput.summary(),
    } : null,
  };
  try { socket.close(); } catch { /* already closed */ }
  process.stdout.write(`${stringify(summary)}\n`, () => process.exit(0));
}
process.on('SIGTERM', () => stop('SIGTERM'));
process.on('SIGINT', () => stop('SIGINT'));

const start = () => {
  const addr = socket.address();
  process.stderr.write(`${stringify({ ready: true, address: addr.address, port: addr.port, sysid, compid,
    remote: remote ? `${remote.address}:${remote.port}` : null })}\n`);
  timer = setInterval(() => {
    ticks += 1;
    if (ticks % RATE_HZ === 0) sendHeartbeat();
    step();
  }, 1000 / RATE_HZ);
  if (badInput) badTimer = setInterval(sendBadInput, 1000 / badRate);
  sendHeartbeat();
  setTimeout(() => stop('seconds'), seconds * 1000);
};
socket.bind(listenPort ?? 0, '127.0.0.1', start);
