// Checks a `roost log export --format foxglove` file against Foxglove's own schema package and
// decodes every message, independently of Roost:
//  1. every foxglove.* message type in each Schema record has exactly the fields (number, name,
//     type, repeated) that @foxglove/schemas' protobuf generator gives for it;
//  2. every message decodes with protobufjs from the schema embedded in the file, and the views
//     make sense (image bytes = step x height, latitude/longitude in range, unit quaternions);
//  3. the Foxglove layout (docs/foxglove/roost_layout.json) is well formed and every topic it
//     names is in the file.
//   node foxglove_views.mjs VIEWS.mcap LAYOUT.json
import { McapIndexedReader } from "@mcap/core";
import { decompress } from "fzstd";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import * as fx from "@foxglove/schemas/internal.js";
import { readFile } from "node:fs/promises";

const [path, layoutPath] = process.argv.slice(2);
const buf = new Uint8Array(await readFile(path));
const readable = {
  size: async () => BigInt(buf.byteLength),
  read: async (offset, size) => buf.subarray(Number(offset), Number(offset + size)),
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: { zstd: (data, size) => decompress(data, new Uint8Array(Number(size))) },
});
const problems = [];
const last = (name) => name.split(".").pop();

// What Foxglove's generator says each message is.
function expected(name) {
  const schema = fx.foxgloveMessageSchemas[name];
  if (!schema) return null;
  const enums = Object.values(fx.foxgloveEnumSchemas).filter((e) => e.parentSchemaName === name);
  const text = fx.generateProto(schema, enums);
  const root = protobuf.parse(text, { keepCase: true }).root;
  return root.lookupType(`foxglove.${name}`);
}
function fieldsOf(type) {
  return Object.values(type.fields)
    .map((f) => `${f.id}:${f.name}:${last(f.type)}${f.repeated ? "[]" : ""}`)
    .sort();
}

const types = new Map();
const checked = new Set();
for (const [id, schema] of reader.schemasById) {
  const set = descriptor.FileDescriptorSet.decode(schema.data);
  const root = protobuf.Root.fromDescriptor(set);
  types.set(id, root.lookupType(schema.name));
  const ns = root.lookup("foxglove");
  for (const t of Object.values(ns.nested)) {
    if (!(t instanceof protobuf.Type) || checked.has(t.name)) continue;
    checked.add(t.name);
    const want = expected(t.name);
    if (!want) {
      problems.push(`foxglove.${t.name}: not a Foxglove schema`);
      continue;
    }
    const ours = fieldsOf(t).join("  "), theirs = fieldsOf(want).join("  ");
    if (ours !== theirs) problems.push(`foxglove.${t.name}:\n  ours   ${ours}\n  theirs ${theirs}`);
  }
}

const counts = {};
let total = 0;
for await (const msg of reader.readMessages()) {
  const ch = reader.channelsById.get(msg.channelId);
  const type = types.get(ch.schemaId);
  let m;
  try {
    m = type.toObject(type.decode(msg.data), { longs: Number, defaults: true });
  } catch (e) {
    problems.push(`${ch.topic}: message ${total} does not decode: ${e.message}`);
    continue;
  }
  counts[ch.topic] = (counts[ch.topic] ?? 0) + 1;
  total++;
  const bad = (what) => { if (problems.length < 20) problems.push(`${ch.topic} @${msg.logTime}: ${what}`); };
  const unit = (q) => Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) < 1e-6;
  if (type.name === "RawImage") {
    if (m.data.length !== m.step * m.height || m.width === 0 || m.encoding !== "mono8") bad("image size");
  } else if (type.name === "LocationFix") {
    if (!(Math.abs(m.latitude) <= 90 && Math.abs(m.longitude) <= 180) || m.position_covariance.length !== 9) bad("fix");
  } else if (type.name === "FrameTransforms") {
    for (const t of m.transforms) if (!unit(t.rotation) || !t.parent_frame_id || !t.child_frame_id) bad("transform");
  } else if (type.name === "PoseInFrame") {
    if (!unit(m.pose.orientation) || m.frame_id !== "world") bad("pose");
  } else if (type.name === "SceneUpdate") {
    for (const e of m.entities) if (!e.id || e.cubes.length + e.lines.length === 0) bad("entity");
  }
}
if (BigInt(total) !== reader.statistics?.messageCount) problems.push(`read ${total}, statistics say ${reader.statistics?.messageCount}`);

// The layout: a tree of panel ids, each configured; every topic it names is in the file.
const layout = JSON.parse(await readFile(layoutPath, "utf8"));
const panels = [];
(function walk(node) {
  if (typeof node === "string") panels.push(node);
  else if (node && node.first && node.second) { walk(node.first); walk(node.second); }
  else problems.push(`layout: bad node ${JSON.stringify(node)}`);
})(layout.layout);
const kinds = new Set(panels.map((p) => p.split("!")[0]));
for (const k of ["3D", "Image", "map", "Plot"]) if (!kinds.has(k)) problems.push(`layout: no ${k} panel`);
for (const p of panels) if (!layout.configById?.[p]) problems.push(`layout: panel ${p} has no config`);
const topicsInFile = new Set([...reader.channelsById.values()].map((c) => c.topic));
const named = JSON.stringify(layout.configById).match(/"\/(camera|tf|pose|gps|scene)[^"]*"/g) ?? [];
for (const t of named) {
  const topic = JSON.parse(t).split(".")[0];
  if (!topicsInFile.has(topic)) problems.push(`layout names ${topic}, not in the file`);
}

console.log(JSON.stringify({ ok: problems.length === 0, messages: total, counts, schemas_checked: [...checked].sort(), panels }));
if (problems.length) {
  for (const p of problems) console.error(p);
  process.exit(1);
}
