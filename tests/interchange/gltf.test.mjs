// The glTF files animcurve writes, read by the tools that read them:
// - the Khronos glTF validator reports no errors;
// - three.js (GLTFLoader + AnimationMixer, in node) plays each and every animated node's
//   local translation, rotation and scale equals what `animcurve eval` gives for the same
//   file, at every key time (sampled) and between keys, within 1e-6 relative (float32).
// Sources: the bundled walker (written by the project), a hand-written file of sparse
// accessors (read by both, not written), and, when ../shared/data is there,
// every shared BVH (converted and fitted), the course's wasp, every shared glTF sample
// (re-exported animation by animation) and the fox compressed and re-exported.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import validator from 'gltf-validator';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

// three's FileLoader (which reads a .gltf's data-URI buffer through fetch) reports
// progress with the browser's ProgressEvent, which node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};

const root = path.resolve(import.meta.dirname, '../..');
const cli = process.env.ANIMCURVE ?? path.join(root, 'target/debug/animcurve');
const shared = process.env.ANIMCURVE_SHARED_DATA ?? path.join(root, '../shared/data');
const out = fs.mkdtempSync(path.join(os.tmpdir(), 'animcurve-gltf-'));

const run = (...args) => execFileSync(cli, args, { encoding: 'utf8', maxBuffer: 1 << 30 });

/** Every file animcurve is asked to write: [label, output, command arguments]. */
function exports() {
  const list = [
    ['walker', 'walker.glb', ['convert', 'testdata/walker.anim', '--skel', 'testdata/walker.skel']],
    // Cycling channels over three cycles: the copies written out.
    ['walker cycled', 'walker3.gltf', ['convert', 'testdata/walker.anim', '--skel', 'testdata/walker.skel', '--range', '0', '3']],
    // Read, not written: a hand-written file of sparse accessors (one with a view, one
    // without), as three.js reads it.
    ['sparse accessors', 'sparse.gltf', ['copy', 'testdata/sparse.gltf']],
  ];
  if (!fs.existsSync(shared)) {
    console.log(`SKIP: shared data not found at ${shared} (set ANIMCURVE_SHARED_DATA); only the bundled walker`);
    return list;
  }
  const bvh = path.join(shared, 'bvh');
  for (const f of fs.readdirSync(bvh).filter((f) => f.endsWith('.bvh')).sort()) {
    const stem = f.replace(/\.bvh$/, '');
    list.push([`${f} samples`, `${stem}.glb`, ['convert', path.join(bvh, f)]]);
    list.push([`${f} fitted`, `${stem}_fit.glb`, ['fit', path.join(bvh, f), '--tolerance', '0.1']]);
  }
  const wasp = path.join(shared, 'cse169/wasp_walk');
  list.push(['wasp', 'wasp.glb', ['convert', path.join(wasp, 'wasp_walk.anim'), '--skel', path.join(wasp, 'wasp.skel')]]);
  const gltfDir = path.join(shared, 'gltf');
  const samples = ['Fox.glb', 'box_animated.gltf', 'SimpleSkin.gltf', 'InterpolationTest/interpolation_test.gltf'];
  for (const s of samples) {
    const file = path.join(gltfDir, s);
    if (!fs.existsSync(file)) continue;
    const count = animationCount(file);
    for (let a = 0; a < count; a++) {
      const stem = path.basename(s).replace(/\.(glb|gltf)$/, '');
      list.push([`${s}#${a}`, `${stem}_${a}.glb`, ['convert', `${file}#${a}`]]);
    }
  }
  // The fox compressed (its rotation tracks as rotation vectors), played back on its nodes.
  const fox = path.join(gltfDir, 'Fox.glb');
  if (fs.existsSync(fox)) {
    const acz = path.join(out, 'Fox.acz');
    run('compress', fox, '-o', acz, '--tolerance', '0.01', '--rotation-tolerance', '0.05');
    list.push(['Fox.glb compressed', 'Fox_acz.glb', ['convert', acz, '--skel', fox]]);
  }
  return list;
}

/** How many animations a glTF has, read from its JSON (or a .glb's JSON chunk). */
function animationCount(file) {
  const bytes = fs.readFileSync(file);
  const text = bytes.subarray(0, 4).toString() === 'glTF' ? bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString() : bytes.toString();
  return JSON.parse(text).animations?.length ?? 0;
}

async function load(file) {
  const bytes = fs.readFileSync(file);
  const data = file.endsWith('.glb') ? bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length) : bytes.toString();
  return new GLTFLoader().parseAsync(data, '');
}

/** Times to compare at: up to 120 of the key times and the midpoints after them. */
function sampleTimes(clip) {
  const keys = [...new Set(clip.tracks.flatMap((t) => Array.from(t.times)))].sort((a, b) => a - b);
  const step = Math.max(1, Math.floor(keys.length / 120));
  const times = [];
  for (let i = 0; i < keys.length; i += step) {
    times.push(keys[i]);
    if (i + 1 < keys.length) times.push((keys[i] + keys[i + 1]) / 2);
  }
  if (times.at(-1) !== keys.at(-1)) times.push(keys.at(-1));
  return times;
}

/** The node each of three's objects came from, by the file's node index. */
function nodesByIndex(gltf) {
  const nodes = new Map();
  gltf.scene.traverse((o) => {
    const index = gltf.parser.associations.get(o)?.nodes;
    if (index !== undefined) nodes.set(index, o);
  });
  return nodes;
}

