// The viewer in a real browser: Debian's Chromium, driven by playwright-core.
//
// Each test starts `animcurve view` on a copy of a fixture, so edits never touch
// testdata/. Expected numbers come from the `animcurve eval` and `animcurve pose`
// commands, run separately: the page must print exactly the same strings.
// Screenshots land in out/browser/.

import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, copyFileSync, readFileSync, writeFileSync, mkdirSync, renameSync, existsSync, readdirSync } from "node:fs";
import { tmpdir } from "node:os";
import { join, dirname, basename } from "node:path";
import { fileURLToPath } from "node:url";
import http from "node:http";
import { chromium } from "playwright-core";

const here = dirname(fileURLToPath(import.meta.url));
const root = join(here, "..", "..");
const cli = process.env.ANIMCURVE_BIN || join(root, "target", "debug", "animcurve");
const testdata = join(root, "testdata");
const shots = join(root, "out", "browser");
const shared = process.env.ANIMCURVE_SHARED_DATA || join(root, "..", "shared", "data");
mkdirSync(shots, { recursive: true });

const CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
  "--disable-component-update", "--disable-sync", "--no-first-run"];

let browser;
before(async () => {
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || "/usr/bin/chromium", args: CHROMIUM_ARGS });
});
after(async () => {
  await browser?.close();
});

/** Copy fixtures into a fresh folder; returns the folder. */
function workdir(...files) {
  const dir = mkdtempSync(join(tmpdir(), "animcurve-view-"));
  for (const f of files) copyFileSync(f, join(dir, basename(f)));
  return dir;
}

/** A fresh copy of the bundled demo clip to edit: its folder and its path. */
function demoCopy() {
  const dir = workdir(join(testdata, "demo.anim"));
  return { dir, file: join(dir, "demo.anim") };
}

/** Show only channel `i` in the graph; resolves to its keys. */
async function showChannel(page, i) {
  await page.evaluate((i) => window.animcurveView.select([i]), i);
  await page.waitForTimeout(50);
  return page.evaluate((i) => window.animcurveView.keys(i), i);
}

/** Start `animcurve view`; resolves once it prints its URL. */
function serve(file, extra = []) {
  return new Promise((resolve, reject) => {
    const proc = spawn(cli, ["view", file, "--port", "0", ...extra], { stdio: ["ignore", "pipe", "pipe"] });
    let out = "";
    let err = "";
    const timer = setTimeout(() => reject(new Error(`no URL from animcurve view: ${out} ${err}`)), 15000);
    proc.stdout.on("data", (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) {
        clearTimeout(timer);
        resolve({ url: m[0], port: +m[1], proc, output: () => out, errors: () => err });
      }
    });
    proc.stderr.on("data", (d) => (err += d));
    proc.on("exit", (code) => reject(new Error(`animcurve view exited ${code}: ${err}`)));
  });
}

/** `body(server)` against `animcurve view file ...extra`; the server is stopped after. */
async function withServer(file, extra, body) {
  const server = await serve(file, extra);
  try {
    return await body(server);
  } finally {
    await stop(server);
  }
}

function stop(server) {
  return new Promise((resolve) => {
    server.proc.removeAllListeners("exit");
    server.proc.on("exit", (code, signal) => resolve({ code, signal }));
    server.proc.kill("SIGINT");
  });
}

async function open(server, viewport = { width: 1400, height: 860 }) {
  const page = await browser.newPage({ viewport });
  const problems = [];
  page.on("pageerror", (e) => problems.push(e.message));
  await page.goto(server.url);
  await page.waitForFunction(() => window.animcurveView && (window.animcurveView.ready || window.animcurveView.error), null, { timeout: 20000 });
  const error = await page.evaluate(() => window.animcurveView.error || null);
  assert.equal(error, null, `the page could not open the file: ${error}`);
  page.problems = problems;
  return page;
}

function cliEval(file, times, channels = []) {
  const tf = join(dirname(file), "times.txt");
  writeFileSync(tf, times.map((t) => (Object.is(t, -0) ? "-0" : String(t))).join("\n") + "\n");
  const args = ["eval", file, "--times-file", tf, ...channels.flatMap((c) => ["--channel", String(c)])];
  return execFileSync(cli, args, { encoding: "utf8" });
}

