// The npm package's costs (`make bench-npm`): the channel bench's 1000-key curve through
// the WebAssembly core from JavaScript, one call per sample and in a batch, and a player's
// pose of the bundled walker. Medians of 11 runs, ns per sample (or per pose).
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const require = createRequire(path.join(root, 'target/npm/consumer/package.json'));
const ac = require('animcurve');

const KEYS = 1000;
const SAMPLES = 1_000_000;

/** benches/channel.rs's generator (Knuth's MMIX LCG), so the curve is the same. */
function lcg(seed) {
  let state = BigInt(seed);
  return () => {
    state = (state * 6364136223846793005n + 1442695040888963407n) & 0xffffffffffffffffn;
    return Number(state >> 11n) / 2 ** 53;
  };
}

function channel(meanGap) {
  const unit = lcg(7);
  const ch = new ac.Channel();
  let t = 0;
  for (let i = 0; i < KEYS; i++) {
    t += meanGap * (0.5 + unit());
    ch.insertKey(t, unit() * 2 - 1);
  }
  ch.setExtrapolation('cycle', 'cycle');
  return ch;
}

function median(runs, work) {
  const times = [];
  for (let r = 0; r < runs; r++) {
    const start = process.hrtime.bigint();
    work();
    times.push(Number(process.hrtime.bigint() - start));
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(runs / 2)];
}

const long = channel(SAMPLES / 60 / KEYS);
const short = channel(0.1);
const [l0] = long.keyRange;
const [t0, t1] = short.keyRange;
const frames = Float64Array.from({ length: SAMPLES }, (_, i) => l0 + i / 60);
const unit = lcg(11);
const random = Float64Array.from({ length: SAMPLES }, () => t0 + (t1 - t0) * unit());
const out = new Float64Array(SAMPLES);
let sink = 0;

const rows = [];
const per = (name, ns, count) => rows.push([name, (ns / count).toFixed(2)]);
per('channel.sample(cursor, t), 60 fps in range', median(11, () => {
  const cursor = new ac.Cursor();
  for (let i = 0; i < SAMPLES; i++) out[i] = long.sample(cursor, frames[i]);
  cursor.free();
}), SAMPLES);
per('channel.evaluateMany(times), 60 fps in range', median(11, () => {
  sink += long.evaluateMany(frames)[7];
}), SAMPLES);
per('channel.evaluate(t), random times', median(11, () => {
  for (let i = 0; i < SAMPLES; i++) out[i] = short.evaluate(random[i]);
}), SAMPLES);
// The channel bench's weighted curve: the short curve's keys with their slopes fixed and
// every handle 0.2 to 0.6 of its span (benches/channel.rs's generator and seed), played at
// 60 fps folded into the key range, beside the same keys as Hermite spans.
const weighted = channel(0.1);
{
  const unit13 = lcg(13);
  const times = Array.from({ length: KEYS }, (_, i) => short.key(i).time);
  const gap = (j) => Math.abs(times[Math.min(j, KEYS - 1)] - times[Math.max(j - 1, 0)]);
  for (let i = 0; i < KEYS; i++) {
    const k = short.key(i);
    weighted.setHandle(i, 'in', k.tangentIn, gap(i) * (0.2 + 0.4 * unit13()));
    weighted.setHandle(i, 'out', k.tangentOut, gap(i + 1) * (0.2 + 0.4 * unit13()));
  }
}
const steady = Float64Array.from({ length: SAMPLES }, (_, i) => t0 + ((i / 60) % (t1 - t0)));
for (const [name, ch] of [['Hermite', short], ['weighted', weighted]]) {
  per(`channel.sample(cursor, t), 60 fps in range of the 100 s curve, ${name}`, median(11, () => {
    const cursor = new ac.Cursor();
    for (let i = 0; i < SAMPLES; i++) out[i] = ch.sample(cursor, steady[i]);
    cursor.free();
  }), SAMPLES);
}
const walker = ac.load(path.join(root, 'testdata/walker.anim'));
const player = walker.player(1, 'loop');
const POSES = 100_000;
per(`player.advance + pose() (walker, ${walker.channelCount} channels)`, median(11, () => {
  for (let i = 0; i < POSES; i++) {
    player.advance(1 / 60);
    sink += player.pose()[1];
  }
}), POSES);

// A compiled rig that turns (the shared Fox.glb's 24 rotation tracks, when ../shared/data
// is beside the repository): the compiled form's rotation rows.
const fox = path.join(root, '..', 'shared', 'data', 'gltf', 'Fox.glb');
if (fs.existsSync(fox)) {
  const clip = ac.load(fox);
  const compiled = clip.compile();
  const [start, end] = clip.range;
  per(`compiled.pose(t) (Fox.glb, ${clip.rotationCount} rotation tracks)`, median(11, () => {
    for (let i = 0; i < POSES; i++) sink += compiled.pose(start + ((i / 60) % (end - start)))[0];
  }), POSES);
} else {
  console.log(`(${fox} is absent: the compiled rotation row is skipped)`);
}

console.log(`node ${process.version}, animcurve ${ac.version()} (ns; medians of 11 runs)\n`);
console.log('| case | ns |\n|---|---:|');
for (const [name, ns] of rows) console.log(`| ${name} | ${ns} |`);
if (Number.isNaN(sink)) console.log('');
