#!/usr/bin/env node
// Decodes raw MAVLink bytes (a file named on the command line, or stdin) with
// node-mavlink: MavLinkPacketSplitter finds frames and checks their CRC
// (CRC_EXTRA from node-mavlink's magic-number table), MavLinkPacketParser
// reads them, the minimal/common registries decode the payloads.
//
// stdout, one JSON object a line:
//   per frame:  {msgid, name, sysid, compid, seq, incompat_flags, compat_flags,
//                crc_ok, payload_length, payload_hex, fields{common.xml names}}
//   per CRC failure (the splitter drops the frame and resyncs one byte on):
//               {crc_ok: false, msgid, seq, sysid, compid, payload_length,
//                crc_received, crc_expected, frame_hex}
//   at the end: {summary: true, bytes, packets, crc_errors, unknown,
//                leftover_bytes, splitter{valid, invalid, unknown}}
// uint64 fields are exact JSON integers; NaN/infinite floats are the strings
// "NaN", "Infinity", "-Infinity". Exit 0 unless the input cannot be read.
import { createReadStream } from 'node:fs';
import { createRequire } from 'node:module';
import { MavLinkPacketSplitter, MavLinkPacketParser, REGISTRY, fieldsToJson, stringify } from './lib.mjs';

const require = createRequire(import.meta.url);
const { x25crc, MSG_ID_MAGIC_NUMBER } = require('node-mavlink');

const args = process.argv.slice(2);
if (args.includes('--help') || args.length > 1) {
  process.stderr.write('usage: decode.mjs [FILE]   (stdin when FILE is omitted or "-")\n');
  process.exit(args.includes('--help') ? 0 : 2);
}
const input = args.length === 1 && args[0] !== '-' ? createReadStream(args[0]) : process.stdin;

let bytes = 0;
let packets = 0;
let crcErrors = 0;
let unknownIds = 0;

const emit = (obj) => process.stdout.write(`${stringify(obj)}\n`);

const splitter = new MavLinkPacketSplitter({}, {
  onCrcError: (buffer) => {
    crcErrors += 1;
    const v2 = buffer[0] === 0xfd;
    const msgid = v2 ? buffer.readUIntLE(7, 3) : buffer[5];
    const plen = buffer[1];
    const signed = v2 && (buffer[2] & 0x01) !== 0;
    const trim = signed ? 15 : 2;
    const crcAt = buffer.length - trim;
    emit({
      crc_ok: false,
      msgid,
      seq: v2 ? buffer[4] : buffer[2],
      sysid: v2 ? buffer[5] : buffer[3],
      compid: v2 ? buffer[6] : buffer[4],
      payload_length: plen,
      crc_received: buffer.readUInt16LE(crcAt),
      crc_expected: x25crc(buffer, 1, trim, MSG_ID_MAGIC_NUMBER[msgid]),
      frame_hex: buffer.toString('hex'),
    });
  },
});
const parser = new MavLinkPacketParser();

input.on('data', (chunk) => { bytes += chunk.length; });
input.on('error', (err) => {
  process.stderr.write(`decode.mjs: ${err.message}\n`);
  process.exit(1);
});
input.pipe(splitter).pipe(parser);

parser.on('data', (packet) => {
  packets += 1;
  const { header, buffer } = packet;
  const v2 = header.magic === 0xfd || buffer[0] === 0xfd;
  const payloadOffset = v2 ? 10 : 6;
  const signed = v2 && (header.incompatibilityFlags & 0x01) !== 0;
  // The splitter already dropped frames whose CRC does not match; recompute
  // it here so every line states it rather than assumes it.
  const magic = MSG_ID_MAGIC_NUMBER[header.msgid];
  const crcOk = magic !== undefined && x25crc(buffer, 1, signed ? 15 : 2, magic) === packet.crc;
  const clazz = REGISTRY[header.msgid];
  if (!clazz) unknownIds += 1;
  emit({
    msgid: header.msgid,
    name: clazz ? clazz.MSG_NAME : null,
    version: v2 ? 2 : 1,
    sysid: header.sysid,
    compid: header.compid,
    seq: header.seq,
    incompat_flags: header.incompatibilityFlags,
    compat_flags: header.compatibilityFlags,
    crc_ok: crcOk,
    payload_length: header.payloadLength,
    payload_hex: buffer.subarray(payloadOffset, payloadOffset + header.payloadLength).toString('hex'),
    fields: clazz ? fieldsToJson(clazz, packet.protocol.data(packet.payload, clazz)) : null,
  });
});

parser.on('end', () => {
  emit({
    summary: true,
    bytes,
    packets,
    crc_errors: crcErrors,
    unknown: splitter.unknownPackagesCount + unknownIds,
    leftover_bytes: splitter.buffer.length,
    splitter: {
      valid: splitter.validPackages,
      invalid: splitter.invalidPackages,
      unknown: splitter.unknownPackagesCount,
    },
  });
});
