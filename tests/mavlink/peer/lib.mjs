// Shared helpers of the peer scripts: node-mavlink's registries, message
// values <-> JSON with common.xml's field names, and JSON that keeps what
// plain JSON.stringify loses (uint64 as exact integers, NaN and infinities).
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
// node-mavlink is CommonJS; createRequire keeps the scripts ES modules.
const mavlink = require('node-mavlink');

export const {
  MavLinkPacketSplitter,
  MavLinkPacketParser,
  MavLinkProtocolV1,
  MavLinkProtocolV2,
  MavLinkPacketSignature,
  x25crc,
  minimal,
  common,
} = mavlink;

// The registries the peer speaks: minimal (HEARTBEAT) and common.
export const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };

export function messageClass(msgid) {
  const clazz = REGISTRY[msgid];
  if (!clazz) throw new Error(`message id ${msgid} is not in node-mavlink's minimal/common registries`);
  return clazz;
}

// A node-mavlink field's name as in common.xml (node-mavlink renames them to
// camelCase, and COMMAND_LONG's params to _param1..).
function xmlName(field) {
  return field.source || field.name;
}

function isFloatType(type) {
  return type.startsWith('float') || type.startsWith('double');
}

function zeroOf(field) {
  const scalar = field.type.replace('[]', '');
  const zero = scalar.endsWith('64_t') ? 0n : 0;
  if (field.type === 'char[]') return '';
  if (field.type.endsWith('[]')) return new Array(field.length).fill(zero);
  return zero;
}

// A JSON value for a float that JSON cannot carry.
function floatToJson(v) {
  if (Number.isNaN(v)) return 'NaN';
  if (v === Infinity) return 'Infinity';
  if (v === -Infinity) return '-Infinity';
  return v;
}

function floatFromJson(v) {
  if (v === 'NaN') return NaN;
  if (v === 'Infinity') return Infinity;
  if (v === '-Infinity') return -Infinity;
  return Number(v);
}

// The decoded message as {xml_field_name: value}. Floats stay as node-mavlink
// read them (float32 values, exact as doubles); 64-bit integers are BigInt.
export function fieldsToJson(clazz, data) {
  const out = {};
  for (const field of clazz.FIELDS) {
    const v = data[field.name];
    if (isFloatType(field.type)) {
      out[xmlName(field)] = Array.isArray(v) ? v.map(floatToJson) : floatToJson(v);
    } else {
      out[xmlName(field)] = v;
    }
  }
  return out;
}

// A node-mavlink message instance with every field zero, then `values`
// ({xml_field_name: value}; 64-bit integers as BigInt or decimal strings,
// floats as numbers or "NaN"/"Infinity"/"-Infinity"; arrays may be shorter
// than the field: the rest stays zero).
export function makeMessage(clazz, values) {
  const msg = new clazz();
  const known = new Set();
  for (const field of clazz.FIELDS) {
    known.add(xmlName(field));
    msg[field.name] = zeroOf(field);
  }
  for (const [name, value] of Object.entries(values)) {
    if (!known.has(name)) throw new Error(`${clazz.MSG_NAME} has no field ${name}`);
    const field = clazz.FIELDS.find((f) => xmlName(f) === name);
    const scalar = field.type.replace('[]', '');
    const convert = (x) => {
      if (isFloatType(scalar)) return floatFromJson(x);
      if (scalar.endsWith('64_t')) return BigInt(x);
      return Number(x);
    };
    if (field.type.endsWith('[]') && field.type !== 'char[]') {
      const arr = zeroOf(field);
      value.forEach((x, i) => { arr[i] = convert(x); });
      msg[field.name] = arr;
    } else {
      msg[field.name] = convert(value);
    }
  }
  return msg;
}

// JSON.stringify with BigInt written as a bare integer (exact, as common.xml's
// uint64 fields need) rather than throwing.
export function stringify(value) {
  const marker = '\u0000bigint:';
  const text = JSON.stringify(value, (_k, v) => (typeof v === 'bigint' ? `${marker}${v.toString()}` : v));
  return text.replace(/"\\u0000bigint:(-?\d+)"/g, '$1');
}

