// The npm package (installed from its packed tarball, as a user installs it) and the C
// library (through tests/c's dump mode) against hand calculations and against the
// command line: the same numbers, bit for bit, on every bundled file and on the shared
// captures and glTF samples when ../shared/data is there. Run by `make embed-test`.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const consumer = path.join(root, 'target/npm/consumer');
const require = createRequire(path.join(consumer, 'package.json'));
const ac = require('animcurve');
const cli = path.join(root, 'target/debug/animcurve');
const cDump = path.join(root, 'target/c/test_capi');
const shared = path.resolve(root, '../shared/data');

/** Times over a clip's range and past both ends (extrapolation), as decimal text. */
function timesFor([start, end]) {
  const length = end - start || 1;
  return Array.from({ length: 49 }, (_, k) => String(start - 0.2 * length + (1.4 * length * k) / 48));
}

/** The command line's values and rotations at `times` (`extra`: e.g. `--derivative`). */
function cliRows(file, times, extra = []) {
  const out = execFileSync(cli, ['eval', file, '--times', times.join(','), '--json', ...extra], { maxBuffer: 1 << 28 });
  return JSON.parse(out).rows.map((r) => ({ values: r.values, rotations: (r.rotations ?? []).flat() }));
}

/** The C library's values and rotations at `times`. */
function cRows(file, times) {
  const out = execFileSync(cDump, ['dump', file, ...times], { maxBuffer: 1 << 28 }).toString();
  return out
    .trim()
    .split('\n')
    .map((line) => {
      const [scalars, rotations = ''] = line.split(' |');
      return {
        values: scalars.trim().split(' ').slice(1).map(Number),
        rotations: rotations.trim() ? rotations.trim().split(' ').map(Number) : [],
      };
    });
}

/** The npm package's values and rotations at `times`. */
function npmRows(clip, times) {
  return times.map((t) => ({
    values: Array.from(clip.evaluate(Number(t))),
    rotations: Array.from(clip.evaluateRotations(Number(t))),
  }));
}

function assertSameRows(file, what, got, expected, times) {
  assert.equal(got.length, expected.length, `${file}: ${what} row count`);
  got.forEach((row, i) => {
    for (const part of ['values', 'rotations']) {
      assert.equal(row[part].length, expected[i][part].length, `${file} t=${times[i]}: ${what} ${part} count`);
      row[part].forEach((v, c) => {
        assert.ok(Object.is(v, expected[i][part][c]) || (v === 0 && expected[i][part][c] === 0),
          `${file} t=${times[i]} ${part}[${c}]: ${what} ${v}, the command line ${expected[i][part][c]}`);
      });
    }
  });
}

const bundled = ['demo.anim', 'walker.anim', 'weighted.anim', 'line_and_step.anim', 'tiny_turn.anim', 'tiny.bvh', 'tiny.acz', 'two_animations.gltf', 'two_animations.gltf#turn', 'external_buffer.gltf', 'external_buffer.gltf#1', 'sparse.gltf', 'uneven.csv']
  .map((f) => path.join(root, 'testdata', f));
const sharedFiles = ['bvh/131_01.bvh', 'bvh/test_freebvh.bvh', 'cse169/sample.anim', 'cse169/wasp_walk/wasp_walk.anim', 'gltf/Fox.glb', 'gltf/Fox.glb#Run', 'gltf/SimpleSkin.gltf', 'gltf/box_animated.gltf', 'gltf/InterpolationTest/interpolation_test.gltf']
  .map((f) => path.join(shared, f));