/** Times over and around a range: inside, at the ends, extrapolated over several periods. */
function probeTimes(a, b) {
  const len = b > a ? b - a : 1;
  const out = [a, b, -0, 0, a - 3.5 * len, b + 2.25 * len, 1e6, -1e5 - 0.1];
  for (let i = 0; i <= 60; i++) out.push(a - len + (3 * len * i) / 60);
  return out;
}

async function sameNumbers(file, extra = []) {
  return withServer(file, extra, async (server) => {
    const page = await open(server);
    const { n, range } = await page.evaluate(() => ({
      n: window.animcurveView.state.channels.length,
      range: Array.from(window.animcurveView.state.viewer.range()),
    }));
    const times = probeTimes(range[0], range[1]);
    const channels = [...Array(n).keys()];
    const inPage = await page.evaluate(([c, t]) => window.animcurveView.evalText(c, t), [channels, times]);
    const fromCli = cliEval(file, times);
    assert.equal(inPage, fromCli, `${basename(file)}: the page and animcurve eval disagree`);
    assert.ok(fromCli.split("\n").length > 60);
    await page.close();
    return n;
  });
}

test("the page prints exactly what animcurve eval prints (project fixtures)", async () => {
  const dir = workdir(join(testdata, "demo.anim"), join(testdata, "walker.anim"), join(testdata, "tiny.bvh"), join(testdata, "tiny.acz"));
  for (const f of ["demo.anim", "walker.anim", "tiny.bvh", "tiny.acz"]) {
    const n = await sameNumbers(join(dir, f));
    assert.ok(n > 0, f);
  }
});

test("the page prints exactly what animcurve eval prints (course files and mocap)", async (t) => {
  const wasp = join(shared, "cse169", "wasp_walk", "wasp_walk.anim");
  if (!existsSync(wasp)) {
    t.skip(`no shared data at ${shared} (set ANIMCURVE_SHARED_DATA)`);
    return;
  }
  const bvhDir = join(shared, "bvh");
  const bvhs = [];
  const walk = (d) => {
    for (const e of readdirSync(d, { withFileTypes: true })) {
      if (e.isDirectory()) walk(join(d, e.name));
      else if (e.name.toLowerCase().endsWith(".bvh")) bvhs.push(join(d, e.name));
    }
  };
  if (existsSync(bvhDir)) walk(bvhDir);
  bvhs.sort();
  const dir = workdir(wasp, ...bvhs.slice(0, 1));
  const anim = join(dir, "wasp_walk.anim");
  assert.equal(await sameNumbers(anim), countChannels(anim));
  if (bvhs.length) await sameNumbers(join(dir, basename(bvhs[0])));
});

function countChannels(file) {
  const info = execFileSync(cli, ["info", file], { encoding: "utf8" });
  return +info.match(/^channels: (\d+)$/m)[1];
}

test("draws every selected curve, reads values at the cursor equal to the CLI", async () => {
  const { file } = demoCopy();
  return withServer(file, [], async (server) => {
    const page = await open(server);
    await page.waitForTimeout(100);
    // All four channels of the demo are selected and drawn.
    assert.equal(await page.locator("#channel-list li").count(), 4);
    assert.equal(await page.getAttribute("#graph", "data-curves"), "4");
    assert.equal(await page.getAttribute("#graph", "data-keys"), String(3 + 3 + 5 + 4));
    await page.screenshot({ path: join(shots, "demo-all-curves.png") });
    // Select two with a click and a ctrl-click.
    await page.locator("#channel-list li").nth(1).click();
    await page.locator("#channel-list li").nth(3).click({ modifiers: ["Control"] });
    await page.waitForTimeout(50);
    assert.equal(await page.getAttribute("#graph", "data-curves"), "2");
    // The search filters the list.
    await page.fill("#search", "2");
    assert.equal(await page.locator("#channel-list li").count(), 1);
    await page.fill("#search", "");
    // Move the cursor by typing a time; the readout matches `animcurve eval` string for string.
    for (const t of ["0.73", "2.6", "-0.35"]) {
      await page.fill("#time", t);
      await page.press("#time", "Enter");
      const shown = await page.locator("#readout td.value").allTextContents();
      const line = cliEval(file, [+t], [1, 3]).trim().split(" ");
      assert.deepEqual(shown, line.slice(1), `values at t=${t}`);
    }
    assert.deepEqual(page.problems, []);
  });
});

