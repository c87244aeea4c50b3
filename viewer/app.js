// animcurve view: the graph editor and player.
//
// All numbers come from the WebAssembly build of the Rust core (`Viewer`): evaluation,
// adaptive curve polylines, edits, undo and the text saved. The page's modules only draw
// and turn mouse and keys into calls, one module for each part of the page: state.js
// (the shared state), view.js (the graph), panels.js (the channel list and side panels),
// play.js (the cursor and playback), edit.js (mouse, keyboard, saving), rig.js (the stick
// figure). This one opens the file and wires them; `window.animcurveView` is the page's
// scripting interface (used by the browser tests, handy in the console).

import init, {
  Viewer, format_number, tangent_rule_words, incoming_rule_words, extrapolation_words, anti_regression_words,
} from "/pkg/animcurve_wasm.js";
import { $, state, status, rateOf } from "./state.js";
import { graph, tx, vy, frameAll, resize, draw, handleOf } from "./view.js";
import { fillSelect, refreshChannels, visibleIndices, renderList, updatePanels, afterSelect } from "./panels.js";
import { updateBlend, timecode, setCursor, togglePlay, eventsBetween } from "./play.js";
import {
  onPointerDown, onPointerMove, onPointerUp, onDoubleClick, onWheel, onKey, addKeyAt, deleteKey, undo, redo, save,
  setExtrapolation, setTangentOptions, setRules, typeKey,
} from "./edit.js";
import { setupRig, drawRig } from "./rig.js";

// ---------- loading ----------
/** The bytes at `url`; a refusal from the server is thrown with its own words. */
async function fetchBytes(url) {
  const reply = await fetch(url);
  if (!reply.ok) {
    const said = await reply.json().catch(() => ({}));
    throw new Error(said.error || `${url}: the server answered ${reply.status}`);
  }
  return new Uint8Array(await reply.arrayBuffer());
}

/** A served file (`file`, `skel` or `blend`) as the core reads it: its bytes, then a
 * `.gltf`'s separate buffer files (their URIs as it names them, and their bytes). */
async function fetchSource(role, source) {
  const bytes = await fetchBytes(`/api/${role}`);
  const files = [];
  for (let i = 0; i < source.buffers.length; i++) files.push(await fetchBytes(`/api/${role}/buffer/${i}`));
  return [bytes, source.buffers, files];
}