// Parses `--name value` / `--flag` arguments into an object; the rest are positional.
export function parseArgs(argv, flags = []) {
  const opts = { _: [] };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a.startsWith('--')) {
      const name = a.slice(2);
      if (flags.includes(name)) {
        opts[name] = true;
      } else {
        if (i + 1 >= argv.length) throw new Error(`${a} needs a value`);
        opts[name] = argv[++i];
      }
    } else {
      opts._.push(a);
    }
  }
  return opts;
}

// --- MAVLink 2 signing with node-mavlink's own MavLinkPacketSignature
// (SHA-256 over the raw 32-byte key + the frame, the first 48 bits).
// node-mavlink's key(passphrase) hashes a passphrase into a key; a key file
// (`tgboa keygen mavlink`) holds the key itself, so it is used as is. Its
// sign()/sendSigned() take the timestamp in milliseconds and multiply by
// 100: frames signed in the same millisecond get the same timestamp, which
// a receiver must refuse as a replay. So the signer here counts in the
// specification's 10 us units and never repeats one.
export const SIGNING_EPOCH_MS = Date.UTC(2015, 0, 1);
export const signingNow = () => (Date.now() - SIGNING_EPOCH_MS) * 100;

// A key file as tgboa reads it: 32 raw bytes or 64 hex digits (whitespace allowed).
export function readKeyFile(path) {
  const raw = readFileSync(path);
  if (raw.length === 32) return raw;
  const hex = raw.toString('latin1').replace(/\s+/g, '');
  if (!/^[0-9a-fA-F]{64}$/.test(hex)) throw new Error(`${path}: not a 32-byte key (raw or 64 hex digits)`);
  return Buffer.from(hex, 'hex');
}

export function keyFromHex(hex) {
  if (!/^[0-9a-fA-F]{64}$/.test(hex)) throw new Error('a key is 64 hex digits');
  return Buffer.from(hex, 'hex');
}

// Appends link id, timestamp (10 us units) and signature to `frame`, which
// must have been serialized with incompat flag 0x01 (it is in the CRC).
export function appendSignature(frame, key, linkId, timestamp) {
  const out = Buffer.concat([frame, Buffer.alloc(MavLinkPacketSignature.SIGNATURE_LENGTH)]);
  const sig = new MavLinkPacketSignature(out);
  sig.linkId = linkId;
  sig.timestamp = timestamp;
  sig.signature = sig.calculate(key);
  return out;
}

export class Signer {
  constructor(key, linkId) {
    this.key = key;
    this.linkId = linkId;
    this.last = 0;
  }

  nextTimestamp() {
    this.last = Math.max(signingNow(), this.last + 1);
    return this.last;
  }

  sign(frame) { return appendSignature(frame, this.key, this.linkId, this.nextTimestamp()); }
}

// The receiving rules of the specification, for what node hears: a signed
// frame must match the key and be newer than its (sysid, compid, link id)
// stream's last; a new stream may be at most a minute behind the newest
// timestamp seen or the clock. check() says which: 'ok', 'unsigned',
// 'bad_signature', 'replayed' or 'stale'.
export class Verifier {
  constructor(key) {
    this.key = key;
    this.streams = new Map();
    this.local = 0;
  }

  check(packet) {
    const sig = packet.signature;
    if (!sig) return 'unsigned';
    if (!sig.matches(this.key)) return 'bad_signature';
    const id = `${packet.header.sysid}/${packet.header.compid}/${sig.linkId}`;
    const t = sig.timestamp;
    const last = this.streams.get(id);
    if (last !== undefined) {
      if (t <= last) return 'replayed';
    } else if (t + 6000000 < Math.max(this.local, signingNow())) {
      return 'stale';
    }
    this.streams.set(id, t);
    this.local = Math.max(this.local, t);
    return 'ok';
  }
}