test("values and times near +-1e308 draw without throwing; menus list the core's words", async () => {
  const dir = mkdtempSync(join(tmpdir(), "animcurve-view-"));
  const file = join(dir, "huge.anim");
  writeFileSync(file, "animation {\n  range 0 1\n  numchannels 2\n" +
    "  channel {\n    extrapolate linear linear\n    keys 2 {\n      0 -1.7e308 linear linear\n      1 1.7e308 linear linear\n    }\n  }\n" +
    "  channel {\n    extrapolate constant constant\n    keys 2 {\n      -1.7e308 0 flat flat\n      1.7e308 1e300 flat flat\n    }\n  }\n}\n");
  return withServer(file, [], async (server) => {
    const page = await open(server);
    await page.waitForTimeout(200);
    assert.deepEqual(page.problems, [], "no exception on the page");
    assert.equal(await page.getAttribute("#graph", "data-curves"), "2");
    const view = await page.evaluate(() => window.animcurveView.state.view);
    for (const v of Object.values(view)) assert.ok(Number.isFinite(v), `a finite view: ${JSON.stringify(view)}`);
    // The menus: every word the core knows, in its order, step only outgoing.
    const outgoing = await page.locator("#rule-out option").allTextContents();
    const incoming = await page.locator("#rule-in option").allTextContents();
    assert.deepEqual(outgoing, ["flat", "linear", "smooth", "fixed", "step", "clamped", "mean", "auto_ease", "continuous", "plateau", "blender_auto", "blender_auto_clamped"]);
    assert.deepEqual(incoming, outgoing.filter((w) => w !== "step"));
  });
});

async function drag(page, from, to) {
  await page.mouse.move(from.x, from.y);
  await page.mouse.down();
  const steps = 8;
  for (let s = 1; s <= steps; s++) {
    await page.mouse.move(from.x + ((to.x - from.x) * s) / steps, from.y + ((to.y - from.y) * s) / steps);
  }
  await page.mouse.up();
}

test("drag a key and save; reload finds the edit; undo and redo", async () => {
  const { dir, file } = demoCopy();
  const original = readFileSync(file, "utf8");
  return withServer(file, [], async (server) => {
    let page = await open(server);
    const before = await showChannel(page, 1);
    const p = await page.evaluate(() => window.animcurveView.keyPoint(1, 1));
    await drag(page, p, { x: p.x + 40, y: p.y - 50 });
    const afterDrag = await page.evaluate(() => window.animcurveView.keys(1));
    assert.ok(afterDrag[4] > before[4], `key 1 moved later: ${before[4]} -> ${afterDrag[4]}`);
    assert.ok(afterDrag[5] > before[5], `key 1 moved up: ${before[5]} -> ${afterDrag[5]}`);
    assert.ok(await page.isVisible("#dirty"));
    // Undo puts it back, redo brings the edit again.
    await page.keyboard.press("Control+z");
    assert.deepEqual(await page.evaluate(() => window.animcurveView.keys(1)), before);
    await page.keyboard.press("Control+Shift+z");
    assert.deepEqual(await page.evaluate(() => window.animcurveView.keys(1)), afterDrag);
    // Change the key's outgoing rule from the menu too, then save with the button.
    await page.selectOption("#rule-out", "step");
    assert.equal((await page.evaluate(() => window.animcurveView.state.viewer.key_rules(1))).split(",")[1], "clamped step");
    const edited = await page.evaluate(() => window.animcurveView.keys(1));
    assert.equal(edited[7], 0, "a step key leaves flat");
    await page.click("#save");
    await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("Saved"));
    assert.ok(!(await page.isVisible("#dirty")));
    const saved = readFileSync(file, "utf8");
    assert.notEqual(saved, original);
    // The file on disk evaluates as the page does (checked by the CLI, separately).
    const times = probeTimes(0, 2);
    const inPage = await page.evaluate(([t]) => window.animcurveView.evalText([0, 1, 2, 3], t), [times]);
    assert.equal(cliEval(file, times), inPage);
    // Untouched channels did not change.
    assert.equal(cliEval(file, times, [0, 2, 3]), execFileSync(cli, ["eval", join(testdata, "demo.anim"), "--times-file", join(dir, "times.txt"), "--channel", "0", "--channel", "2", "--channel", "3"], { encoding: "utf8" }));
    await page.screenshot({ path: join(shots, "demo-after-edit.png") });
    await page.close();
    // A fresh page reads the saved file and finds the edit.
    page = await open(server);
    assert.deepEqual(await page.evaluate(() => window.animcurveView.keys(1)), edited);
    assert.equal((await page.evaluate(() => window.animcurveView.state.viewer.key_rules(1))).split(",")[1], "clamped step");
    await page.close();
  });
});

