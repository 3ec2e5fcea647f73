// Independent conformance check of a Roost log: MCAP parsed by @mcap/core (indexed reader with
// summary CRC checks, and the stream reader with chunk CRC checks), every message decoded by
// protobufjs from the FileDescriptorSet embedded in its Schema record.
//   node read.mjs FILE.mcap  → prints a JSON summary; exit 1 on any error
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import { readFile } from "node:fs/promises";

const path = process.argv[2];
const buf = new Uint8Array(await readFile(path));
const decompressHandlers = {
  zstd: (data, size) => decompress(data, new Uint8Array(Number(size))),
};

// 1. Indexed read through the summary.
const readable = {
  size: async () => BigInt(buf.byteLength),
  read: async (offset, size) => buf.subarray(Number(offset), Number(offset + size)),
};
const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
const types = new Map();
for (const [id, schema] of reader.schemasById) {
  if (schema.encoding !== "protobuf") throw new Error(`schema ${schema.name}: encoding ${schema.encoding}`);
  const set = descriptor.FileDescriptorSet.decode(schema.data);
  const root = protobuf.Root.fromDescriptor(set);
  types.set(id, root.lookupType(schema.name));
}
const perTopic = {};
const firsts = {};
let count = 0;
for await (const msg of reader.readMessages()) {
  const ch = reader.channelsById.get(msg.channelId);
  if (ch.messageEncoding !== "protobuf") throw new Error(`channel ${ch.topic}: ${ch.messageEncoding}`);
  const type = types.get(ch.schemaId);
  const obj = type.toObject(type.decode(msg.data), { longs: String, bytes: String });
  perTopic[ch.topic] = (perTopic[ch.topic] ?? 0) + 1;
  if (!(ch.topic in firsts)) firsts[ch.topic] = { log_time: String(msg.logTime), ...obj };
  if (ch.topic === "/roost/output/attitude.status" && perTopic[ch.topic] === 300) {
    firsts.status_300 = { log_time: String(msg.logTime), ...obj };
  }
  count++;
}
const stats = reader.statistics;
if (!stats || BigInt(count) !== stats.messageCount) {
  throw new Error(`read ${count} messages, statistics say ${stats?.messageCount}`);
}

// 2. Streamed read of every record, chunk CRCs validated.
const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
stream.append(buf);
let streamed = 0;
let record;
let sawFooter = false;
while ((record = stream.nextRecord())) {
  if (record.type === "Message") streamed++;
  if (record.type === "Footer") sawFooter = true;
}
if (!stream.done() || !sawFooter) throw new Error("stream reader did not reach the footer");
if (streamed !== count) throw new Error(`stream reader saw ${streamed} messages, indexed ${count}`);

const meta = firsts["/roost/meta"];
console.log(JSON.stringify({
  ok: true,
  messages: count,
  chunks: reader.chunkIndexes.length,
  schemas: reader.schemasById.size,
  channels: reader.channelsById.size,
  perTopic,
  git_hash: meta?.gitHash ?? meta?.git_hash,
  status_300: firsts.status_300,
}));
