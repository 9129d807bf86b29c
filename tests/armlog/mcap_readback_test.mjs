// armlog mcap, read back with the official MCAP library (npm's @mcap/core, installed by
// tools/setup.sh into tools/arm_viewer/node_modules) and compared with armlog csv:
//   node mcap_readback_test.mjs --armlog BIN --modules DIR LOG...
// Per LOG: `armlog mcap` writes it; McapIndexedReader opens it through its summary (footer,
// summary offsets, statistics, chunk indexes: what a viewer seeks with) and McapStreamReader
// reads it linearly with CRC checks. Every message must equal the row `armlog csv --output-dir`
// wrote for it: the same channels and counts, log time = @log_utime * 1000 ns, publish time =
// utime * 1000 ns, sequence = seq, and every CSV cell the JSON value at its path (integers as
// exact decimal text, doubles bit for bit through 17 digits, nan/inf as JSON null, booleans 0/1,
// strings equal). No tolerance: both come from the same bytes. Then the same for the log cut
// short (exit 3 from both, the same damage line, every message before the damage).
// Prints "N passed, M failed"; exit 0 all passed, 1 a failure, 77 skip (no @mcap/core).
import { spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import os from 'node:os';
import path from 'node:path';

const args = process.argv.slice(2);
const opt = { logs: [] };
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--armlog') opt.armlog = args[++i];
  else if (args[i] === '--modules') opt.modules = args[++i];
  else opt.logs.push(args[i]);
}
if (!existsSync(path.join(opt.modules, '@mcap', 'core'))) {
  console.log(`skip: ${opt.modules}/@mcap/core is missing (tools/setup.sh runs npm install)`);
  process.exit(77);
}
const mcap = createRequire(path.resolve(opt.modules, 'noop.js'))('@mcap/core');

let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) passed++;
  else {
    failed++;
    console.log(`FAIL: ${what}`);
  }
  return ok;
}

// JSON with integers beyond 2^53 kept exact: integer literals of 16 or more digits become
// strings before JSON.parse (the test logs' strings hold no such digits after a ':', '[' or ',').
function parseExact(text) {
  return JSON.parse(text.replace(/([:[,])(-?\d{16,})(?=[,\]}])/g, '$1"$2"'));
}

// RFC 4180 CSV (quotes, doubled quotes, newlines inside quotes).
function parseCsv(text) {
  const rows = [];
  let row = [];
  let cell = '';
  let quoted = false;
  for (let i = 0; i < text.length; i++) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { cell += '"'; i++; }
      else if (c === '"') quoted = false;
      else cell += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { row.push(cell); cell = ''; }
    else if (c === '\n') { row.push(cell); rows.push(row); row = []; cell = ''; }
    else cell += c;
  }
  if (cell !== '' || row.length) { row.push(cell); rows.push(row); }
  return rows;
}

// [path, value, schema type] of a message in field order, as armlog csv names its columns.
function flatten(value, schema, prefix, out) {
  if (schema.type === 'object') {
    for (const [name, sub] of Object.entries(schema.properties)) {
      flatten(value[name], sub, prefix ? `${prefix}.${name}` : name, out);
    }
  } else if (schema.type === 'array') {
    value.forEach((v, i) => flatten(v, schema.items, `${prefix}[${i}]`, out));
  } else {
    out.push([prefix, value, schema.type]);
  }
  return out;
}

function sameCell(cell, value, type) {
  if (Array.isArray(type)) {  // ["number", "null"]: a double
    if (value === null) return cell === 'nan' || cell === 'inf' || cell === '-inf';
    const c = Number(cell);
    const a = new Float64Array([c, value]);
    const u = new BigUint64Array(a.buffer);
    return cell !== '' && u[0] === u[1];
  }
  if (type === 'boolean') return cell === (value ? '1' : '0');
  if (type === 'integer') return cell === String(value);
  return cell === value;
}

function run(argv) {
  return spawnSync(argv[0], argv.slice(1), { encoding: 'utf8' });
}