test("weighted handles: drag a length, Alt-drag weights a handle, tangent options save", async () => {
  const dir = workdir(join(testdata, "weighted.anim"));
  const file = join(dir, "weighted.anim");
  return withServer(file, [], async (server) => {
    const page = await open(server);
    const keys = await showChannel(page, 0);
    // The file's markers are on the ruler, and play reports them as the core does.
    assert.deepEqual(await page.evaluate(() => window.animcurveView.markers()), [{ name: "step", time: 1 }, { name: "land", time: 2.5 }]);
    assert.equal(await page.getAttribute("#graph", "data-markers"), "2");
    const passed = await page.evaluate(() => window.animcurveView.eventsBetween(0.5, 7.0, true).map((e) => `${e.name}@${e.at}`));
    assert.deepEqual(passed, ["step@1", "land@2.5", "step@4", "land@5.5", "step@7"], "(0.5, 7]: a loop of 3 s");
    const back = await page.evaluate(() => window.animcurveView.eventsBetween(2.5, 0.5, false).map((e) => e.name));
    assert.deepEqual(back, ["step"], "backward: [to, from) holds only the step");
    // Select key 1 (a click on it), then pull its weighted outgoing handle (0.2 s long).
    const k1 = await page.evaluate(() => window.animcurveView.keyPoint(0, 1));
    await page.mouse.click(k1.x, k1.y);
    const h = await page.evaluate(() => window.animcurveView.handlePoint(0, 1, 1));
    const to = await page.evaluate(([v]) => window.animcurveView.toPage(1.4, v + 0.2), [keys[5]]);
    await drag(page, h, to);
    let w = await page.evaluate(() => window.animcurveView.weights(0));
    let k = await page.evaluate(() => window.animcurveView.keys(0));
    assert.ok(Math.abs(w[3] - 0.4) < 0.01, `the handle is now about 0.4 s long: ${w[3]}`);
    assert.ok(Math.abs(k[7] - 0.5) < 0.05, `and rises 0.2 over it: slope ${k[7]}`);
    assert.equal(w[2], 0.6, "the other side keeps its length");
    // Key 2's outgoing side has no length (smooth); Alt-drag gives it one.
    const k2 = await page.evaluate(() => window.animcurveView.keyPoint(0, 2));
    await page.mouse.click(k2.x, k2.y);
    const h2 = await page.evaluate(() => window.animcurveView.handlePoint(0, 2, 1));
    const to2 = await page.evaluate(([v]) => window.animcurveView.toPage(2.3, v), [keys[9]]);
    await page.keyboard.down("Alt");
    await drag(page, h2, to2);
    await page.keyboard.up("Alt");
    w = await page.evaluate(() => window.animcurveView.weights(0));
    k = await page.evaluate(() => window.animcurveView.keys(0));
    assert.ok(Math.abs(w[5] - 0.3) < 0.01, `Alt-drag weighted the handle: ${w[5]}`);
    assert.ok(Math.abs(k[11]) < 0.05, `flat: ${k[11]}`);
    assert.equal(w[4], null, "its incoming side stays unweighted");
    // The channel's tangent options, from the panel.
    await page.selectOption("#anti-regression", "contain");
    await page.check("#loop-tangents");
    assert.equal(await page.evaluate(() => window.animcurveView.state.viewer.tangent_options(0)), "contain true");
    await page.click("#save");
    await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("Saved"));
    const saved = readFileSync(file, "utf8");
    assert.match(saved, /anti_regression contain/);
    assert.match(saved, /tangents loop/);
    assert.match(saved, /weights - 0\.3/);
    assert.match(saved, /marker step 1\n  marker land 2\.5/, "the markers are kept");
    // The saved file plays as the page does.
    const times = probeTimes(0, 3);
    const inPage = await page.evaluate(([t]) => window.animcurveView.evalText([0], t), [times]);
    assert.equal(cliEval(file, times), inPage);
    assert.deepEqual(page.problems, []);
    await page.close();
  });
});