async function start() {
  await init();
  const session = await (await fetch("/api/session")).json();
  state.session = session;
  const { sources } = session;
  state.viewer = new Viewer(session.file, sources.file.animation ?? undefined, ...(await fetchSource("file", sources.file)));
  if (session.blend) {
    state.viewer.attach_blend(session.blend, sources.blend.animation ?? undefined, ...(await fetchSource("blend", sources.blend)));
    $("mixer-panel").hidden = false;
    $("mixer-title").textContent = session.blend;
    $("blend-weight").value = String(state.viewer.blend_weight());
    $("blend-weight").addEventListener("input", () => {
      state.viewer.set_blend_weight(+$("blend-weight").value);
      updateBlend();
      drawRig();
    });
  }
  if (session.skel) {
    try {
      state.viewer.attach_skeleton(session.skel, ...(await fetchSource("skel", sources.skel)));
    } catch (e) {
      status(String(e.message || e), "error");
    }
  }
  document.title = `${session.file} · animcurve view`;
  $("file-name").textContent = session.path;
  const period = state.viewer.frame_period();
  if (period > 0) {
    const fps = 1 / period;
    const opt = document.createElement("option");
    opt.value = String(fps);
    opt.textContent = `${+fps.toFixed(3)} (file)`;
    $("fps").prepend(opt);
    $("fps").value = String(fps);
  }
  state.fps = rateOf($("fps").value);
  state.markers = JSON.parse(state.viewer.markers_json());
  // The words come from the core, so the menus cannot drift from what it accepts.
  fillSelect($("extrap-before"), extrapolation_words());
  fillSelect($("extrap-after"), extrapolation_words());
  fillSelect($("rule-in"), incoming_rule_words());
  fillSelect($("rule-out"), tangent_rule_words());
  fillSelect($("anti-regression"), anti_regression_words());
  if (state.viewer.rotation_count() > 0) {
    // Rotation tracks are drawn as three Euler angle curves each, in the order chosen here.
    const orders = ["XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "xyz", "xzy", "yxz", "yzx", "zxy", "zyx"];
    fillSelect($("euler-order"), orders);
    $("euler-order").value = state.viewer.euler_order();
    $("euler-label").hidden = false;
    $("euler-order").addEventListener("change", () => {
      state.viewer.set_euler_order($("euler-order").value);
      refreshChannels();
      renderList();
      draw();
    });
  }
  refreshChannels();
  const n = state.channels.length;
  const initial = n <= 8 ? [...Array(n).keys()] : [0, 1, 2].filter((i) => i < n);
  initial.forEach((i) => state.selected.add(i));
  state.active = initial.length ? initial[0] : -1;
  const [a] = state.viewer.range();
  state.cursor = a;
  setupRig();
  frameAll();
  bindUi();
  renderList();
  updatePanels();
  resize();
  status(`${n} channel${n === 1 ? "" : "s"} · ${state.viewer.editable() ? "editable" : "read-only"} · drag keys to edit, wheel to zoom`);
  window.animcurveView.ready = true;
}

// ---------- wiring ----------
function bindUi() {
  const c = graph();
  c.addEventListener("pointerdown", onPointerDown);
  c.addEventListener("pointermove", onPointerMove);
  c.addEventListener("pointerup", onPointerUp);
  c.addEventListener("dblclick", onDoubleClick);
  c.addEventListener("wheel", onWheel, { passive: false });
  c.addEventListener("contextmenu", (e) => e.preventDefault());
  window.addEventListener("keydown", onKey);
  window.addEventListener("resize", resize);
  new ResizeObserver(resize).observe(c.parentElement);
  window.addEventListener("beforeunload", (e) => {
    if (state.viewer && state.viewer.unsaved()) {
      e.preventDefault();
      e.returnValue = "";
    }
  });
  $("search").addEventListener("input", renderList);
  $("select-shown").addEventListener("click", () => {
    visibleIndices().forEach((i) => state.selected.add(i));
    if (state.active < 0 && state.selected.size) state.active = [...state.selected][0];
    afterSelect();
  });
  $("select-none").addEventListener("click", () => {
    state.selected.clear();
    state.key = null;
    state.active = -1;
    afterSelect();
  });
  $("undo").addEventListener("click", undo);
  $("redo").addEventListener("click", redo);
  $("save").addEventListener("click", save);
  $("frame-all").addEventListener("click", frameAll);
  $("fps").addEventListener("change", () => { state.fps = rateOf($("fps").value); setCursor(state.cursor); });
  $("theme").addEventListener("click", () => {
    const next = document.documentElement.dataset.theme === "dark" ? "light" : "dark";
    document.documentElement.dataset.theme = next;
    try { localStorage.setItem("animcurve-theme", next); } catch (_) { /* private mode */ }
    draw();
  });
  $("play").addEventListener("click", togglePlay);
  $("scrub").addEventListener("input", () => {
    const [a, b] = state.viewer.range();
    setCursor(a + (b - a) * +$("scrub").value, true);
  });
  $("time").addEventListener("change", () => {
    const t = Number($("time").value);
    if (Number.isFinite(t)) setCursor(t);
    else status(`cursor time: expected a number of seconds, found '${$("time").value}'`, "error");
  });
  $("extrap-before").addEventListener("change", () => setExtrapolation());
  $("extrap-after").addEventListener("change", () => setExtrapolation());
  $("anti-regression").addEventListener("change", setTangentOptions);
  $("loop-tangents").addEventListener("change", setTangentOptions);
  $("add-key").addEventListener("click", () => addKeyAt(state.active, state.cursor));
  $("delete-key").addEventListener("click", deleteKey);
  $("rule-in").addEventListener("change", setRules);
  $("rule-out").addEventListener("change", setRules);
  for (const id of ["key-time", "key-value"]) $(id).addEventListener("change", typeKey);
  setCursor(state.cursor);
}

// Theme: the saved choice, else the system's.
try {
  const saved = localStorage.getItem("animcurve-theme");
  const prefersLight = window.matchMedia && window.matchMedia("(prefers-color-scheme: light)").matches;
  document.documentElement.dataset.theme = saved || (prefersLight ? "light" : "dark");
} catch (_) { /* private mode */ }

window.animcurveView = {
  ready: false,
  state,
  /** The text `animcurve eval` prints for these channels and times. */
  evalText: (channels, times, query = "value") => state.viewer.eval_text(Uint32Array.from(channels), Float64Array.from(times), query),
  /** Page coordinates (CSS pixels) of key k of channel ch. */
  keyPoint: (ch, k) => {
    const keys = state.viewer.key_data(ch);
    const rect = graph().getBoundingClientRect();
    return { x: rect.left + tx(keys[4 * k]), y: rect.top + vy(keys[4 * k + 1]) };
  },
  /** Page coordinates of (t, v) in the graph. */
  toPage: (t, v) => {
    const rect = graph().getBoundingClientRect();
    return { x: rect.left + tx(t), y: rect.top + vy(v) };
  },
  keys: (ch) => Array.from(state.viewer.key_data(ch)),
  /** The file's markers, and those play passes from one time to another. */
  markers: () => state.markers,
  /** The mixer panel's blended values at t (then the second clip's time there). */
  blendValues: (t) => Array.from(state.viewer.blend_values(t)),
  eventsBetween: (from, to, loop) => eventsBetween(from, to, loop),
  /** SMPTE timecode of a frame at a rate, as the readout shows it. */
  timecode: (frame, fps) => timecode(frame, fps),
  /** Handle lengths [in, out, ...] in seconds, null for the Hermite's third. */
  weights: (ch) => Array.from(state.viewer.key_weights(ch), (w) => (Number.isFinite(w) ? w : null)),
  /** Page coordinates of key k's handle on side -1 (in) or +1 (out), as drawn. */
  handlePoint: (ch, k, side) => {
    const rect = graph().getBoundingClientRect();
    const h = handleOf(state.viewer.key_data(ch), state.viewer.key_weights(ch), k, side);
    return { x: rect.left + h.x, y: rect.top + h.y };
  },
  /** Shortest round-trip text, as the CLI prints numbers. */
  format: (x) => format_number(x),
  setCursor: (t) => setCursor(t),
  select: (indices) => {
    state.selected = new Set(indices);
    state.active = indices.length ? indices[0] : -1;
    renderList(); updatePanels(); frameAll();
  },
  save,
  lastRefusal: null,
};

start().catch((e) => {
  status(`Could not open the file: ${e.message || e}`, "error");
  window.animcurveView.error = String(e.message || e);
});
