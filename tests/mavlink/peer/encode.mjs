#!/usr/bin/env node
// Encodes, with node-mavlink (MavLinkProtocolV2.serialize), a fixed sequence
// of MAVLink 2 frames covering every message tgboa speaks, and writes them
// back to back to FILE. node-mavlink truncates trailing zero bytes of the
// payload (even to an empty payload, see "all_zero" below), so the cases
// include zero last fields and zero or partly set extensions.
//
// stdout, one JSON object a line:
//   per frame:  {case, msgid, name, sysid, compid, seq, payload_length,
//                offset, frame_length, frame_hex, fields{common.xml names}}
//   at the end: {summary: true, frames, bytes}
// `fields` are the values given to node-mavlink, every field of the message
// (extensions included, zero when not set): floats before float32 rounding
// (compare as float32), NaN as "NaN", uint64 as exact JSON integers.
import { writeFileSync } from 'node:fs';
import { MavLinkProtocolV2, messageClass, makeMessage, fieldsToJson, stringify } from './lib.mjs';

const args = process.argv.slice(2);
if (args.length !== 1 || args[0].startsWith('--')) {
  process.stderr.write('usage: encode.mjs FILE\n');
  process.exit(args.includes('--help') ? 0 : 2);
}

// Senders: an autopilot, a ground station, an onboard computer. Each has
// its own sequence number; the third starts near 255 so it wraps.
const senders = {
  autopilot: { sysid: 1, compid: 1, seq: 0 },
  gcs: { sysid: 255, compid: 190, seq: 17 },
  companion: { sysid: 42, compid: 197, seq: 252 },
};

const distancesMixed = Array.from({ length: 72 }, (_, i) => {
  if (i % 9 === 0) return 65535;  // UINT16_MAX: unknown / no coverage
  if (i % 7 === 0) return 2001;   // max_distance + 1: free
  return 30 + i * 25;             // cm
});
const distancesNearTail = Array.from({ length: 72 }, (_, i) => (i < 40 ? 500 + i : 0));
const covariance = (scale) => Array.from({ length: 21 }, (_, i) => (i + 1) * scale);