test("frames and timecode at exact rates, drop-frame at 29.97", async () => {
  const { file } = demoCopy();
  return withServer(file, [], async (server) => {
    const page = await open(server);
    // SMPTE drop-frame by hand: frames 0 and 1 are skipped each minute but every tenth.
    const tc = (f, fps) => page.evaluate(([f, fps]) => window.animcurveView.timecode(f, fps), [f, fps]);
    assert.equal(await tc(1799, 30000 / 1001), "00:00:59;29");
    assert.equal(await tc(1800, 30000 / 1001), "00:01:00;02");
    assert.equal(await tc(17982, 30000 / 1001), "00:10:00;00");
    assert.equal(await tc(86400, 24), "01:00:00:00");
    assert.equal(await tc(47, 24000 / 1001), "00:00:01:23");
    await page.selectOption("#fps", "30000/1001");
    await page.evaluate(() => window.animcurveView.setCursor((1800 * 1001) / 30000));
    const readout = await page.textContent("#frame-readout");
    assert.ok(readout.startsWith("frame 1800 @ 29.97 fps · 00:01:00;02"), readout);
    await page.close();
  });
});

test("a move past a neighbour is refused, shown, and leaves the file unchanged", async () => {
  const { file } = demoCopy();
  const original = readFileSync(file);
  return withServer(file, [], async (server) => {
    const page = await open(server);
    const before = await showChannel(page, 1);
    const p = await page.evaluate(() => window.animcurveView.keyPoint(1, 1));
    // Key 2 is at t=1; go well past it, hold, and look at the page while refused.
    const past = await page.evaluate(() => window.animcurveView.toPage(1.3, 0.5));
    await page.mouse.move(p.x, p.y);
    await page.mouse.down();
    for (let s = 1; s <= 10; s++) await page.mouse.move(p.x + ((past.x - p.x) * s) / 10, p.y + ((past.y - p.y) * s) / 10);
    const shown = await page.textContent("#status");
    // The key follows the pointer up to its neighbour, then the move is refused.
    assert.match(shown, /^Refused: key 1 at t=[0-9.]+ would pass key 2 at t=1 \(moving to t=1\.[0-9]+\)/);
    assert.ok((await page.getAttribute("#status", "class")).includes("error"));
    await page.screenshot({ path: join(shots, "demo-refused-move.png") });
    await page.mouse.up();
    assert.match(await page.textContent("#status"), /The key is back where it was/);
    assert.deepEqual(await page.evaluate(() => window.animcurveView.keys(1)), before);
    assert.ok(!(await page.isVisible("#dirty")));
    await page.keyboard.press("Control+s");
    await page.waitForTimeout(100);
    assert.deepEqual(readFileSync(file), original);
    await page.close();
  });
});