async function compare(log, tmp, label, expectRc) {
  const file = path.join(tmp, 'run.mcap');
  const m = run([opt.armlog, 'mcap', log, '-o', file]);
  check(m.status === expectRc, `${label}: armlog mcap exit ${m.status}, expected ${expectRc}: ${m.stderr}`);
  const csvDir = path.join(tmp, 'csv');
  rmSync(csvDir, { recursive: true, force: true });
  const c = run([opt.armlog, 'csv', log, '--channel', '.*', '--output-dir', csvDir]);
  check(c.status === expectRc, `${label}: armlog csv exit ${c.status}: ${c.stderr}`);
  const damage = (s) => s.split('\n').filter((l) => l.startsWith('armlog: damaged'));
  check(JSON.stringify(damage(m.stderr)) === JSON.stringify(damage(c.stderr)),
    `${label}: damage lines differ: mcap ${damage(m.stderr)} csv ${damage(c.stderr)}`);
  const csv = {};
  for (const line of c.stdout.split('\n').filter(Boolean)) {
    const [p, , channel] = line.split('\t');
    csv[channel] = parseCsv(readFileSync(p, 'utf8'));
  }

  const bytes = readFileSync(file);
  const readable = {
    size: async () => BigInt(bytes.length),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  };
  const reader = await mcap.McapIndexedReader.Initialize({ readable });
  const stats = reader.statistics;
  const csvRows = Object.values(csv).reduce((n, rows) => n + rows.length - 1, 0);
  check(stats && stats.messageCount === BigInt(csvRows),
    `${label}: statistics say ${stats && stats.messageCount} messages, csv has ${csvRows} rows`);
  check(reader.chunkIndexes.length > 0 && stats.chunkCount === reader.chunkIndexes.length,
    `${label}: ${reader.chunkIndexes.length} chunk indexes, statistics ${stats && stats.chunkCount}`);
  const topics = [...reader.channelsById.values()].map((ch) => ch.topic).sort();
  check(JSON.stringify(topics) === JSON.stringify(Object.keys(csv).sort()),
    `${label}: channels differ: mcap ${topics} csv ${Object.keys(csv).sort()}`);
  for (const ch of reader.channelsById.values()) {
    check(ch.messageEncoding === 'json', `${label}: ${ch.topic} encoding ${ch.messageEncoding}`);
    const s = reader.schemasById.get(ch.schemaId);
    check(s && s.encoding === 'jsonschema' && s.name === `arm_msgs.${ch.metadata.get('lcm_type')}`,
      `${label}: ${ch.topic} schema ${s && s.name} ${s && s.encoding}`);
    check(stats.channelMessageCounts.get(ch.id) === BigInt(csv[ch.topic].length - 1),
      `${label}: ${ch.topic} count ${stats.channelMessageCounts.get(ch.id)}`);
  }
  const stateSchema = [...reader.schemasById.values()].find((s) => s.name === 'arm_msgs.arm_state_t');
  if (stateSchema) {
    const js = JSON.parse(new TextDecoder().decode(stateSchema.data));
    check(js.properties.q.description.startsWith('[rad] ') &&
          js.properties.tau_applied.description.startsWith('[N m] '),
      `${label}: arm_state_t schema descriptions lack their units: ${js.properties.q.description}`);
  }

  // Seeking: messages from the middle of the log time span on, through the chunk index.
  const mid = stats.messageStartTime + (stats.messageEndTime - stats.messageStartTime) / 2n;
  let fromMid = 0;
  for await (const msg of reader.readMessages({ startTime: mid })) {
    if (msg.logTime < mid) { fromMid = -1; break; }
    fromMid++;
  }
  check(fromMid > 0 && fromMid < csvRows, `${label}: ${fromMid} messages from the middle on`);

  const next = {};
  let cells = 0;
  const bad = [];
  for await (const msg of reader.readMessages()) {
    const ch = reader.channelsById.get(msg.channelId);
    const schema = JSON.parse(new TextDecoder().decode(reader.schemasById.get(ch.schemaId).data));
    const value = parseExact(new TextDecoder().decode(msg.data));
    const rows = csv[ch.topic];
    const header = rows[0];
    const i = (next[ch.topic] = (next[ch.topic] || 0) + 1);
    const row = rows[i];
    if (!row) { bad.push(`${ch.topic}: more messages than csv rows`); continue; }
    const cell = (name) => row[header.indexOf(name)];
    if (msg.logTime !== BigInt(cell('@log_utime')) * 1000n) bad.push(`${ch.topic} #${i} log time`);
    const utime = BigInt(value.utime);
    if (msg.publishTime !== (utime > 0n ? utime * 1000n : 0n)) bad.push(`${ch.topic} #${i} publish time`);
    if (msg.sequence !== Number(BigInt.asUintN(32, BigInt(value.seq)))) bad.push(`${ch.topic} #${i} sequence`);
    const flat = flatten(value, schema, '', []);
    const byPath = new Map(flat.map(([p, v, t]) => [p, [v, t]]));
    for (let k = 0; k < header.length; k++) {
      if (header[k].startsWith('@')) continue;
      cells++;
      const got = byPath.get(header[k]);
      if (!got) {
        if (row[k] !== '') bad.push(`${ch.topic} #${i} ${header[k]}: csv '${row[k]}', no JSON value`);
        continue;
      }
      if (!sameCell(row[k], got[0], got[1])) {
        bad.push(`${ch.topic} #${i} ${header[k]}: csv '${row[k]}' json ${JSON.stringify(got[0])}`);
      }
    }
    if (i === 1) {
      const lacking = flat.map(([p]) => p).filter((p) => !header.includes(p));
      if (lacking.length) bad.push(`${ch.topic}: csv lacks columns ${lacking}`);
    }
  }
  for (const [topic, rows] of Object.entries(csv)) {
    if ((next[topic] || 0) !== rows.length - 1) bad.push(`${topic}: ${next[topic]} messages, ${rows.length - 1} rows`);
  }
  check(bad.length === 0, `${label}: ${bad.length} differences, first: ${bad.slice(0, 3).join('; ')}`);
  check(cells > 0, `${label}: no cell compared`);

  // Linear read with CRC validation (chunk CRCs), every record well formed.
  const stream = new mcap.McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  let records = 0;
  let streamMessages = 0;
  let error = '';
  try {
    for (let r; (r = stream.nextRecord());) {
      records++;
      if (r.type === 'Message') streamMessages++;
    }
  } catch (e) {
    error = String(e);
  }
  check(error === '' && stream.done() && streamMessages === csvRows,
    `${label}: stream read: ${error} done ${stream.done()} ${streamMessages} messages of ${csvRows}`);
  console.log(`${label}: ${csvRows} messages, ${cells} cells equal, ${reader.chunkIndexes.length} chunks, ${records} records`);
}

const tmp = mkdtempSync(path.join(os.tmpdir(), 'armlog_mcap.'));
try {
  for (const log of opt.logs) {
    const label = path.basename(log);
    await compare(log, tmp, label, 0);
    const data = readFileSync(log);
    const cut = path.join(tmp, 'cut.lcm');
    writeFileSync(cut, data.subarray(0, Math.floor(data.length * 2 / 3)));
    await compare(cut, tmp, `${label} cut`, 3);
  }
} finally {
  rmSync(tmp, { recursive: true, force: true });
}
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
