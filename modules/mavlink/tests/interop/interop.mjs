// MAVLink interoperability against an independent implementation (node-mavlink 2.3.0 with the
// mavlink-mappings definitions):
//  1. every message Roost knows has the CRC_EXTRA (MAGIC_NUMBER) and payload length that
//     mavlink-mappings has;
//  2. node-mavlink splits, checks and decodes every frame Roost wrote (signed ones verified with
//     the shared key), field by field equal to what Roost encoded;
//  3. Roost decodes every frame node-mavlink wrote (signed included), field by field; a frame
//     signed with another key and a replayed one are dropped and counted.
//   node interop.mjs MAVLINK_TOOL WORKDIR
import { execFileSync } from "node:child_process";
import { readFileSync, writeFileSync } from "node:fs";
import { Readable } from "node:stream";
import { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2 } from "node-mavlink";
import { minimal, common } from "node-mavlink";

const [tool, dir] = process.argv.slice(2);
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const keyHex = "00112233445566778899aabbccddeeff0123456789abcdef0f1e2d3c4b5a6978";
const key = Buffer.from(keyHex, "hex");
const problems = [];
const camel = (s) => s.replace(/_([a-z0-9])/g, (_, c) => c.toUpperCase());
// The property a definition's field has in node-mavlink (camelCase; "_param1" for COMMAND_LONG's).
const prop = (c, name) => (c.FIELDS.find((f) => f.source === name) ?? c.FIELDS.find((f) => f.name === camel(name)))?.name;
const run = (...args) => JSON.parse(execFileSync(tool, args, { encoding: "utf8" }));

// 1. The table.
const table = run("table");
for (const m of table) {
  const c = REGISTRY[m.id];
  if (!c) { problems.push(`${m.name}: not in mavlink-mappings`); continue; }
  if (c.MSG_NAME !== m.name) problems.push(`${m.id}: name ${m.name}, mappings ${c.MSG_NAME}`);
  if (c.MAGIC_NUMBER !== m.crc_extra) problems.push(`${m.name}: CRC_EXTRA ${m.crc_extra}, mappings ${c.MAGIC_NUMBER}`);
  if (c.PAYLOAD_LENGTH !== m.max_length) problems.push(`${m.name}: length ${m.max_length}, mappings ${c.PAYLOAD_LENGTH}`);
  const base = c.FIELDS.filter((f) => !f.extension).reduce((n, f) => Math.max(n, f.offset + f.size * (f.length || 1)), 0);
  if (base !== m.base_length) problems.push(`${m.name}: base length ${m.base_length}, mappings ${base}`);
}

function same(name, want, got) {
  if (Array.isArray(want)) {
    if (!Array.isArray(got) || got.length !== want.length) return problems.push(`${name}: ${got} vs ${want}`);
    want.forEach((w, i) => same(`${name}[${i}]`, w, got[i]));
  } else if (typeof want === "string") {
    if (BigInt(want) !== BigInt(got)) problems.push(`${name}: got ${got}, want ${want}`);
  } else if (!Number.isInteger(want) || !Number.isInteger(Number(got))) {
    if (Math.fround(want) !== Math.fround(Number(got))) problems.push(`${name}: got ${got}, want ${want}`);
  } else if (Number(got) !== want) {
    problems.push(`${name}: got ${got}, want ${want}`);
  }
}

async function nodeParse(bytes) {
  const packets = [];
  let bad = 0;
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => bad++ });
  const stream = Readable.from([bytes]).pipe(splitter).pipe(new MavLinkPacketParser());
  for await (const p of stream) packets.push(p);
  return { packets, bad, splitter };
}

