// Decode MCAP recordings with Foxglove's own libraries (@mcap/core, @foxglove/rosmsg,
// @foxglove/rosmsg2-serialization: what Foxglove uses for ROS 2 MCAP), and print, per
// file, every topic with its type, message count, and the first message's main fields.
// Not part of CI (it needs npm); docs/recording-convention.md says how it was run.
//
//   npm install --no-save @mcap/core@2.2.2 @mcap/nodejs@1.0.2 @mcap/support@1.1.0 \
//       @foxglove/rosmsg@5.0.5 @foxglove/rosmsg2-serialization@3.1.0
//   node tools/foxglove_decode_check.mjs bags/*.mcap      # exit 1 if any file fails
import { open } from "node:fs/promises";
import { McapIndexedReader } from "@mcap/core";
import { FileHandleReadable } from "@mcap/nodejs";
import { loadDecompressHandlers } from "@mcap/support";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";

const decompressHandlers = await loadDecompressHandlers();
let failed = 0;
for (const path of process.argv.slice(2)) {
  const handle = await open(path, "r");
  try {
    const reader = await McapIndexedReader.Initialize({
      readable: new FileHandleReadable(handle),
      decompressHandlers,
    });
    if (reader.header.profile !== "ros2") throw new Error(`profile ${reader.header.profile}`);
    const decoders = new Map();
    const topics = new Map();
    for (const channel of reader.channelsById.values()) {
      const schema = reader.schemasById.get(channel.schemaId);
      if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr") {
        throw new Error(`${channel.topic}: ${schema.encoding}/${channel.messageEncoding}`);
      }
      const text = new TextDecoder().decode(schema.data);
      decoders.set(channel.id, new MessageReader(parse(text, { ros2: true })));
      topics.set(channel.id, { topic: channel.topic, type: schema.name, count: 0, first: null });
    }
    for await (const message of reader.readMessages()) {
      const entry = topics.get(message.channelId);
      const decoded = decoders.get(message.channelId).readMessage(message.data);
      if (entry.count === 0) entry.first = decoded;
      entry.count += 1;
    }
    console.log(`${path}: ok`);
    for (const t of topics.values()) {
      const f = t.first;
      const main = f.linear_acceleration ?? f.accel?.linear ?? f.point ?? f.vector ?? { data: f.data };
      console.log(`  ${t.topic} ${t.type} ${t.count} first stamp ${f.header ? `${f.header.stamp.sec}.${String(f.header.stamp.nanosec).padStart(9, "0")}` : "-"} ${JSON.stringify(main)}`);
    }
  } catch (err) {
    failed += 1;
    console.log(`${path}: FAILED ${err.message}`);
  } finally {
    await handle.close();
  }
}
process.exit(failed ? 1 : 0);