for (const file of bundled) {
  test(`three front ends, one set of numbers: ${path.relative(root, file)}`, () => {
    const clip = ac.load(file);
    const times = timesFor(clip.range);
    const expected = cliRows(file, times);
    assertSameRows(file, 'npm', npmRows(clip, times), expected, times);
    assertSameRows(file, 'C', cRows(file, times), expected, times);
    // Each channel on its own: one-off, with a cursor, in a batch; the derivatives and
    // left limits.
    const byChannel = (f) => times.map((t, i) => ({ values: Array.from({ length: clip.channelCount }, (_, c) => f(c, Number(t), i)), rotations: [] }));
    const channels = Array.from({ length: clip.channelCount }, (_, c) => clip.channel(c));
    const cursors = channels.map(() => new ac.Cursor());
    const batches = channels.map((ch) => ch.evaluateMany(Float64Array.from(times.map(Number))));
    const scalars = expected.map((r) => ({ values: r.values, rotations: [] }));
    assertSameRows(file, 'npm one-off', byChannel((c, t) => channels[c].evaluate(t)), scalars, times);
    assertSameRows(file, 'npm cursor', byChannel((c, t) => channels[c].sample(cursors[c], t)), scalars, times);
    assertSameRows(file, 'npm batch', byChannel((c, _, i) => batches[c][i]), scalars, times);
    const slopes = cliRows(file, times, ['--derivative']).map((r) => ({ values: r.values, rotations: [] }));
    assertSameRows(file, 'npm derivative', byChannel((c, t) => channels[c].derivative(t)), slopes, times);
    const lefts = cliRows(file, times, ['--left']).map((r) => ({ values: r.values, rotations: [] }));
    assertSameRows(file, 'npm left limit', byChannel((c, t) => channels[c].evaluateLeft(t)), lefts, times);
  });
}

test('three front ends on the shared captures and glTF samples', (t) => {
  if (!fs.existsSync(shared)) {
    t.skip(`../shared/data is not beside the repository (${shared}): the shared files are not checked`);
    return;
  }
  for (const file of sharedFiles) {
    const clip = ac.load(file);
    const times = timesFor(clip.range);
    const expected = cliRows(file, times);
    assertSameRows(file, 'npm', npmRows(clip, times), expected, times);
    assertSameRows(file, 'C', cRows(file, times), expected, times);
  }
});

test('hand calculations: Hermite, extrapolation, jumps, weighted handles', () => {
  const twoKeys = (rule) => {
    const ch = new ac.Channel();
    ch.insertKey(0, 0);
    ch.insertKey(1, 2);
    ch.setRules(0, rule, rule);
    ch.setRules(1, rule, rule);
    return ch;
  };
  // Flat: 2 (3 s^2 - 2 s^3), slope 2 (6 s - 6 s^2).
  const flat = twoKeys('flat');
  assert.ok(Math.abs(flat.evaluate(0.25) - 0.3125) <= 1e-15);
  assert.ok(Math.abs(flat.derivative(0.5) - 3) <= 1e-14);
  assert.equal(flat.evaluate(-3), 0);
  assert.equal(flat.evaluate(7), 2);
  const line = twoKeys('linear');
  line.setExtrapolation('cycle', 'cycle_offset');
  assert.ok(Math.abs(line.evaluate(-0.75) - 0.5) <= 1e-15);
  assert.ok(Math.abs(line.evaluate(1.25) - 2.5) <= 1e-14);
  line.insertKey(1, 5);
  assert.equal(line.evaluate(1), 5);
  assert.equal(line.evaluateLeft(1), 2);
  // Flat handles half the span long: at u = 1/4, x = 0.296875 and y = 0.3125.
  const weighted = twoKeys('flat');
  weighted.setHandle(0, 'out', 0, 0.5);
  weighted.setHandle(1, 'in', 0, 0.5);
  assert.ok(Math.abs(weighted.evaluate(0.296875) - 0.3125) <= 1e-12);
  assert.ok(Math.abs(weighted.derivative(0.296875) - 2.25 / 0.9375) <= 1e-9);
  const key = weighted.key(0);
  assert.deepEqual([key.ruleIn, key.ruleOut, key.weightIn, key.weightOut], ['flat', 'fixed', undefined, 0.5]);
  // The batch and a cursor give the one-off evaluation's bits.
  const times = Float64Array.from([-0.5, 0.1, 0.3, 0.9, 1.7]);
  const many = flat.evaluateMany(times);
  const cursor = new ac.Cursor();
  times.forEach((t, i) => {
    assert.equal(many[i], flat.evaluate(t));
    assert.equal(flat.sample(cursor, t), many[i]);
  });
});