// [case name, sender, message id, values (common.xml names; unset fields are zero)].
// POSITION_TARGET_TYPEMASK: 2503 velocity+yaw, 2552 position+yaw, 3527 velocity only.
const cases = [
  ['heartbeat px4 offboard armed', 'autopilot', 0,
    { custom_mode: 6 << 16, type: 2, autopilot: 12, base_mode: 1 | 128, system_status: 4, mavlink_version: 3 }],
  ['heartbeat gcs', 'gcs', 0,
    { custom_mode: 0, type: 6, autopilot: 8, base_mode: 0, system_status: 0, mavlink_version: 3 }],
  ['heartbeat trailing zeros (mavlink_version 0)', 'autopilot', 0,
    { custom_mode: 3 << 16, type: 2, autopilot: 12 }],
  ['heartbeat ardupilot guided', 'companion', 0,
    { custom_mode: 4, type: 2, autopilot: 3, base_mode: 1 | 8 | 16 | 128, system_status: 4, mavlink_version: 3 }],
  ['attitude full', 'autopilot', 30,
    { time_boot_ms: 123456789, roll: 0.1, pitch: -0.25, yaw: 3.1, rollspeed: -0.01, pitchspeed: 0.02, yawspeed: 1.5 }],
  ['attitude zero rates (truncated)', 'autopilot', 30,
    { time_boot_ms: 4000000000, roll: -1e-7, pitch: 1e-3, yaw: -3.14159 }],
  ['local position full', 'autopilot', 32,
    { time_boot_ms: 1000, x: 12.5, y: -3.75, z: -1.2, vx: 0.5, vy: -0.333, vz: 0.01 }],
  ['local position zero velocity (truncated)', 'autopilot', 32,
    { time_boot_ms: 2000, x: 1e6, y: -1e-6, z: -100.125 }],
  ['setpoint velocity+yaw', 'companion', 84,
    { time_boot_ms: 55555, vx: 1.5, vy: -0.5, vz: -0.25, yaw: 0.785398, type_mask: 2503,
      target_system: 1, target_component: 1, coordinate_frame: 1 }],
  ['setpoint position+yaw body frd', 'companion', 84,
    { time_boot_ms: 55575, x: 10, y: 2, z: -3, yaw: -1.2, type_mask: 2552,
      target_system: 1, target_component: 1, coordinate_frame: 12 }],
  ['setpoint all fields', 'companion', 84,
    { time_boot_ms: 1, x: 1.1, y: 2.2, z: 3.3, vx: 4.4, vy: 5.5, vz: 6.6, afx: 7.7, afy: 8.8, afz: 9.9,
      yaw: -0.1, yaw_rate: 0.2, type_mask: 512, target_system: 255, target_component: 255, coordinate_frame: 8 }],
  ['setpoint velocity only, zero targets and frame (truncated into type_mask)', 'companion', 84,
    { time_boot_ms: 7, vx: 0.1, type_mask: 3527 }],
  ['obstacle distance with extensions', 'companion', 330,
    { time_usec: 1234567890123456789n, distances: distancesMixed, min_distance: 20, max_distance: 2000,
      sensor_type: 4, increment: 0, increment_f: 2.5, angle_offset: -88.75, frame: 12 }],
  ['obstacle distance zero extensions (legacy increment)', 'companion', 330,
    { time_usec: 42n, distances: distancesMixed, min_distance: 20, max_distance: 2000, sensor_type: 1,
      increment: 5 }],
  ['obstacle distance increment_f only', 'companion', 330,
    { time_usec: 43n, distances: distancesMixed, min_distance: 20, max_distance: 2000, sensor_type: 4,
      increment_f: 1.25 }],
  ['obstacle distance frame only (zero floats inside)', 'companion', 330,
    { time_usec: 44n, distances: distancesMixed, min_distance: 20, max_distance: 2000, sensor_type: 4,
      increment: 5, frame: 12 }],
  ['obstacle distance zero tail (truncated into distances)', 'companion', 330,
    { time_usec: 18446744073709551615n, distances: distancesNearTail }],
  ['odometry with extensions', 'autopilot', 331,
    { time_usec: 9007199254740993n, x: 1, y: 2, z: -3, q: [0.7071068, 0, 0, 0.7071068], vx: 0.1, vy: 0.2, vz: 0.3,
      rollspeed: 0.01, pitchspeed: -0.02, yawspeed: 0.03, pose_covariance: covariance(0.001),
      velocity_covariance: covariance(0.01), frame_id: 1, child_frame_id: 12,
      reset_counter: 3, estimator_type: 3, quality: -1 }],
  ['odometry zero extensions, unknown covariance', 'companion', 331,
    { time_usec: 100n, x: -5.5, y: 0.25, z: -1.5, q: [1, 0, 0, 0], vx: 1, pose_covariance: ['NaN'],
      velocity_covariance: ['NaN'], frame_id: 1, child_frame_id: 12 }],
  ['odometry quality only', 'companion', 331,
    { time_usec: 101n, q: [0.5, 0.5, -0.5, 0.5], pose_covariance: ['NaN'], velocity_covariance: ['NaN'],
      frame_id: 20, child_frame_id: 12, quality: 100 }],
  ['odometry zero tail (truncated into pose_covariance)', 'companion', 331,
    { time_usec: 102n, x: 3, q: [1, 0, 0, 0], pose_covariance: [0.5, 0.25] }],
  ['command long do_set_mode offboard', 'companion', 76,
    { param1: 1, param2: 6, command: 176, target_system: 1, target_component: 1, confirmation: 0 }],
  ['command long arm, confirmation 2', 'gcs', 76,
    { param1: 1, param2: 21196, param7: -1.5, command: 400, target_system: 1, target_component: 1, confirmation: 2 }],
  ['command long all params', 'gcs', 76,
    { param1: 1.5, param2: -2.5, param3: 3.25, param4: NaN, param5: 47.397742, param6: 8.545594, param7: 488.5,
      command: 511, target_system: 1, target_component: 0, confirmation: 255 }],
  ['command ack without extensions (result 0)', 'autopilot', 77,
    { command: 176, result: 0 }],
  ['command ack denied, no extensions', 'autopilot', 77,
    { command: 400, result: 2 }],
  ['command ack with extensions', 'autopilot', 77,
    { command: 400, result: 5, progress: 50, result_param2: -7, target_system: 42, target_component: 197 }],
  ['command ack only target_component (zeros inside extensions)', 'autopilot', 77,
    { command: 520, result: 0, target_component: 190 }],
  ['command ack all zero (node-mavlink sends an empty payload)', 'autopilot', 77,
    { command: 0, result: 0 }],
];

const protocols = {};
for (const [name, s] of Object.entries(senders)) protocols[name] = new MavLinkProtocolV2(s.sysid, s.compid);

const buffers = [];
let offset = 0;
const emit = (obj) => process.stdout.write(`${stringify(obj)}\n`);
for (const [caseName, senderName, msgid, values] of cases) {
  const sender = senders[senderName];
  const clazz = messageClass(msgid);
  const msg = makeMessage(clazz, values);
  const seq = sender.seq;
  sender.seq = (sender.seq + 1) & 0xff;
  const frame = protocols[senderName].serialize(msg, seq);
  buffers.push(frame);
  emit({
    case: caseName,
    msgid,
    name: clazz.MSG_NAME,
    sysid: sender.sysid,
    compid: sender.compid,
    seq,
    payload_length: frame[1],
    offset,
    frame_length: frame.length,
    frame_hex: frame.toString('hex'),
    fields: fieldsToJson(clazz, msg),
  });
  offset += frame.length;
}
writeFileSync(args[0], Buffer.concat(buffers));
emit({ summary: true, frames: buffers.length, bytes: offset });
