// Reads a mission's MCAP with the reference TypeScript reader (npm @mcap/core) and checks it
// against the mission's own outputs and Foxglove's published JSON schemas (npm
// @foxglove/schemas, validated with ajv). Run by ctest with Debian's node:
//   node check_mcap.cjs RUN_DIR        (RUN_DIR holds mission.mcap, metrics.json, trajectory.json)
// Exits 1 with one line per failed check.
'use strict';
const fs = require('fs');
const path = require('path');
const { McapIndexedReader, McapStreamReader } = require('@mcap/core');
const schemas = require('@foxglove/schemas/jsonschema');
const Ajv = require('ajv');

const runDir = process.argv[2];
if (!runDir) { console.error('usage: node check_mcap.cjs RUN_DIR'); process.exit(2); }
const bytes = fs.readFileSync(path.join(runDir, 'mission.mcap'));
const metrics = JSON.parse(fs.readFileSync(path.join(runDir, 'metrics.json'), 'utf8'));
const trajectory = JSON.parse(fs.readFileSync(path.join(runDir, 'trajectory.json'), 'utf8'));

const failures = [];
function check(ok, what) {
  if (!ok) failures.push(what);
  return ok;
}

function readable(buf) {
  return {
    size: async () => BigInt(buf.length),
    read: async (offset, size) => {
      if (offset + size > BigInt(buf.length)) throw new Error(`read past the end (${offset}+${size} of ${buf.length})`);
      return buf.subarray(Number(offset), Number(offset + size));
    },
  };
}

const ajv = new Ajv({ allErrors: true });
const validators = new Map();
function validatorFor(schemaName) {
  if (!validators.has(schemaName)) {
    const fox = schemaName.startsWith('foxglove.') ? schemas[schemaName.slice('foxglove.'.length)] : undefined;
    validators.set(schemaName, fox ? ajv.compile(fox) : null);
  }
  return validators.get(schemaName);
}

function nsOf(stamp) { return BigInt(stamp.sec) * 1000000000n + BigInt(stamp.nsec); }

/** Checks one decoded message beyond its schema: base64 payloads and their sizes. */
function checkPayload(topic, msg, logTime) {
  if (msg.timestamp) check(nsOf(msg.timestamp) === logTime, `${topic}: timestamp ${JSON.stringify(msg.timestamp)} is not the log time ${logTime}`);
  if (topic === '/lidar/points') {
    const data = Buffer.from(msg.data, 'base64');
    check(msg.point_stride === 12 && data.length % 12 === 0, `${topic}: ${data.length} bytes of data for stride ${msg.point_stride}`);
    check(msg.fields.map((f) => f.name).join('') === 'xyz', `${topic}: fields ${JSON.stringify(msg.fields)}`);
  } else if (topic === '/camera/panorama') {
    const data = Buffer.from(msg.data, 'base64');
    check(msg.format === 'jpeg' && data[0] === 0xff && data[1] === 0xd8, `${topic}: not a JPEG (${msg.format})`);
  } else if (topic === '/coverage') {
    for (const k of ['t_s', 'c_o', 'c_s', 'dist_m', 'n_post']) check(typeof msg[k] === 'number', `${topic}: field ${k} missing`);
  }
}

async function indexedRead() {
  const reader = await McapIndexedReader.Initialize({ readable: readable(bytes) });
  check(reader.chunkIndexes.length > 0, 'no chunk indexes in the summary');
  check(reader.statistics !== undefined, 'no Statistics in the summary');
  const perTopic = new Map();
  let last = -1n, invalid = 0;
  for await (const m of reader.readMessages()) {
    const channel = reader.channelsById.get(m.channelId);
    const schema = reader.schemasById.get(channel.schemaId);
    check(channel.messageEncoding === 'json' && schema.encoding === 'jsonschema', `${channel.topic}: encoding ${channel.messageEncoding}/${schema.encoding}`);
    check(m.logTime >= last, `messages out of log-time order at ${m.logTime}`);
    last = m.logTime;
    const msg = JSON.parse(Buffer.from(m.data).toString('utf8'));
    const validate = validatorFor(schema.name);
    if (schema.name.startsWith('foxglove.')) {
      check(validate !== null, `${channel.topic}: no Foxglove schema named ${schema.name}`);
      if (validate && !validate(msg) && invalid++ < 5) failures.push(`${channel.topic}: ${ajv.errorsText(validate.errors)}`);
    }
    checkPayload(channel.topic, msg, m.logTime);
    if (!perTopic.has(channel.topic)) perTopic.set(channel.topic, []);
    perTopic.get(channel.topic).push(m.logTime);
  }
  check(invalid === 0, `${invalid} messages fail their Foxglove schema`);

  // The summary's counts are the messages' counts.
  const stats = reader.statistics;
  let total = 0;
  for (const [id, n] of stats.channelMessageCounts) {
    const topic = reader.channelsById.get(id).topic;
    const got = (perTopic.get(topic) || []).length;
    total += got;
    check(BigInt(got) === n, `Statistics: ${topic} ${n} messages, the reader found ${got}`);
  }
  check(BigInt(total) === stats.messageCount, `Statistics.messageCount ${stats.messageCount}, read ${total}`);
  check(stats.chunkCount === reader.chunkIndexes.length, 'Statistics.chunkCount differs from the chunk indexes');

  // Seeking by time: a window returns exactly the messages inside it.
  const all = [...perTopic.values()].flat().sort((a, b) => (a < b ? -1 : a > b ? 1 : 0));
  const lo = all[Math.floor(all.length / 3)], hi = all[Math.floor((2 * all.length) / 3)];
  let inWindow = 0;
  for await (const m of reader.readMessages({ startTime: lo, endTime: hi })) {
    check(m.logTime >= lo && m.logTime <= hi, `seek: message at ${m.logTime} outside [${lo}, ${hi}]`);
    ++inWindow;
  }
  check(inWindow === all.filter((t) => t >= lo && t <= hi).length, `seek: ${inWindow} messages in [${lo}, ${hi}]`);
  return perTopic;
}