test('refusals say where and what was expected', () => {
  const ch = new ac.Channel();
  ch.insertKey(0, 0);
  ch.insertKey(1, 2);
  assert.throws(() => ch.setRules(0, 'bendy', 'flat'), /ruleIn: expected a tangent rule \(flat, linear/);
  assert.throws(() => ch.setExtrapolation('constant', 'wrap'), /after: expected an extrapolation mode/);
  assert.throws(() => ch.evaluateMany(Float64Array.of(0), 'slope'), /query: expected a query \(value, value_left/);
  assert.throws(() => ch.insertKey(NaN, 1), /must be a finite number/);
  assert.throws(() => ch.insertKey(1, 3).valueOf() && ch.insertKey(1, 4), /three keys at t=1/);
  assert.throws(() => ch.setHandle(0, 'up', 0, 0.5), /side: expected "in" or "out"/);
  assert.throws(() => ch.setHandle(0, 'out', 0, -1), /finite length of time >= 0/);
  assert.throws(() => ch.key(9), /expected a key index below 3, found 9/);
  // An output past the WebAssembly memory (4 GiB) is a thrown error, not a trap, and the
  // module goes on working: a million times of a thousand channels would be 8 GB.
  const wide = Array.from({ length: 1000 }, (_, i) => `channel ${i} { extrapolate constant constant keys 1 { 0 ${i} flat flat } }`);
  const wideClip = ac.Clip.fromBytes('wide.anim', new TextEncoder().encode(`animation { range 0 1 numchannels 1000 ${wide.join(' ')} }`));
  assert.throws(() => wideClip.evaluateMany(new Float64Array(1e6)), /times: 1000000 times x 1000 values a time \(7\.5 GiB\) cannot be allocated/);
  assert.equal(wideClip.evaluateMany(Float64Array.of(0, 1))[1999], 999);
  const raw = ac.load(path.join(root, 'testdata/tiny.bvh')).channel(0);
  assert.equal(raw.kind, 'raw');
  assert.throws(() => raw.setValue(0, 1), /this channel is raw; only keyframe channels have keys to edit/);
  assert.throws(() => ac.Clip.fromBytes('junk.bin', new TextEncoder().encode('PNG not an animation')), /junk\.bin: not a file animcurve reads/);
  // A .gltf's separate buffer: from bytes alone it is refused; given, it is read.
  const gltf = path.join(root, 'testdata/external_buffer.gltf');
  const [json, bin] = [fs.readFileSync(gltf), fs.readFileSync(path.join(root, 'testdata/external_buffer.bin'))];
  assert.throws(() => ac.Clip.fromBytes('external_buffer.gltf', json), /buffer 0 is the external file 'external_buffer.bin', and no folder was given/);
  assert.throws(() => ac.Clip.fromGltf('external_buffer.gltf', json, ['other.bin'], [bin]), /'external_buffer.bin', which was not given \(given: other\.bin\)/);
  assert.throws(() => ac.Clip.fromGltf('external_buffer.gltf', json, ['external_buffer.bin'], []), /files: expected one file for each of the 1 uris, found 0/);
  assert.deepEqual(Array.from(ac.Clip.fromGltf('g', json, ['external_buffer.bin'], [bin]).evaluate(0.5)), Array.from(ac.load(gltf).evaluate(0.5)));
  // Another animation, by name or index; a name the file lacks is refused with the names it has.
  const turn = ac.Clip.fromGltf('g', json, ['external_buffer.bin'], [bin], 'turn');
  assert.equal(turn.rotationCount, 1);
  assert.deepEqual(Array.from(turn.evaluateRotations(0.25)), Array.from(ac.load(`${gltf}#1`).evaluateRotations(0.25)));
  assert.throws(() => ac.load(`${gltf}#walk`), /no animation 'walk' \(it has 'move', 'turn'\)/);
  // The names `#name` picks, from the document alone (its buffer file not given).
  assert.deepEqual(ac.animationNames('external_buffer.gltf', json), ['move', 'turn']);
  assert.throws(() => ac.animationNames('demo.anim', fs.readFileSync(path.join(root, 'testdata/demo.anim'))), /demo\.anim: not a glTF \(\.gltf or \.glb\): only a glTF has named animations/);
  assert.throws(() => ac.Clip.fromBytes('tiny.bvh', fs.readFileSync(path.join(root, 'testdata/tiny.bvh')), 'Run'), /'#Run' picks one of a glTF's animations; this file is not a glTF/);
  // A file the CLI refuses is refused with the CLI's words (line and column).
  const bad = path.join(root, 'testdata/bad_rule.anim');
  let cliMessage = '';
  try {
    execFileSync(cli, ['info', bad], { stdio: 'pipe' });
  } catch (e) {
    cliMessage = e.stderr.toString().trim().replace(/^animcurve: /, '');
  }
  assert.match(cliMessage, /bad_rule\.anim:\d+:\d+: expected a tangent rule/);
  assert.throws(() => ac.load(bad), (e) => e.message === cliMessage);
});

test('players: loops, events, root motion; compiled playback within its bound', () => {
  const clip = ac.load(path.join(root, 'testdata/weighted.anim'));
  assert.deepEqual(clip.markers.map((m) => [m.name, m.time]), [['step', 1], ['land', 2.5]]);
  const player = clip.player(1, 'loop');
  assert.deepEqual(player.advanceWithEvents(0.5), []);
  assert.deepEqual(player.advanceWithEvents(1).map((e) => [e.name, e.time, e.position]), [['step', 1, 1]]);
  assert.deepEqual(player.advanceWithEvents(2).map((e) => [e.name, e.time, e.position]), [['land', 2.5, 2.5]]);
  assert.ok(Math.abs(player.clipTime - 0.5) <= 1e-12); // 3.5 wrapped into [0, 3)
  assert.equal(player.pose()[0], clip.evaluate(player.clipTime)[0]);
  player.seek(0);
  const name = clip.names[0];
  const delta = player.advanceWithRoot(3, [name, '', '', '']);
  assert.ok(Math.abs(delta[0] - 0.25) <= 1e-12); // the last key's value less the first's
  assert.throws(() => player.advanceWithRoot(0.1, ['nope', '', '', '']), /no scalar channel named 'nope'/);
  assert.throws(() => clip.player(1, 'forever'), /mode: expected a play mode/);

  const compiled = clip.compile();
  const other = compiled.instance();
  assert.equal(compiled.columns, 1);
  for (let i = 0; i <= 300; i++) {
    const t = i / 100;
    const pose = compiled.pose(t);
    other.pose(3 - t);
    assert.ok(Math.abs(pose[0] - clip.evaluate(t)[0]) <= 1.2e-5, `t=${t}`);
  }
});

test('a looping player plays a glTF rig\'s channels and rotations as the command line evaluates them', () => {
  const file = path.join(root, 'testdata', 'two_animations.gltf#turn');
  const clip = ac.load(file);
  assert.ok(clip.rotationCount > 0, 'the fixture has rotation tracks');
  const [start, end] = clip.range;
  const player = clip.player(1.5, 'loop');
  const dt = 0.07;
  const steps = Array.from({ length: 40 }, (_, k) => k + 1);
  const rows = steps.map(() => {
    player.advance(dt);
    return { values: Array.from(player.pose()), rotations: Array.from(player.rotations()) };
  });
  // Clip time by hand: the position wrapped into the range.
  const times = steps.map((k) => {
    const position = start + 1.5 * dt * k;
    return String(start + ((position - start) % (end - start)));
  });
  const expected = cliRows(file, times);
  rows.forEach((row, i) => {
    for (const part of ['values', 'rotations']) {
      assert.equal(row[part].length, expected[i][part].length, `step ${i + 1}: ${part} count`);
      row[part].forEach((v, c) => assert.ok(Math.abs(v - expected[i][part][c]) <= 1e-12, `step ${i + 1} ${part}[${c}]: ${v} vs ${expected[i][part][c]}`));
    }
  });
});

test('a compiled mixer blends layers by the formulas, computed here from each layer\'s own pose', () => {
  const walker = ac.load(path.join(root, 'testdata', 'walker.anim')).compile();
  const [a, b, r] = [0.2, 0.7, 0.1].map((t) => walker.instance().pose(t));
  const mixer = new ac.CompiledMixer(walker);
  assert.equal(mixer.addLayer(walker), 0);
  assert.equal(mixer.addLayer(walker, 'override'), 1);
  assert.equal(mixer.layerCount, 2);
  assert.equal(mixer.columns, 51);
  const near = (got, want, what) => got.forEach((v, c) => assert.ok(Math.abs(v - want[c]) <= 2e-6 * (1 + Math.abs(want[c])), `${what}[${c}]: ${v} vs ${want[c]}`));
  for (const w of [0, 0.35, 1]) {
    mixer.setWeight(1, w);
    near(mixer.pose(Float64Array.from([0.2, 0.7])), a.map((x, c) => x + w * (b[c] - x)), `override ${w}`);
  }
  const mask = Float64Array.from({ length: 51 }, (_, c) => (c < 25 ? 1 : 0));
  mixer.setMask(1, mask, new Float64Array(0));
  mixer.setWeight(1, 0.35);
  near(mixer.pose(Float64Array.from([0.2, 0.7])), a.map((x, c) => (c < 25 ? x + 0.35 * (b[c] - x) : x)), 'masked');
  const additive = new ac.CompiledMixer(walker);
  additive.addLayer(walker);
  additive.addLayer(walker, 'additive');
  additive.setReferenceTime(1, 0.1);
  additive.setWeight(1, 0.5);
  near(additive.pose(Float64Array.from([0.2, 0.7])), a.map((x, c) => x + 0.5 * (b[c] - r[c])), 'additive');
  assert.throws(() => mixer.addLayer(walker, 'mix'), /blend: expected a blend \(override, additive\), found 'mix'/);
  assert.throws(() => mixer.setWeight(1, 2), /weight: /);
  assert.throws(() => mixer.pose(Float64Array.from([0.2])), /layer times/);
  const other = ac.load(path.join(root, 'testdata', 'weighted.anim')).compile();
  assert.throws(() => mixer.addLayer(other), /clip: /);
});

test('the web build gives the Node build\'s numbers', async () => {
  const web = await import(pathToFileURL(path.join(consumer, 'node_modules/animcurve/web.js')).href);
  const wasm = fs.readFileSync(path.join(consumer, 'node_modules/animcurve/pkg/web/animcurve_js_bg.wasm'));
  await web.init({ module_or_path: wasm });
  // (A `file#name` entry read as the file's bytes and the animation's name.)
  for (const [file, animation] of bundled.filter((f) => !f.includes('external_buffer.gltf')).map((f) => f.split('#'))) {
    const bytes = fs.readFileSync(file);
    const [inNode, inWeb] = [ac.Clip.fromBytes(file, bytes, animation), web.Clip.fromBytes(file, bytes, animation)];
    for (const t of timesFor(inNode.range).map(Number)) {
      assert.deepEqual(Array.from(inWeb.evaluate(t)), Array.from(inNode.evaluate(t)), `${file} t=${t}`);
      assert.deepEqual(Array.from(inWeb.evaluateRotations(t)), Array.from(inNode.evaluateRotations(t)), `${file} t=${t}`);
    }
  }
});

test("the package README's Node example runs and returns the values its comments give", () => {
  const readme = fs.readFileSync(path.join(root, 'bindings/npm/README.md'), 'utf8');
  const block = readme.split('## Node')[1].match(/```js\n([\s\S]*?)```/)[1];
  const checked = [];
  // `expr; // 0.3125` (a comment that starts with a number) is checked; the rest runs.
  const code = block
    .replace("'walk.anim'", JSON.stringify(path.join(root, 'testdata/walker.anim')))
    .split('\n')
    .map((line) => {
      const claim = line.match(/^(.*?);\s*\/\/\s*(-?\d[\d.]*)\b/);
      return claim ? `check(${JSON.stringify(claim[1])}, ${claim[1]}, ${claim[2]});` : line;
    })
    .join('\n');
  new Function('require', 'check', code)(require, (text, got, want) => {
    assert.equal(got, want, text);
    checked.push(text);
  });
  assert.deepEqual(checked, ['ch.evaluate(0.25)', 'ch.derivative(0.5)']);
});