test("a failed save says why and loses nothing; the next save works", async () => {
  const { dir, file } = demoCopy();
  return withServer(file, [], async (server) => {
    const page = await open(server);
    await page.evaluate(() => window.animcurveView.select([0]));
    await page.waitForTimeout(50);
    const p = await page.evaluate(() => window.animcurveView.keyPoint(0, 1));
    await drag(page, p, { x: p.x, y: p.y + 40 });
    const edited = await page.evaluate(() => window.animcurveView.keys(0));
    // Take the folder away: the temporary file of the atomic save cannot be made.
    const moved = dir + "-away";
    renameSync(dir, moved);
    await page.click("#save");
    await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("Save failed"));
    // The reason names the missing folder, and that nothing was written there.
    assert.match(await page.textContent("#status"), /cannot save \(there is no folder .*\); nothing was written/);
    assert.match(await page.textContent("#status"), /Your edits are kept/);
    assert.ok(await page.isVisible("#dirty"));
    assert.deepEqual(await page.evaluate(() => window.animcurveView.keys(0)), edited);
    // Bring it back: the same edits save.
    renameSync(moved, dir);
    await page.click("#save");
    await page.waitForFunction(() => document.getElementById("status").textContent.startsWith("Saved"));
    const line = cliEval(file, [edited[4]], [0]).trim().split(" ")[1];
    // At a key's time the curve is exactly the key's value.
    assert.equal(line, await page.evaluate((v) => window.animcurveView.format(v), edited[5]));
    await page.close();
  });
});

test("the mixer panel blends a second clip at the chosen weight, as the formula says", async () => {
  const dir = workdir(join(testdata, "walker.anim"), join(testdata, "walker.skel"));
  const anim = join(dir, "walker.anim");
  const skel = join(dir, "walker.skel");
  // A second motion of the same rig: every key value doubled.
  const run = join(dir, "run.anim");
  writeFileSync(run, readFileSync(anim, "utf8").replace(/^(\s+\S+ )(-?[0-9.]+)( \S+ \S+)$/gm, (_, a, v, b) => `${a}${2 * Number(v)}${b}`));
  return withServer(anim, ["--skel", skel, "--blend", run], async (server) => {
    const page = await open(server);
    assert.ok(await page.isVisible("#mixer-panel"));
    const times = [0, 0.37, 0.8];
    const a = cliEval(anim, times).trim().split("\n").map((l) => l.split(" ").slice(1).map(Number));
    const b = cliEval(run, times).trim().split("\n").map((l) => l.split(" ").slice(1).map(Number));
    assert.ok(a.some((row, k) => row.some((v, c) => v !== b[k][c])), "the second clip differs from the first");
    for (const w of [0.3, 1]) {
      await page.locator("#blend-weight").fill(String(w));
      for (const [k, t] of times.entries()) {
        const got = await page.evaluate((tt) => window.animcurveView.blendValues(tt), t);
        assert.equal(got[got.length - 1], t, "the second clip plays at the first's phase (one length)");
        for (let c = 0; c < a[k].length; c++) {
          const want = w === 1 ? b[k][c] : (1 - w) * a[k][c] + w * b[k][c];
          assert.ok(Math.abs(got[c] - want) <= 1e-12, `w=${w} t=${t} channel ${c}: ${got[c]} vs ${want}`);
        }
      }
    }
    // At weight 1 the rig stands as the second clip's pose (the CLI's joint positions).
    const pose = await page.evaluate(() => Array.from(window.animcurveView.state.viewer.blend_pose(0.37)));
    const lines = execFileSync(cli, ["pose", skel, run, "--time", "0.37"], { encoding: "utf8" }).trim().split("\n");
    lines.forEach((line, j) => {
      const xyz = line.split(" ").slice(1).map(Number);
      for (let c = 0; c < 3; c++) assert.ok(Math.abs(pose[3 * j + c] - xyz[c]) < 1e-9, `joint ${j}`);
    });
    assert.match(await page.textContent("#blend-readout"), /weight 1, run.anim at t/);
    assert.deepEqual(page.problems, []);
    await page.close();
  });
});