/** Reads front to back; returns per-topic log times in file order. */
function streamRead(buf) {
  const reader = new McapStreamReader({ validateCrcs: true });
  reader.append(buf);
  const channels = new Map(), perTopic = new Map();
  for (let r; (r = reader.nextRecord()); ) {
    if (r.type === 'Channel') channels.set(r.id, r.topic);
    if (r.type === 'Message') {
      const topic = channels.get(r.channelId);
      if (!perTopic.has(topic)) perTopic.set(topic, []);
      perTopic.get(topic).push(r.logTime);
    }
  }
  return { done: reader.done(), perTopic };
}

function damageReported(buf) {
  try {
    return streamRead(buf).done ? 'read as complete' : null;
  } catch (e) {
    return null;  // thrown as an error: reported
  }
}

async function main() {
  const indexed = await indexedRead();
  const stream = streamRead(bytes);
  check(stream.done, 'the stream reader did not reach a valid footer');
  const count = (topic) => (stream.perTopic.get(topic) || []).length;
  // One message per scan, per panorama, per posture, per metrics sample, per planner event.
  check(count('/lidar/points') === metrics.compute.scans, `/lidar/points: ${count('/lidar/points')} messages, ${metrics.compute.scans} scans`);
  check(count('/camera/panorama') === metrics.compute.frames, `/camera/panorama: ${count('/camera/panorama')} messages, ${metrics.compute.frames} frames`);
  check(count('/robot/posture') === trajectory.postures.length, `/robot/posture: ${count('/robot/posture')} messages, ${trajectory.postures.length} postures`);
  check(count('/coverage') === metrics.timeseries.length, `/coverage: ${count('/coverage')} messages, ${metrics.timeseries.length} samples`);
  check(count('/robot/posture') > 0 && count('/objects') > 0 && count('/planner/events') > 0, 'a mission of method pose records postures, objects and events');
  const postureTimes = trajectory.postures.map((p) => BigInt(Math.round(p.t * 1e9)));
  check(JSON.stringify((stream.perTopic.get('/robot/posture') || []).map(String)) === JSON.stringify(postureTimes.map(String)),
        '/robot/posture: log times are not the postures\' times');
  for (const topic of ['/lidar/points', '/camera/panorama', '/robot/posture', '/coverage', '/tf']) {
    const t = stream.perTopic.get(topic) || [];
    check(t.every((x, i) => i === 0 || t[i - 1] <= x), `${topic}: not in time order in the file`);
    check(t.length === (indexed.get(topic) || []).length, `${topic}: stream and indexed readers disagree`);
  }

  // Damage: a truncated or corrupted file is reported (an error or an incomplete read), never read as whole.
  for (const cut of [bytes.length - 1, bytes.length - 9, bytes.length - 40, Math.floor(bytes.length / 2), 100, 12, 3]) {
    const part = bytes.subarray(0, cut);
    let indexedError = null;
    try {
      await McapIndexedReader.Initialize({ readable: readable(part) });
    } catch (e) {
      indexedError = String(e.message || e);
    }
    check(indexedError !== null, `truncated to ${cut} bytes: the indexed reader accepted it`);
    const verdict = damageReported(part);
    check(verdict === null, `truncated to ${cut} bytes: the stream reader ${verdict}`);
    if (cut === Math.floor(bytes.length / 2)) console.log(`truncated to ${cut} bytes: indexed reader: ${indexedError}`);
  }
  const corrupt = Buffer.from(bytes);
  corrupt[Math.floor(corrupt.length / 3)] ^= 0x55;
  check(damageReported(corrupt) === null, 'a flipped byte in a chunk: the stream reader read the file as whole');

  const summary = [...stream.perTopic.entries()].map(([t, v]) => `${t} ${v.length}`).join(', ');
  console.log(`${path.join(runDir, 'mission.mcap')}: ${bytes.length} bytes; ${summary}`);
  if (failures.length) {
    for (const f of failures) console.error('FAIL: ' + f);
    process.exit(1);
  }
  console.log('mcap: the reference reader agrees with the mission; every message matches its Foxglove schema');
}

main().catch((e) => { console.error('FAIL: ' + (e.stack || e)); process.exit(1); });