// 2. Roost writes, node-mavlink reads.
const sent = run("encode", `${dir}/roost.bin`, keyHex);
const { packets, bad } = await nodeParse(readFileSync(`${dir}/roost.bin`));
if (bad !== 0) problems.push(`node-mavlink: ${bad} CRC errors in Roost's frames`);
if (packets.length !== sent.length) problems.push(`node-mavlink read ${packets.length} of ${sent.length} frames`);
packets.forEach((p, i) => {
  const want = sent[i];
  if (!want) return;
  const c = REGISTRY[p.header.msgid];
  const where = `roost→node frame ${i} (${c?.MSG_NAME})`;
  if (p.header.msgid !== want.msgid || p.header.seq !== want.seq) problems.push(`${where}: header`);
  if (Boolean(p.signature) !== want.signed) problems.push(`${where}: signed ${Boolean(p.signature)}`);
  if (p.signature && !p.signature.matches(key)) problems.push(`${where}: signature does not verify`);
  if (p.signature && BigInt(p.signature.timestamp) !== BigInt(want.timestamp)) problems.push(`${where}: timestamp`);
  const data = p.protocol.data(p.payload, c);
  for (const [name, v] of Object.entries(want.fields)) same(`${where}.${name}`, v, data[prop(c, name)]);
});

// 3. node-mavlink writes, Roost reads.
const proto = new MavLinkProtocolV2(42, 17);
// A signed frame says so in its header: its protocol sets the incompatibility flag.
const signer = new MavLinkProtocolV2(42, 17, MavLinkProtocolV2.IFLAG_SIGNED);
const baseMs = 1766300000000;
const out = [];
let lastSigned = null;
sent.forEach((want, i) => {
  const c = REGISTRY[want.msgid];
  const msg = new c();
  for (const [name, v] of Object.entries(want.fields)) {
    const f = c.FIELDS.find((x) => x.name === prop(c, name));
    if (!f) { problems.push(`${c.MSG_NAME}: no field ${name} in mavlink-mappings`); continue; }
    const wide = /int64/.test(f.type);
    const conv = (x) => (wide ? BigInt(x) : Number(x));
    msg[f.name] = Array.isArray(v) ? v.map(conv) : conv(v);
  }
  let buf = (want.signed ? signer : proto).serialize(msg, want.seq);
  if (want.signed) {
    buf = signer.sign(buf, 7, key, baseMs + i);
    lastSigned = buf;
  }
  out.push(buf);
});
const wrong = Buffer.from(key);
wrong[0] ^= 1;
const kill = new common.CommandLong();  // MAV_CMD_COMPONENT_ARM_DISARM, forced disarm: the kill switch
kill.command = 400;
kill[prop(common.CommandLong, "param2")] = 21196;
const forged = signer.sign(signer.serialize(kill, 250), 7, wrong, baseMs + 1000);
out.push(forged, lastSigned);  // another key's signature; a replay of the last signed frame
writeFileSync(`${dir}/node.bin`, Buffer.concat(out));
const got = run("decode", `${dir}/node.bin`, keyHex);
if (got.frames.length !== sent.length) problems.push(`Roost read ${got.frames.length} of ${sent.length} node-mavlink frames`);
got.frames.forEach((f, i) => {
  const want = sent[i];
  if (!want) return;
  const where = `node→roost frame ${i} (${REGISTRY[f.msgid]?.MSG_NAME})`;
  if (f.msgid !== want.msgid || f.seq !== want.seq || f.sysid !== 42 || f.compid !== 17) problems.push(`${where}: header`);
  if (f.signed !== want.signed || (f.signed && f.link_id !== 7)) problems.push(`${where}: signing`);
  for (const [name, v] of Object.entries(want.fields)) same(`${where}.${name}`, v, f.fields?.[name]);
});
if (got.stats.crc_errors !== 0) problems.push(`Roost: ${got.stats.crc_errors} CRC errors in node-mavlink's frames`);
if (got.stats.bad_signature !== 1) problems.push(`Roost: bad_signature ${got.stats.bad_signature}, want 1 (forged)`);
if (got.stats.replayed !== 1) problems.push(`Roost: replayed ${got.stats.replayed}, want 1`);

console.log(JSON.stringify({ ok: problems.length === 0, messages: table.length, roost_to_node: packets.length,
                             node_to_roost: got.frames.length, stats: got.stats }));
if (problems.length) {
  for (const p of problems.slice(0, 40)) console.error(p);
  process.exit(1);
}