test("a .gltf whose buffers are separate files opens (an animation picked by name too), poses its nodes and blends another", async () => {
  const dir = workdir(join(testdata, "external_buffer.gltf"), join(testdata, "external_buffer.bin"));
  // Its buffer under a name that needs percent-encoding, and a second animation of the same
  // channels (stepped), so the mixer has something to blend.
  renameSync(join(dir, "external_buffer.bin"), join(dir, "the buffer.bin"));
  const gltf = JSON.parse(readFileSync(join(dir, "external_buffer.gltf"), "utf8"));
  gltf.buffers[0].uri = "the%20buffer.bin";
  gltf.animations.push({
    name: "stepped",
    samplers: [{ input: 0, output: 1, interpolation: "STEP" }],
    channels: [{ sampler: 0, target: { node: 0, path: "translation" } }],
  });
  const file = join(dir, "separate.gltf");
  writeFileSync(file, JSON.stringify(gltf));
  assert.equal(await sameNumbers(file), 3);
  const stepped = `${file}#stepped`;
  // The picked animation opens as the file (as every command reads `file#name`), and the
  // page's label says which.
  assert.equal(await sameNumbers(stepped), 3);
  await withServer(stepped, [], async (server) => {
    const page = await open(server);
    assert.equal(await page.textContent("#file-name"), stepped);
    await page.close();
  });
  return withServer(file, ["--skel", file, "--blend", stepped], async (server) => {
    const page = await open(server);
    assert.doesNotMatch(await page.getAttribute("#status", "class"), /error/, await page.textContent("#status"));
    assert.equal(await page.getAttribute("#rig", "data-points"), String(gltf.nodes.length));
    const times = [0.1, 0.25, 0.4];
    const rows = (f) => cliEval(f, times).trim().split("\n").map((l) => l.split(" ").slice(1).map(Number));
    const [a, b] = [rows(file), rows(stepped)];
    assert.ok(a.some((row, k) => row.some((v, c) => v !== b[k][c])), "the stepped animation differs from the first");
    await page.locator("#blend-weight").fill("0.25");
    for (const [k, t] of times.entries()) {
      const got = await page.evaluate((tt) => window.animcurveView.blendValues(tt), t);
      for (let c = 0; c < a[k].length; c++) {
        const want = 0.75 * a[k][c] + 0.25 * b[k][c];
        assert.ok(Math.abs(got[c] - want) <= 1e-12, `t=${t} channel ${c}: ${got[c]} vs ${want}`);
      }
    }
    assert.match(await page.textContent("#blend-readout"), /separate\.gltf#stepped at t/);
    assert.deepEqual(page.problems, []);
    await page.close();
  });
});

test("the rig follows the time cursor with the CLI's joint positions; playback runs", async () => {
  const dir = workdir(join(testdata, "walker.anim"), join(testdata, "walker.skel"));
  const anim = join(dir, "walker.anim");
  const skel = join(dir, "walker.skel");
  return withServer(anim, ["--skel", skel], async (server) => {
    const page = await open(server);
    const joints = execFileSync(cli, ["pose", skel, anim, "--time", "0"], { encoding: "utf8" }).trim().split("\n");
    assert.equal(await page.getAttribute("#rig", "data-points"), String(joints.length));
    for (const t of [0.37, 1.1]) {
      await page.fill("#time", String(t));
      await page.press("#time", "Enter");
      const pose = await page.evaluate((tt) => Array.from(window.animcurveView.state.viewer.pose(tt)), t);
      const lines = execFileSync(cli, ["pose", skel, anim, "--time", String(t)], { encoding: "utf8" }).trim().split("\n");
      lines.forEach((l, j) => {
        const xyz = l.split(" ").slice(-3).map(Number);
        assert.deepEqual(pose.slice(3 * j, 3 * j + 3), xyz, `joint ${j} at t=${t}`);
      });
    }
    // The list names the degrees of freedom the skeleton gives the channels.
    assert.match(await page.locator("#channel-list li").nth(0).textContent(), /root\.tx/);
    await page.fill("#time", "0");
    await page.press("#time", "Enter");
    await page.click("#play");
    await page.waitForTimeout(400);
    await page.click("#play");
    const t = await page.evaluate(() => window.animcurveView.state.cursor);
    assert.ok(t > 0.1 && t < 1.0, `played to ${t}`);
    await page.screenshot({ path: join(shots, "walker-rig.png") });
    // Light theme and a narrow window still show everything.
    await page.click("#theme");
    await page.setViewportSize({ width: 900, height: 1100 });
    await page.waitForTimeout(100);
    await page.screenshot({ path: join(shots, "walker-rig-narrow.png"), fullPage: true });
    assert.equal(await page.isVisible("#rig"), true);
    assert.deepEqual(page.problems, []);
  });
});

test("rotation tracks show as Euler curves in the chosen order and pose the BVH they drive", async () => {
  const dir = workdir(join(testdata, "tiny_turn.anim"), join(testdata, "tiny.bvh"));
  const anim = join(dir, "tiny_turn.anim");
  const bvh = join(dir, "tiny.bvh");
  return withServer(anim, ["--skel", bvh], async (server) => {
    const page = await open(server);
    assert.equal(await page.isVisible("#euler-order"), true);
    assert.equal(await page.inputValue("#euler-order"), "ZXY");
    const names = () => page.evaluate(() => window.animcurveView.state.channels.map((c) => c.name));
    assert.deepEqual((await names()).slice(3, 9), ["hips.rotation.Z", "hips.rotation.X", "hips.rotation.Y",
      "knee.rotation.Z", "knee.rotation.X", "knee.rotation.Y"]);
    // Halfway through the knee's quarter turn about z: 45 degrees, read through the page.
    const z = await page.evaluate(() => window.animcurveView.state.viewer.sample(6, 0.5, "value"));
    assert.ok(Math.abs(z - 45) < 1e-9, `${z}`);
    await page.selectOption("#euler-order", "XYZ");
    assert.equal((await names())[8], "knee.rotation.Z");
    // The stick figure is the CLI's pose of the same files.
    const pose = await page.evaluate(() => Array.from(window.animcurveView.state.viewer.pose(0.5)));
    const lines = execFileSync(cli, ["pose", bvh, anim, "--time", "0.5"], { encoding: "utf8" }).trim().split("\n");
    lines.forEach((l, j) => {
      const xyz = l.split(" ").slice(-3).map(Number);
      xyz.forEach((v, k) => assert.ok(Math.abs(pose[3 * j + k] - v) < 1e-12, `joint ${j}: ${pose.slice(3 * j, 3 * j + 3)} vs ${xyz}`));
    });
    await page.screenshot({ path: join(shots, "rotation-tracks.png") });
    assert.deepEqual(page.problems, []);
  });
});

function rawRequest(port, { method = "GET", path = "/", headers = {}, body = "" }) {
  return new Promise((resolve, reject) => {
    const req = http.request({ host: "127.0.0.1", port, method, path, headers }, (res) => {
      let data = "";
      res.on("data", (d) => (data += d));
      res.on("end", () => resolve({ status: res.statusCode, body: data }));
    });
    req.on("error", reject);
    req.end(body);
  });
}

test("the server answers only its own page, refuses bad saves, and stops on Ctrl-C", async () => {
  const { file } = demoCopy();
  const original = readFileSync(file);
  const server = await serve(file);
  const host = `127.0.0.1:${server.port}`;
  // Another name for this address (DNS rebinding) is refused.
  assert.equal((await rawRequest(server.port, { headers: { Host: `evil.example:${server.port}` } })).status, 403);
  // A save posted by another site is refused.
  const cross = await rawRequest(server.port, { method: "POST", path: "/api/save", headers: { Host: host, Origin: "http://evil.example" }, body: "animation {}" });
  assert.equal(cross.status, 403);
  // Text that does not parse is not written, and the reply says where it is wrong.
  const bad = await rawRequest(server.port, { method: "POST", path: "/api/save", headers: { Host: host }, body: "animation { range 0 1 numchannels x" });
  assert.equal(bad.status, 400);
  assert.match(JSON.parse(bad.body).error, /demo\.anim:1:\d+: expected the number of channels/);
  assert.deepEqual(readFileSync(file), original);
  assert.equal((await rawRequest(server.port, { path: "/nope", headers: { Host: host } })).status, 404);
  const wasm = await rawRequest(server.port, { path: "/pkg/animcurve_wasm_bg.wasm", headers: { Host: host } });
  assert.equal(wasm.status, 200);
  const { code } = await stop(server);
  assert.equal(code, 0);
  assert.match(server.output(), /animcurve view: stopped/);
});

test("a bad file is refused in the terminal before serving", () => {
  const dir = workdir(join(testdata, "bad_rule.anim"));
  let err = "";
  try {
    execFileSync(cli, ["view", join(dir, "bad_rule.anim"), "--port", "0"], { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });
  } catch (e) {
    err = e.stderr;
  }
  assert.match(err, /bad_rule\.anim:\d+:\d+: expected/);
});
