// The reference MCAP implementation (@mcap/core) on files confgate writes and
// for files confgate must read.
//   node check_mcap.js info FILE           indexed + streaming read; prints JSON
//   node check_mcap.js rewrite IN OUT C    every record of IN rewritten by McapWriter, chunks compressed with C (none|zstd|lz4)
"use strict";
const fs = require("fs");
const { McapIndexedReader, McapStreamReader, McapWriter, TempBuffer } = require("@mcap/core");
const zstd = require("@foxglove/wasm-zstd");
const lz4 = require("@foxglove/wasm-lz4");
const lz4js = require("lz4js");

const decompressHandlers = {
  zstd: (data, size) => zstd.decompress(data, Number(size)),
  lz4: (data, size) => lz4(data, Number(size)),
};

async function info(file) {
  const bytes = fs.readFileSync(file);
  // Indexed: through the summary, chunk indexes and message indexes.
  const reader = await McapIndexedReader.Initialize({ readable: new TempBuffer(bytes), decompressHandlers });
  const topics = {};
  for (const [id, ch] of reader.channelsById) {
    const schema = reader.schemasById.get(ch.schemaId);
    topics[ch.topic] = {
      channel_id: id, message_encoding: ch.messageEncoding, metadata: Object.fromEntries(ch.metadata),
      schema_name: schema ? schema.name : "", schema_encoding: schema ? schema.encoding : "",
      schema_text: schema ? Buffer.from(schema.data).toString("utf8") : "", indexed_count: 0, streamed_count: 0,
    };
  }
  const byId = new Map([...reader.channelsById].map(([id, ch]) => [id, ch.topic]));
  let last = -1n, ordered = true, first = {};
  for await (const m of reader.readMessages()) {
    const t = topics[byId.get(m.channelId)];
    t.indexed_count++;
    if (m.logTime < last) ordered = false;
    last = m.logTime;
    if (!(byId.get(m.channelId) in first)) first[byId.get(m.channelId)] = Buffer.from(m.data).toString("hex");
  }
  // Streaming: every record in file order, CRCs validated by the reader.
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  let records = 0, chunks = 0, header = null;
  const streamTopics = new Map();
  for (let r; (r = stream.nextRecord()); ) {
    records++;
    if (r.type === "Header") header = { profile: r.profile, library: r.library };
    if (r.type === "Channel") streamTopics.set(r.id, r.topic);
    if (r.type === "Message") topics[streamTopics.get(r.channelId)].streamed_count++;
  }
  if (!stream.done()) throw new Error("stream reader: not at the end of the file");
  for (const c of reader.chunkIndexes) chunks++;
  const stats = reader.statistics;
  console.log(JSON.stringify({
    header, records, chunks, ordered,
    compressions: [...new Set(reader.chunkIndexes.map((c) => c.compression))],
    message_count: stats ? Number(stats.messageCount) : null,
    topics, first_message_hex: first,
  }, null, 1));
}

async function rewrite(input, output, compression) {
  const source = await McapIndexedReader.Initialize({ readable: new TempBuffer(fs.readFileSync(input)), decompressHandlers });
  const buffer = new TempBuffer();
  const compressChunk = compression === "zstd" ? (d) => ({ compression: "zstd", compressedData: zstd.compress(d, 3) })
    : compression === "lz4" ? (d) => ({ compression: "lz4", compressedData: new Uint8Array(lz4js.compress(d)) })
    : undefined;
  const writer = new McapWriter({ writable: buffer, chunkSize: 64 * 1024, compressChunk });
  await writer.start({ profile: source.header.profile, library: "@mcap/core (confgate test)" });
  const schemaIds = new Map(), channelIds = new Map();
  for (const [id, s] of source.schemasById) schemaIds.set(id, await writer.registerSchema({ name: s.name, encoding: s.encoding, data: s.data }));
  for (const [id, c] of source.channelsById)
    channelIds.set(id, await writer.registerChannel({ schemaId: schemaIds.get(c.schemaId) ?? 0, topic: c.topic,
      messageEncoding: c.messageEncoding, metadata: c.metadata }));
  for await (const m of source.readMessages())
    await writer.addMessage({ ...m, channelId: channelIds.get(m.channelId) });
  await writer.end();
  fs.writeFileSync(output, buffer.get());
}

(async () => {
  await zstd.isLoaded;
  await lz4.isLoaded;
  const [cmd, ...args] = process.argv.slice(2);
  if (cmd === "info") await info(args[0]);
  else if (cmd === "rewrite") await rewrite(args[0], args[1], args[2]);
  else throw new Error("usage: check_mcap.js info FILE | rewrite IN OUT none|zstd|lz4");
})().catch((e) => { console.error(e.stack || String(e)); process.exit(1); });
