// Shared helpers of the peer scripts: node-mavlink's registries, message
// values <-> JSON with common.xml's field names, and JSON that keeps what
// plain JSON.stringify loses (uint64 as exact integers, NaN and infinities).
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