/** The name animcurve's reader gives node `i` (its name; `node3` without one; `name#3` for a repeat). */
function animcurveNames(json) {
  const seen = new Set();
  return json.nodes.map((n, i) => {
    const base = n.name ?? `node${i}`;
    const name = seen.has(base) ? `${base}#${i}` : base;
    seen.add(base);
    return name;
  });
}

function gltfJson(file) {
  const bytes = fs.readFileSync(file);
  if (bytes.subarray(0, 4).toString() === 'glTF') return JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString());
  return JSON.parse(bytes.toString());
}

const close = (a, b) => Math.abs(a - b) <= 1e-6 * Math.max(1, Math.abs(a));

for (const [label, output, args] of exports()) {
  test(`${label}: valid glTF, and three.js plays what animcurve reads`, async () => {
    const file = path.join(out, output);
    if (args[0] === 'copy') fs.copyFileSync(path.join(root, args[1]), file);
    else execFileSync(cli, [...args, ...(args[0] === 'fit' ? ['-o', file] : [file])], { cwd: root, encoding: 'utf8' });

    const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { uri: output, maxIssues: 20 });
    const errors = report.issues.messages.filter((m) => m.severity === 0);
    assert.equal(report.issues.numErrors, 0, `${output}: ${JSON.stringify(errors, null, 1)}`);

    const gltf = await load(file);
    assert.equal(gltf.animations.length, 1, 'one animation');
    const clip = gltf.animations[0];
    const mixer = new THREE.AnimationMixer(gltf.scene);
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const nodes = nodesByIndex(gltf);
    const names = animcurveNames(gltfJson(file));
    const byName = new Map(names.map((n, i) => [n, nodes.get(i)]));

    const times = sampleTimes(clip);
    const timesFile = path.join(out, `${output}.times`);
    fs.writeFileSync(timesFile, times.map((t) => String(t)).join('\n'));
    const ours = JSON.parse(run('eval', file, '--times-file', timesFile, '--json'));
    let compared = 0;
    let worst = 0;
    ours.rows.forEach((row, r) => {
      assert.equal(row.time, times[r]);
      mixer.setTime(times[r]);
      ours.channel_names.forEach((name, c) => {
        // Node names may hold dots ("Cube.009"): the property and axis are the last two parts.
        const parts = name.split('.');
        const [property, axis] = parts.slice(-2);
        const node = parts.slice(0, -2).join('.');
        const object = byName.get(node);
        const theirs = (property === 'translation' ? object.position : object.scale)[axis];
        const gap = Math.abs(theirs - row.values[c]) / Math.max(1, Math.abs(row.values[c]));
        worst = Math.max(worst, gap);
        assert.ok(close(row.values[c], theirs), `${name} at t=${times[r]}: animcurve ${row.values[c]}, three.js ${theirs}`);
        compared++;
      });
      (ours.rotation_tracks ?? []).forEach((name, k) => {
        const q = byName.get(name.replace(/\.rotation$/, '')).quaternion;
        const [w, x, y, z] = row.rotations[k];
        const sign = Math.sign(w * q.w + x * q.x + y * q.y + z * q.z) || 1;
        for (const [a, b] of [[w, q.w], [x, q.x], [y, q.y], [z, q.z]]) {
          worst = Math.max(worst, Math.abs(a * sign - b) / Math.max(1, Math.abs(a)));
          assert.ok(close(a * sign, b), `${name} at t=${times[r]}: animcurve ${[w, x, y, z]}, three.js ${[q.w, q.x, q.y, q.z]}`);
        }
        compared++;
      });
    });
    assert.ok(compared > 0, 'something was compared');
    console.log(`${label}: ${compared} values at ${times.length} times, worst relative gap ${worst.toExponential(2)}`);
  });
}

test('markers reach three.js as the clip\'s userData.markers, in a file the validator passes', async () => {
  const walker = fs.readFileSync(path.join(root, 'testdata/walker.anim'), 'utf8');
  const marked = path.join(out, 'marked.anim');
  fs.writeFileSync(marked, walker.replace('animation {\n', 'animation {\n  version 2\n  marker step 0.25\n  marker land 0.7\n'));
  const file = path.join(out, 'marked.glb');
  run('convert', marked, file, '--skel', path.join(root, 'testdata/walker.skel'));
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { uri: 'marked.glb', maxIssues: 20 });
  assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages));
  const gltf = await load(file);
  assert.deepEqual(gltf.animations[0].userData.markers, [{ name: 'step', time: 0.25 }, { name: 'land', time: 0.7 }]);
});

test('a clip whose curves hold before its end lasts its whole range in three.js', async () => {
  // The walker held after its last keys (no cycling) in a range of 0 to 1.5.
  const walker = fs.readFileSync(path.join(root, 'testdata/walker.anim'), 'utf8');
  const held = path.join(out, 'held.anim');
  fs.writeFileSync(held, walker.replace('range 0 1\n', 'range 0 1.5\n').replace(/extrapolate cycle(_offset)? cycle(_offset)?/g, 'extrapolate constant constant'));
  const file = path.join(out, 'held.glb');
  run('convert', held, file, '--skel', path.join(root, 'testdata/walker.skel'));
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { uri: 'held.glb', maxIssues: 20 });
  assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages));
  const gltf = await load(file);
  assert.equal(gltf.animations[0].duration, 1.5);
  assert.ok(JSON.parse(run('info', file, '--json')).range[1] === 1.5);
});
