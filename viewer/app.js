// animcurve view: the graph editor and player.
//
// All numbers come from the WebAssembly build of the Rust core (`Viewer`): evaluation,
// adaptive curve polylines, edits, undo and the text saved. This file only draws and
// turns mouse and keys into calls. `window.animcurveView` is the page's scripting
// interface (used by the browser tests, handy in the console).

import init, {
  Viewer, format_number, tangent_rule_words, incoming_rule_words, extrapolation_words, anti_regression_words,
} from "/pkg/animcurve_wasm.js";

const PALETTE = ["#5aa9ff", "#ff8a5b", "#5fd08a", "#d77cff", "#ffd25b", "#4fd6d6", "#ff6b9a",
  "#a3c85a", "#8f9bff", "#e0a46b", "#6be0a8", "#ff9de2"];
const MARGIN = { left: 64, top: 26, right: 12, bottom: 22 };
const KEY_RADIUS = 4.5;
const HIT_RADIUS = 8;
const HANDLE_PX = 46;

const $ = (id) => document.getElementById(id);
const state = {
  viewer: null,
  session: null,
  channels: [],
  selected: new Set(),
  active: -1,
  lastClicked: -1,
  key: null, // {ch, k}
  view: { t0: 0, t1: 1, v0: -1, v1: 1 },
  cursor: 0,
  playing: false,
  fps: 30,
  markers: [], // [{name, time}] from the file
  drag: null,
  refused: null, // {x, y, message}
  drawStats: { curves: 0, dashed: 0, points: 0, keys: 0 },
  rig: null,
};

// ---------- status line ----------
function status(text, kind = "") {
  const el = $("status");
  el.textContent = text;
  el.className = "status " + kind;
}

function color(i) {
  return PALETTE[i % PALETTE.length];
}

function fmt(x) {
  return format_number(x);
}

// ---------- loading ----------
async function start() {
  await init();
  const session = await (await fetch("/api/session")).json();
  state.session = session;
  const bytes = new Uint8Array(await (await fetch("/api/file")).arrayBuffer());
  state.viewer = new Viewer(session.file, bytes);
  if (session.blend) {
    const blendBytes = new Uint8Array(await (await fetch("/api/blend")).arrayBuffer());
    state.viewer.attach_blend(session.blend, blendBytes);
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
    const skelText = await (await fetch("/api/skel")).text();
    try {
      state.viewer.attach_skeleton(session.skel, skelText);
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
  status(`${n} channels · ${state.viewer.editable() ? "editable" : "read-only"} · drag keys to edit, wheel to zoom`);
  window.animcurveView.ready = true;
}

function fillSelect(sel, words) {
  sel.innerHTML = "";
  for (const w of words) {
    const o = document.createElement("option");
    o.value = w;
    o.textContent = w;
    sel.append(o);
  }
}

function refreshChannels() {
  state.channels = JSON.parse(state.viewer.channels_json());
}

// ---------- channel list ----------
function visibleIndices() {
  const q = $("search").value.trim().toLowerCase();
  const matches = (c) => c.name.toLowerCase().includes(q) || c.label.toLowerCase().includes(q);
  return state.channels.map((c, i) => i).filter((i) => !q || matches(state.channels[i]));
}

function renderList() {
  const ul = $("channel-list");
  ul.innerHTML = "";
  const shown = visibleIndices();
  for (const i of shown) {
    const c = state.channels[i];
    const li = document.createElement("li");
    li.dataset.index = i;
    li.setAttribute("role", "option");
    li.setAttribute("aria-selected", state.selected.has(i) ? "true" : "false");
    if (i === state.active) li.classList.add("active");
    const sw = document.createElement("span");
    sw.className = "swatch";
    sw.style.background = state.selected.has(i) ? color(i) : "transparent";
    sw.style.border = `1px solid ${color(i)}`;
    const name = document.createElement("span");
    name.className = "name";
    name.textContent = c.label === c.name ? c.name : `${c.name} · ${c.label}`;

    const meta = document.createElement("span");
    meta.className = "meta";
    const unit = c.kind === "keyframe" ? (c.keys === 1 ? "key" : "keys") : c.keys === 1 ? "sample" : "samples";
    // Kind and count, short enough to leave the name room; the tooltip spells it out.
    meta.textContent = c.kind === "expression" ? "formula" : `${c.kind} · ${c.keys}`;
    meta.title = `${c.kind}, ${c.keys} ${unit}`;
    li.title = `${c.label} (${c.kind}, extrapolation ${c.before} / ${c.after})`;
    li.append(sw, name, meta);
    li.addEventListener("click", (ev) => clickChannel(i, ev, shown));
    ul.append(li);
  }
  $("channel-count").textContent = `${state.selected.size} of ${state.channels.length} selected`;
}

function clickChannel(i, ev, shown) {
  if (ev.shiftKey && state.lastClicked >= 0) {
    const a = shown.indexOf(state.lastClicked);
    const b = shown.indexOf(i);
    if (a >= 0 && b >= 0) {
      for (let j = Math.min(a, b); j <= Math.max(a, b); j++) state.selected.add(shown[j]);
    }
  } else if (ev.ctrlKey || ev.metaKey) {
    if (state.selected.has(i)) state.selected.delete(i);
    else state.selected.add(i);
  } else {
    state.selected.clear();
    state.selected.add(i);
  }
  state.lastClicked = i;
  if (state.selected.has(i)) state.active = i;
  else if (!state.selected.has(state.active)) state.active = state.selected.size ? [...state.selected][0] : -1;
  if (state.key && !state.selected.has(state.key.ch)) state.key = null;
  afterSelect();
}

// ---------- view transforms ----------
const graph = () => $("graph");
function plotRect() {
  const c = graph();
  const w = c.clientWidth;
  const h = c.clientHeight;
  return { x: MARGIN.left, y: MARGIN.top, w: Math.max(10, w - MARGIN.left - MARGIN.right), h: Math.max(10, h - MARGIN.top - MARGIN.bottom) };
}
function tx(t) {
  const r = plotRect();
  return r.x + ((t - state.view.t0) / (state.view.t1 - state.view.t0)) * r.w;
}
function vy(v) {
  const r = plotRect();
  return r.y + ((state.view.v1 - v) / (state.view.v1 - state.view.v0)) * r.h;
}
function xt(x) {
  const r = plotRect();
  return state.view.t0 + ((x - r.x) / r.w) * (state.view.t1 - state.view.t0);
}
function yv(y) {
  const r = plotRect();
  return state.view.v1 - ((y - r.y) / r.h) * (state.view.v1 - state.view.v0);
}
function scales() {
  const r = plotRect();
  return { sx: r.w / (state.view.t1 - state.view.t0), sy: r.h / (state.view.v1 - state.view.v0) };
}

// The largest magnitude the view takes. Past it a span overflows (hi - lo is Infinity),
// grid steps vanish beside their values and the page once threw and drew nothing.
const MAX_VIEW = 1e150;

// `[lo, hi]` clamped to what can be drawn, widened when it is one value (relative to its
// size, so 1e20 gets a visible span), then padded by `padBefore`/`padAfter` of its width.
function viewRange(lo, hi, padBefore, padAfter) {
  lo = Math.max(-MAX_VIEW, Math.min(MAX_VIEW, lo));
  hi = Math.max(-MAX_VIEW, Math.min(MAX_VIEW, hi));
  const size = Math.max(Math.abs(lo), Math.abs(hi));
  if (!(hi - lo >= Math.max(1e-9, size * 1e-9))) {
    const half = Math.max(1, size * 1e-6);
    lo -= half;
    hi += half;
  }
  const w = hi - lo;
  return [lo - padBefore * w, hi + padAfter * w];
}

function frameAll() {
  const [a, b] = state.viewer.range();
  const [t0, t1] = viewRange(a, b, 0.25, 1.25);
  let lo = Infinity;
  let hi = -Infinity;
  const r = plotRect();
  const sx = r.w / (t1 - t0);
  for (const i of state.selected) {
    const pts = state.viewer.polyline(i, t0, t1, sx, 1, 0.5);
    for (let j = 1; j < pts.length; j += 2) {
      if (Number.isFinite(pts[j])) {
        lo = Math.min(lo, pts[j]);
        hi = Math.max(hi, pts[j]);
      }
    }
    const keys = state.viewer.key_data(i);
    for (let j = 1; j < keys.length; j += 4) {
      lo = Math.min(lo, keys[j]);
      hi = Math.max(hi, keys[j]);
    }
  }
  if (!Number.isFinite(lo)) {
    lo = -1;
    hi = 1;
  }
  const [v0, v1] = viewRange(lo, hi, 0.1, 0.1);
  state.view = { t0, t1, v0, v1 };
  draw();
}

function zoom(factorT, factorV, x, y) {
  const t = xt(x);
  const v = yv(y);
  const vw = state.view;
  const nt0 = t - (t - vw.t0) * factorT;
  const nt1 = t + (vw.t1 - t) * factorT;
  const nv0 = v - (v - vw.v0) * factorV;
  const nv1 = v + (vw.v1 - v) * factorV;
  if (nt1 - nt0 > 1e-9 && nt1 - nt0 < 1e9 && nv1 - nv0 > 1e-12 && nv1 - nv0 < 1e12) {
    state.view = { t0: nt0, t1: nt1, v0: nv0, v1: nv1 };
  }
  draw();
}

function pan(dxPx, dyPx) {
  const { sx, sy } = scales();
  state.view.t0 -= dxPx / sx;
  state.view.t1 -= dxPx / sx;
  state.view.v0 += dyPx / sy;
  state.view.v1 += dyPx / sy;
  draw();
}

// ---------- drawing ----------
function css(name) {
  return getComputedStyle(document.documentElement).getPropertyValue(name).trim();
}

function niceStep(rough) {
  const p = Math.pow(10, Math.floor(Math.log10(rough)));
  const m = rough / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

function label(x) {
  const s = Math.abs(x) < 1e-12 ? "0" : String(+x.toPrecision(6));
  return s;
}

function resize() {
  const c = graph();
  const dpr = window.devicePixelRatio || 1;
  c.width = Math.round(c.clientWidth * dpr);
  c.height = Math.round(c.clientHeight * dpr);
  const rc = $("rig");
  rc.width = Math.round(rc.clientWidth * dpr);
  rc.height = Math.round(rc.clientHeight * dpr);
  draw();
}

let drawQueued = false;
function draw() {
  if (drawQueued) return;
  drawQueued = true;
  requestAnimationFrame(() => {
    drawQueued = false;
    drawNow();
  });
}

function drawNow() {
  if (!state.viewer) return;
  const c = graph();
  const ctx = c.getContext("2d");
  const dpr = window.devicePixelRatio || 1;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  const W = c.clientWidth;
  const H = c.clientHeight;
  const r = plotRect();
  ctx.fillStyle = css("--bg");
  ctx.fillRect(0, 0, W, H);
  drawGrid(ctx, r, W, H);
  const stats = { curves: 0, dashed: 0, points: 0, keys: 0 };
  ctx.save();
  ctx.beginPath();
  ctx.rect(r.x, r.y, r.w, r.h);
  ctx.clip();
  const order = [...state.selected].sort((a, b) => (a === state.active) - (b === state.active));
  for (const i of order) drawCurve(ctx, i, stats);
  drawCursor(ctx, r);
  if (state.refused) {
    ctx.strokeStyle = css("--danger");
    ctx.lineWidth = 2;
    ctx.beginPath();
    ctx.arc(state.refused.x, state.refused.y, KEY_RADIUS + 3, 0, 2 * Math.PI);
    ctx.moveTo(state.refused.x - 6, state.refused.y - 6);
    ctx.lineTo(state.refused.x + 6, state.refused.y + 6);
    ctx.stroke();
  }
  ctx.restore();
  state.drawStats = stats;
  c.dataset.curves = String(stats.curves);
  c.dataset.keys = String(stats.keys);
  drawRig();
}

function drawGrid(ctx, r, W, H) {
  const { sx, sy } = scales();
  ctx.font = "11px system-ui, sans-serif";
  ctx.lineWidth = 1;
  // Value grid.
  const vStep = niceStep(60 / sy);
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  // Each loop is capped: far from zero, v + step can equal v.
  let lines = 0;
  for (let v = Math.ceil(state.view.v0 / vStep) * vStep; v <= state.view.v1 && lines++ < 200; v += vStep) {
    const y = Math.round(vy(v)) + 0.5;
    ctx.strokeStyle = Math.abs(v) < vStep * 1e-6 ? css("--grid-strong") : css("--grid");
    ctx.beginPath();
    ctx.moveTo(r.x, y);
    ctx.lineTo(r.x + r.w, y);
    ctx.stroke();
    ctx.fillStyle = css("--muted");
    ctx.fillText(label(v), r.x - 6, y);
  }
  // Time grid (seconds).
  const tStep = niceStep(90 / sx);
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  lines = 0;
  for (let t = Math.ceil(state.view.t0 / tStep) * tStep; t <= state.view.t1 && lines++ < 200; t += tStep) {
    const x = Math.round(tx(t)) + 0.5;
    ctx.strokeStyle = css("--grid");
    ctx.beginPath();
    ctx.moveTo(x, r.y);
    ctx.lineTo(x, r.y + r.h);
    ctx.stroke();
    ctx.fillStyle = css("--muted");
    ctx.fillText(`${label(t)}s`, x, r.y + r.h + 4);
  }
  // Ruler with frame ticks at the chosen frame rate.
  ctx.fillStyle = css("--panel");
  ctx.fillRect(r.x, 0, r.w, r.y - 2);
  const perFrame = sx / state.fps;
  // Frame ticks every 1, 2, 5, 10, 20, 50... frames, whichever is at least 4 px apart; a
  // label on every fifth tick when it fits.
  let every = 1;
  for (const m of [1, 2, 5]) {
    if (perFrame * m >= 4) { every = m; break; }
    every = 0;
  }
  for (let scale = 10; every === 0; scale *= 10) {
    for (const m of [1, 2, 5]) {
      if (perFrame * m * scale >= 4) { every = m * scale; break; }
    }
    if (scale > 1e9) every = 1e9;
  }
  const f0 = Math.ceil((state.view.t0 * state.fps) / every) * every;
  const f1 = Math.floor(state.view.t1 * state.fps);
  ctx.strokeStyle = css("--muted");
  ctx.fillStyle = css("--muted");
  ctx.textBaseline = "top";
  ctx.beginPath();
  lines = 0;
  for (let f = f0; f <= f1 && lines++ < 2000; f += every) {
    const x = Math.round(tx(f / state.fps)) + 0.5;
    const major = f % (every * 5) === 0;
    ctx.moveTo(x, r.y - 2);
    ctx.lineTo(x, r.y - (major ? 10 : 5));
    if (major && perFrame * every * 5 >= 28) ctx.fillText(String(f), x, 2);
  }
  ctx.stroke();
  // Markers (events) on the ruler: a tick and the name.
  let shown = 0;
  ctx.textAlign = "left";
  for (const m of state.markers) {
    if (m.time < state.view.t0 || m.time > state.view.t1) continue;
    const x = Math.round(tx(m.time)) + 0.5;
    ctx.fillStyle = css("--accent");
    ctx.beginPath();
    ctx.moveTo(x - 4, r.y - 12);
    ctx.lineTo(x + 4, r.y - 12);
    ctx.lineTo(x, r.y - 4);
    ctx.closePath();
    ctx.fill();
    ctx.fillText(m.name, x + 5, r.y - 22);
    shown++;
  }
  ctx.textAlign = "center";
  graph().dataset.markers = String(shown);
  // Clip range shading.
  const [a, b] = state.viewer.range();
  ctx.fillStyle = css("--accent");
  ctx.globalAlpha = 0.12;
  ctx.fillRect(tx(a), r.y - 3, Math.max(1, tx(b) - tx(a)), 3);
  ctx.globalAlpha = 1;
}

function strokePolyline(ctx, pts) {
  ctx.beginPath();
  let started = false;
  for (let j = 0; j < pts.length; j += 2) {
    const x = tx(pts[j]);
    const y = vy(pts[j + 1]);
    if (!Number.isFinite(y)) {
      started = false;
      continue;
    }
    if (!started) {
      ctx.moveTo(x, y);
      started = true;
    } else ctx.lineTo(x, y);
  }
  ctx.stroke();
}

function drawCurve(ctx, i, stats) {
  const ch = state.channels[i];
  const { sx, sy } = scales();
  const { t0, t1 } = state.view;
  const active = i === state.active;
  ctx.strokeStyle = color(i);
  ctx.lineWidth = active ? 2 : 1.4;
  const range = ch.range;
  const pieces = [];
  if (range) {
    const [ka, kb] = range;
    if (t0 < ka) pieces.push([t0, Math.min(ka, t1), true]);
    if (t1 > ka && t0 < kb) pieces.push([Math.max(t0, ka), Math.min(t1, kb), false]);
    if (t1 > kb) pieces.push([Math.max(kb, t0), t1, true]);
  } else {
    pieces.push([t0, t1, false]);
  }
  for (const [a, b, dashed] of pieces) {
    if (!(b > a)) continue;
    const pts = state.viewer.polyline(i, a, b, sx, sy, 0.25);
    ctx.setLineDash(dashed ? [6, 5] : []);
    ctx.globalAlpha = dashed ? 0.75 : 1;
    strokePolyline(ctx, pts);
    stats.points += pts.length / 2;
    if (dashed) stats.dashed++;
  }
  ctx.setLineDash([]);
  ctx.globalAlpha = 1;
  stats.curves++;
  if (ch.kind !== "keyframe") return;
  const keys = state.viewer.key_data(i);
  const weights = state.viewer.key_weights(i);
  const showHandles = active || (state.key && state.key.ch === i);
  for (let k = 0; k < keys.length / 4; k++) {
    const t = keys[4 * k];
    const v = keys[4 * k + 1];
    const x = tx(t);
    const y = vy(v);
    const isSel = state.key && state.key.ch === i && state.key.k === k;
    if (showHandles && (isSel || keys.length / 4 <= 60)) {
      for (const side of [-1, 1]) {
        const h = handleOf(keys, weights, k, side);
        ctx.strokeStyle = isSel ? css("--cursor") : css("--muted");
        ctx.lineWidth = 1;
        ctx.beginPath();
        ctx.moveTo(x, y);
        ctx.lineTo(h.x, h.y);
        ctx.stroke();
        ctx.fillStyle = ctx.strokeStyle;
        ctx.fillRect(h.x - 2.5, h.y - 2.5, 5, 5);
      }
    }
    ctx.beginPath();
    ctx.arc(x, y, isSel ? KEY_RADIUS + 1.5 : KEY_RADIUS, 0, 2 * Math.PI);
    ctx.fillStyle = isSel ? css("--cursor") : css("--key");
    ctx.fill();
    ctx.strokeStyle = color(i);
    ctx.lineWidth = 1.5;
    ctx.stroke();
    stats.keys++;
  }
}

// Where key k's handle on `side` (-1 in, +1 out) is drawn: a weighted side at its Bezier
// control point (the length is the handle's), any other HANDLE_PX pixels along the slope.
function handleOf(keys, weights, k, side) {
  const t = keys[4 * k];
  const v = keys[4 * k + 1];
  const slope = keys[4 * k + (side < 0 ? 2 : 3)];
  const w = weights[2 * k + (side < 0 ? 0 : 1)];
  if (Number.isFinite(w)) return { x: tx(t + side * w), y: vy(v + side * slope * w), weighted: true };
  return { ...handlePoint(tx(t), vy(v), slope, side), weighted: false };
}

function handlePoint(x, y, slope, side) {
  const { sx, sy } = scales();
  const dx = sx;
  const dy = -slope * sy;
  const len = Math.hypot(dx, dy) || 1;
  return { x: x + (side * dx * HANDLE_PX) / len, y: y + (side * dy * HANDLE_PX) / len };
}

function drawCursor(ctx, r) {
  const x = Math.round(tx(state.cursor)) + 0.5;
  ctx.strokeStyle = css("--cursor");
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(x, 0);
  ctx.lineTo(x, r.y + r.h);
  ctx.stroke();
  for (const i of state.selected) {
    const v = state.viewer.sample(i, state.cursor, "value");
    if (!Number.isFinite(v)) continue;
    ctx.beginPath();
    ctx.arc(x, vy(v), 3, 0, 2 * Math.PI);
    ctx.fillStyle = color(i);
    ctx.fill();
  }
}

// ---------- readout and panels ----------
/** The mixer panel's line: the weight and the second clip's time at the cursor. */
function updateBlend() {
  if (!state.viewer || !state.viewer.blend_name()) return;
  const v = state.viewer.blend_values(state.cursor);
  $("blend-readout").textContent = `weight ${fmt(state.viewer.blend_weight())}, ${state.viewer.blend_name()} at t ${fmt(v[v.length - 1])}`;
}

/** A rate from the menu: "30", or an exact ratio "30000/1001" (NTSC). */
function rateOf(text) {
  const [num, den] = String(text).split("/").map(Number);
  return den ? num / den : num;
}

/**
 * SMPTE timecode HH:MM:SS:FF of a (fractional) frame at `fps`: frames counted at the
 * nominal rate (30 for 29.97); 29.97 and 59.94 are drop-frame (";" before the frames:
 * frame numbers 0 and 1, or 0 to 3, skipped each minute except every tenth), as
 * broadcast clocks show them. Negative frames are signed.
 */
function timecode(frame, fps) {
  if (!Number.isFinite(frame)) return "--:--:--:--";
  const nominal = Math.round(fps);
  const dropFrame = Math.abs(fps - nominal) > 1e-6 && (nominal === 30 || nominal === 60);
  const sign = frame < 0 ? "-" : "";
  let f = Math.floor(Math.abs(frame) + 1e-9);
  if (dropFrame) {
    const drop = nominal / 15; // 2 at 30, 4 at 60
    const perTen = nominal * 600 - drop * 9;
    const perMinute = nominal * 60 - drop;
    const tens = Math.floor(f / perTen);
    const rest = f % perTen;
    f += drop * 9 * tens + (rest > drop ? drop * Math.floor((rest - drop) / perMinute) : 0);
  }
  const two = (n) => String(n).padStart(2, "0");
  const ff = f % nominal;
  const s = Math.floor(f / nominal);
  return `${sign}${two(Math.floor(s / 3600))}:${two(Math.floor(s / 60) % 60)}:${two(s % 60)}${dropFrame ? ";" : ":"}${two(ff)}`;
}
function setCursor(t, fromScrub = false) {
  if (!Number.isFinite(t)) return;
  state.cursor = t;
  const [a, b] = state.viewer.range();
  if (!fromScrub) $("scrub").value = String(b > a ? (t - a) / (b - a) : 0);
  if (document.activeElement !== $("time")) $("time").value = fmt(t);
  const frame = t * state.fps;
  $("frame-readout").textContent = `frame ${+frame.toFixed(2)} @ ${+state.fps.toFixed(3)} fps · ${timecode(frame, state.fps)}`;
  updateBlend();
  updateReadout();
  draw();
}

function updateReadout() {
  const body = $("readout");
  body.innerHTML = "";
  for (const i of [...state.selected].sort((a, b) => a - b)) {
    const tr = document.createElement("tr");
    tr.dataset.index = i;
    const v = state.viewer.sample(i, state.cursor, "value");
    const d = state.viewer.sample(i, state.cursor, "derivative");
    tr.innerHTML = `<td><span class="swatch" style="display:inline-block;background:${color(i)}"></span></td>`;
    const name = document.createElement("td");
    name.textContent = state.channels[i].label;
    const val = document.createElement("td");
    val.className = "num value";
    val.textContent = fmt(v);
    const der = document.createElement("td");
    der.className = "num slope";
    der.textContent = fmt(d);
    tr.append(name, val, der);
    body.append(tr);
  }
}

function updatePanels() {
  const v = state.viewer;
  const editable = v.editable();
  const [u, r] = v.history();
  $("undo").disabled = u === 0;
  $("redo").disabled = r === 0;
  $("save").disabled = !editable || !v.unsaved();
  $("save").title = editable ? "Save (Ctrl+S)" : "This format is shown read-only";
  $("dirty").hidden = !v.unsaved();
  const ch = state.channels[state.active];
  $("channel-title").textContent = ch ? `${ch.label} (${ch.kind})` : "none";
  const chEditable = ch && ch.editable;
  for (const id of ["extrap-before", "extrap-after", "add-key"]) $(id).disabled = !chEditable;
  if (ch) {
    $("extrap-before").value = ch.before;
    $("extrap-after").value = ch.after;
  }
  const options = ch ? v.tangent_options(state.active) : "";
  for (const id of ["anti-regression", "loop-tangents"]) $(id).disabled = !chEditable || !options;
  if (options) {
    const [mode, looped] = options.split(" ");
    $("anti-regression").value = mode;
    $("loop-tangents").checked = looped === "true";
  }
  const key = state.key;
  const keyIds = ["key-time", "key-value", "rule-in", "rule-out", "delete-key"];
  if (key && state.channels[key.ch] && state.channels[key.ch].kind === "keyframe") {
    const data = v.key_data(key.ch);
    if (key.k >= data.length / 4) {
      state.key = null;
      return updatePanels();
    }
    const rules = v.key_rules(key.ch).split(",")[key.k].split(" ");
    $("key-title").textContent = `#${key.k} of channel ${state.channels[key.ch].label}`;
    if (document.activeElement !== $("key-time")) $("key-time").value = fmt(data[4 * key.k]);
    if (document.activeElement !== $("key-value")) $("key-value").value = fmt(data[4 * key.k + 1]);
    $("rule-in").value = rules[0];
    $("rule-out").value = rules[1];
    const weights = v.key_weights(key.ch);
    const length = (w) => (Number.isFinite(w) ? `, handle ${fmt(w)} s` : "");
    $("tangent-in").textContent = `slope in ${fmt(data[4 * key.k + 2])}${length(weights[2 * key.k])}`;
    $("tangent-out").textContent = `slope out ${fmt(data[4 * key.k + 3])}${length(weights[2 * key.k + 1])}`;
    for (const id of keyIds) $(id).disabled = !state.channels[key.ch].editable;
  } else {
    $("key-title").textContent = "none selected";
    for (const id of keyIds) $(id).disabled = true;
    $("key-time").value = "";
    $("key-value").value = "";
    $("tangent-in").textContent = "";
    $("tangent-out").textContent = "";
  }
  updateReadout();
}

/** Show a new selection of channels or key: the list, panels and curves. */
function afterSelect() {
  renderList();
  updatePanels();
  draw();
}

/** Show what an edit (or a step of a drag) changed: channel facts, panels, curves. */
function afterEdit() {
  refreshChannels();
  updatePanels();
  draw();
}

// Run one edit through the core; a refusal is shown, never thrown further.
function edit(what, fn) {
  try {
    fn();
    refreshChannels();
    status(what, "ok");
  } catch (e) {
    status(`Refused: ${e.message || e}`, "error");
  }
  // The key counts in the list may have changed too.
  afterSelect();
}

// ---------- mouse ----------
function hitKey(x, y) {
  let best = null;
  let bestD = HIT_RADIUS;
  for (const i of state.selected) {
    if (state.channels[i].kind !== "keyframe") continue;
    const keys = state.viewer.key_data(i);
    for (let k = 0; k < keys.length / 4; k++) {
      const d = Math.hypot(tx(keys[4 * k]) - x, vy(keys[4 * k + 1]) - y);
      if (d <= bestD || (d === bestD && i === state.active)) {
        best = { ch: i, k };
        bestD = d;
      }
    }
  }
  return best;
}

function hitHandle(x, y) {
  const key = state.key;
  if (!key || !state.channels[key.ch] || !state.channels[key.ch].editable) return null;
  const keys = state.viewer.key_data(key.ch);
  const weights = state.viewer.key_weights(key.ch);
  const kx = tx(keys[4 * key.k]);
  const ky = vy(keys[4 * key.k + 1]);
  for (const side of [-1, 1]) {
    const h = handleOf(keys, weights, key.k, side);
    if (Math.hypot(h.x - x, h.y - y) <= HIT_RADIUS) return { side, kx, ky, weighted: h.weighted };
  }
  return null;
}

function hitCurve(x, y) {
  const t = xt(x);
  let best = -1;
  let bestD = 6;
  for (const i of state.selected) {
    const d = Math.abs(vy(state.viewer.sample(i, t, "value")) - y);
    if (d < bestD) {
      best = i;
      bestD = d;
    }
  }
  return best;
}

function localXY(ev) {
  const rect = graph().getBoundingClientRect();
  return { x: ev.clientX - rect.left, y: ev.clientY - rect.top };
}

function onPointerDown(ev) {
  graph().focus();
  const { x, y } = localXY(ev);
  graph().setPointerCapture(ev.pointerId);
  if (y < MARGIN.top) {
    state.drag = { mode: "scrub" };
    setCursor(xt(x));
    return;
  }
  const handle = ev.button === 0 ? hitHandle(x, y) : null;
  if (handle) {
    state.drag = { mode: "handle", ...handle, ch: state.key.ch, k: state.key.k, moved: false };
    state.viewer.begin_drag(state.key.ch);
    return;
  }
  const key = ev.button === 0 ? hitKey(x, y) : null;
  if (key) {
    state.key = key;
    state.active = key.ch;
    const keys = state.viewer.key_data(key.ch);
    state.drag = { mode: "key", ...key, x0: x, y0: y, t0: keys[4 * key.k], v0: keys[4 * key.k + 1], moved: false, refused: null };
    if (state.channels[key.ch].editable) {
      try {
        state.viewer.begin_drag(key.ch);
      } catch (e) {
        state.drag = null;
        status(String(e.message || e), "error");
      }
    }
    afterSelect();
    return;
  }
  state.drag = { mode: "pan", x, y, x0: x, y0: y, moved: false };
}

function onPointerMove(ev) {
  const d = state.drag;
  if (!d) return;
  const { x, y } = localXY(ev);
  if (d.mode === "scrub") {
    setCursor(xt(x));
  } else if (d.mode === "pan") {
    if (Math.abs(x - d.x0) + Math.abs(y - d.y0) > 2) d.moved = true;
    pan(x - d.x, y - d.y);
    d.x = x;
    d.y = y;
  } else if (d.mode === "key") {
    if (!state.channels[d.ch].editable) return;
    d.moved = true;
    let t = d.t0 + (x - d.x0) / scales().sx;
    let v = d.v0 - (y - d.y0) / scales().sy;
    if (ev.shiftKey) {
      // Shift constrains to the axis moved most.
      if (Math.abs(x - d.x0) > Math.abs(y - d.y0)) v = d.v0;
      else t = d.t0;
    }
    if (ev.altKey === false && ev.ctrlKey) t = Math.round(t * state.fps) / state.fps;
    try {
      state.viewer.drag_key(d.ch, d.k, t, v);
      d.refused = null;
      state.refused = null;
      status(`key ${d.k}: t ${fmt(t)}, value ${fmt(v)}`);
    } catch (e) {
      d.refused = String(e.message || e);
      state.refused = { x, y };
      status(`Refused: ${d.refused}`, "error");
    }
    afterEdit();
  } else if (d.mode === "handle") {
    d.moved = true;
    const { sx, sy } = scales();
    const dx = (x - d.kx) / sx;
    const dy = -(y - d.ky) / sy;
    if (Math.abs(dx) < 1e-12 || Math.sign(dx) !== d.side) return;
    d.slope = dy / dx;
    // A weighted handle (or any with Alt) follows the pointer in length as well as angle.
    d.weight = d.weighted || ev.altKey ? Math.abs(dx) : null;
    try {
      if (d.weight === null) state.viewer.drag_tangent(d.ch, d.k, d.side < 0, d.slope);
      else state.viewer.drag_handle(d.ch, d.k, d.side < 0, d.slope, d.weight);
      const length = d.weight === null ? "" : `, length ${fmt(d.weight)} s`;
      status(`slope ${d.side < 0 ? "in" : "out"} ${fmt(d.slope)}${length}`);
    } catch (e) {
      status(`Refused: ${e.message || e}`, "error");
    }
    afterEdit();
  }
}


function onPointerUp(ev) {
  const d = state.drag;
  state.drag = null;
  if (!d) return;
  const { x, y } = localXY(ev);
  if (d.mode === "key") {
    if (!state.channels[d.ch].editable) return;
    if (d.refused) {
      // A refused move is refused whole: the key goes back where it was.
      state.viewer.end_drag(false);
      status(`Refused: ${d.refused}. The key is back where it was.`, "error");
      window.animcurveView.lastRefusal = d.refused;
    } else {
      state.viewer.end_drag(d.moved);
      if (d.moved) status(`Moved key ${d.k} of ${state.channels[d.ch].name}`, "ok");
    }
    state.refused = null;
    afterEdit();
  } else if (d.mode === "handle") {
    state.viewer.end_drag(d.moved);
    const length = d.weight == null ? "" : `, handle ${fmt(d.weight)} s long`;
    if (d.moved) status(`Slope ${d.side < 0 ? "in" : "out"} of key ${d.k} fixed at ${fmt(d.slope)}${length}`, "ok");
    afterEdit();
  } else if (d.mode === "pan" && !d.moved) {
    // A click: pick the curve under the pointer (or clear the key selection).
    const hit = hitCurve(x, y);
    state.key = null;
    if (hit >= 0) state.active = hit;
    setCursor(xt(x));
    renderList();
    updatePanels();
  }
}

function onDoubleClick(ev) {
  const { x, y } = localXY(ev);
  if (y < MARGIN.top || hitKey(x, y)) return;
  const hit = hitCurve(x, y);
  const ch = hit >= 0 ? hit : state.active;
  addKeyAt(ch, xt(x));
}

function addKeyAt(ch, t) {
  if (ch < 0 || !state.channels[ch] || !state.channels[ch].editable) {
    status("Select an editable keyframe channel first", "error");
    return;
  }
  edit(`Added a key at t ${fmt(t)}`, () => {
    const k = state.viewer.add_key(ch, t);
    state.key = { ch, k };
    state.active = ch;
  });
}

function onWheel(ev) {
  ev.preventDefault();
  const { x, y } = localXY(ev);
  const f = Math.exp(ev.deltaY * 0.0015);
  zoom(ev.altKey ? 1 : f, ev.shiftKey ? 1 : f, x, y);
}

// ---------- keyboard ----------
function onKey(ev) {
  const typing = ev.target instanceof HTMLInputElement || ev.target instanceof HTMLSelectElement;
  const mod = ev.ctrlKey || ev.metaKey;
  if (mod && ev.key.toLowerCase() === "s") {
    ev.preventDefault();
    save();
    return;
  }
  if (typing) return;
  if (mod && ev.key.toLowerCase() === "z") {
    ev.preventDefault();
    ev.shiftKey ? redo() : undo();
    return;
  }
  if (mod && ev.key.toLowerCase() === "y") {
    ev.preventDefault();
    redo();
    return;
  }
  const r = plotRect();
  const step = 1 / state.fps;
  switch (ev.key) {
    case "ArrowLeft": pan(r.w * 0.1, 0); break;
    case "ArrowRight": pan(-r.w * 0.1, 0); break;
    case "ArrowUp": pan(0, r.h * 0.1); break;
    case "ArrowDown": pan(0, -r.h * 0.1); break;
    case "+": case "=": zoom(0.8, 0.8, r.x + r.w / 2, r.y + r.h / 2); break;
    case "-": case "_": zoom(1.25, 1.25, r.x + r.w / 2, r.y + r.h / 2); break;
    case "f": case "F": frameAll(); break;
    case "Home": setCursor(state.viewer.range()[0]); break;
    case "End": setCursor(state.viewer.range()[1]); break;
    case ",": setCursor(state.cursor - step); break;
    case ".": setCursor(state.cursor + step); break;
    case " ": togglePlay(); break;
    case "k": case "K": addKeyAt(state.active, state.cursor); break;
    case "Delete": case "Backspace": deleteKey(); break;
    default: return;
  }
  ev.preventDefault();
}

function undo() {
  edit("Undone", () => {
    if (state.viewer.undo() < 0) throw new Error("nothing to undo");
  });
}
function redo() {
  edit("Redone", () => {
    if (state.viewer.redo() < 0) throw new Error("nothing to redo");
  });
}
function deleteKey() {
  const key = state.key;
  if (!key) return;
  edit(`Deleted key ${key.k}`, () => {
    state.viewer.delete_key(key.ch, key.k);
    state.key = null;
  });
}

// ---------- save ----------
async function save() {
  const v = state.viewer;
  if (!v.editable()) {
    status("This format is shown read-only; nothing to save", "error");
    return false;
  }
  if (!v.unsaved()) {
    status("No unsaved edits: the file is left as it is");
    return true;
  }
  let text;
  try {
    text = v.save_text();
  } catch (e) {
    status(`Save failed: ${e.message || e}`, "error");
    return false;
  }
  status("Saving…");
  try {
    const res = await fetch("/api/save", { method: "POST", headers: { "Content-Type": "text/plain; charset=utf-8" }, body: text });
    const reply = await res.json();
    if (!res.ok || !reply.ok) throw new Error(reply.error || `HTTP ${res.status}`);
    v.mark_saved();
    status(`Saved ${state.session.path} (${reply.bytes} bytes)`, "ok");
    updatePanels();
    return true;
  } catch (e) {
    status(`Save failed: ${e.message || e}. Your edits are kept; fix the problem and save again.`, "error");
    updatePanels();
    return false;
  }
}

// ---------- playback ----------
let lastFrame = 0;
function togglePlay() {
  state.playing = !state.playing;
  $("play").textContent = state.playing ? "❚❚ Pause" : "▶ Play";
  if (state.playing) {
    lastFrame = performance.now();
    requestAnimationFrame(tick);
  }
}

/** The markers play passes from `from` to `to` (the core's events; `loop`: the range repeating). */
function eventsBetween(from, to, loop) {
  return JSON.parse(state.viewer.events_between(from, to, loop));
}

function tick(now) {
  if (!state.playing) return;
  const dt = (now - lastFrame) / 1000;
  lastFrame = now;
  const [a, b] = state.viewer.range();
  let t = state.cursor + dt * +$("speed").value;
  const passed = eventsBetween(state.cursor, t, $("loop").checked);
  if (passed.length) status(`event ${passed.map((e) => e.name).join(", ")}`);
  if (b > a) {
    if ($("loop").checked) {
      t = a + ((((t - a) % (b - a)) + (b - a)) % (b - a));
    } else if (t > b || t < a) {
      t = Math.min(b, Math.max(a, t));
      togglePlay();
    }
  }
  setCursor(t);
  if (state.playing) requestAnimationFrame(tick);
}

// ---------- rig (3-D stick figure) ----------
function setupRig() {
  const v = state.viewer;
  if (!v.has_rig()) {
    $("rig-title").textContent = "none";
    $("rig-help").textContent = "No skeleton: open a BVH file, or start with --skel FILE.skel";
    $("rig").hidden = true;
    state.rig = null;
    return;
  }
  const parents = v.rig_parents();
  const names = JSON.parse(v.rig_names_json());
  // Size the view by the figure itself (its largest extent over the clip), and follow its
  // centre: a walk that travels far stays large and in view.
  const [a, b] = v.range();
  let radius = 1e-6;
  let floor = Infinity;
  for (let s = 0; s <= 24; s++) {
    const { lo, hi } = bounds(v.pose(a + ((b - a) * s) / 24));
    radius = Math.max(radius, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
    floor = Math.min(floor, lo[1]);
  }
  state.rig = { parents, names, radius, floor, yaw: 0.6, pitch: 0.35, zoom: 1 };
  $("rig-title").textContent = `${names.length} points`;
  const rc = $("rig");
  let drag = null;
  rc.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY };
    rc.setPointerCapture(e.pointerId);
  });
  rc.addEventListener("pointermove", (e) => {
    if (!drag) return;
    state.rig.yaw += (e.clientX - drag.x) * 0.01;
    state.rig.pitch = Math.max(-1.4, Math.min(1.4, state.rig.pitch + (e.clientY - drag.y) * 0.01));
    drag = { x: e.clientX, y: e.clientY };
    draw();
  });
  rc.addEventListener("pointerup", () => (drag = null));
  rc.addEventListener("wheel", (e) => {
    e.preventDefault();
    state.rig.zoom = Math.max(0.2, Math.min(8, state.rig.zoom * Math.exp(-e.deltaY * 0.0015)));
    draw();
  });
}

/** The smallest box around points given as [x, y, z, x, y, z, ...]. */
function bounds(points) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (let j = 0; j < points.length; j += 3) {
    for (let c = 0; c < 3; c++) {
      lo[c] = Math.min(lo[c], points[j + c]);
      hi[c] = Math.max(hi[c], points[j + c]);
    }
  }
  return { lo, hi };
}

function drawRig() {
  const rc = $("rig");
  const ctx = rc.getContext("2d");
  const dpr = window.devicePixelRatio || 1;
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  const W = rc.clientWidth;
  const H = rc.clientHeight;
  ctx.clearRect(0, 0, W, H);
  const rig = state.rig;
  if (!rig) return;
  let p;
  try {
    p = state.viewer.blend_name() ? state.viewer.blend_pose(state.cursor) : state.viewer.pose(state.cursor);
  } catch (e) {
    ctx.fillStyle = css("--danger");
    ctx.fillText(String(e.message || e), 8, 16);
    return;
  }
  // Follow the figure: the camera looks at the middle of this pose.
  const { lo, hi } = bounds(p);
  const center = [0, 1, 2].map((c) => (lo[c] + hi[c]) / 2);
  const cy = Math.cos(rig.yaw), syw = Math.sin(rig.yaw);
  const cp = Math.cos(rig.pitch), sp = Math.sin(rig.pitch);
  const dist = 2.5 * rig.radius;
  const focal = (Math.min(W, H) * 0.9 * rig.zoom) / 2;
  const project = (x, y, z) => {
    const X = x - center[0], Y = y - center[1], Z = z - center[2];
    const x1 = cy * X + syw * Z;
    const z1 = -syw * X + cy * Z;
    const y2 = cp * Y - sp * z1;
    const z2 = sp * Y + cp * z1;
    const depth = dist - z2;
    // Perspective: the figure's centre, at distance `dist`, fills the view at zoom 1.
    const s = (focal * dist) / (Math.max(depth, 1e-9 * dist) * rig.radius);
    return { x: W / 2 + x1 * s, y: H / 2 - y2 * s, depth };
  };
  // Floor grid under the figure.
  ctx.strokeStyle = css("--grid-strong");
  ctx.lineWidth = 1;
  const g = rig.radius * 1.5;
  const n = 6;
  ctx.beginPath();
  for (let i = -n; i <= n; i++) {
    const u = (i / n) * g;
    const a1 = project(center[0] + u, rig.floor, center[2] - g);
    const b1 = project(center[0] + u, rig.floor, center[2] + g);
    const a2 = project(center[0] - g, rig.floor, center[2] + u);
    const b2 = project(center[0] + g, rig.floor, center[2] + u);
    ctx.moveTo(a1.x, a1.y); ctx.lineTo(b1.x, b1.y);
    ctx.moveTo(a2.x, a2.y); ctx.lineTo(b2.x, b2.y);
  }
  ctx.stroke();
  const pts = [];
  for (let j = 0; j < p.length; j += 3) pts.push(project(p[j], p[j + 1], p[j + 2]));
  ctx.strokeStyle = css("--accent");
  ctx.lineWidth = 2.5;
  ctx.lineCap = "round";
  ctx.beginPath();
  rig.parents.forEach((par, j) => {
    if (par < 0) return;
    ctx.moveTo(pts[par].x, pts[par].y);
    ctx.lineTo(pts[j].x, pts[j].y);
  });
  ctx.stroke();
  ctx.fillStyle = css("--key");
  for (const q of pts) {
    ctx.beginPath();
    ctx.arc(q.x, q.y, 2.5, 0, 2 * Math.PI);
    ctx.fill();
  }
  ctx.fillStyle = css("--muted");
  ctx.font = "11px system-ui, sans-serif";
  ctx.fillText(`t ${fmt(state.cursor)} s`, 8, H - 8);
  rc.dataset.points = String(pts.length);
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

function setExtrapolation() {
  const i = state.active;
  if (i < 0) return;
  edit(`Extrapolation of ${state.channels[i].name}: ${$("extrap-before").value} / ${$("extrap-after").value}`, () =>
    state.viewer.set_extrapolation(i, $("extrap-before").value, $("extrap-after").value));
}

function setTangentOptions() {
  const i = state.active;
  if (i < 0) return;
  const [mode, looped] = [$("anti-regression").value, $("loop-tangents").checked];
  edit(`Tangents of ${state.channels[i].name}: anti-regression ${mode}, loop tangents ${looped ? "on" : "off"}`, () =>
    state.viewer.set_tangent_options(i, mode, looped));
}

function setRules() {
  const key = state.key;
  if (!key) return;
  edit(`Key ${key.k}: rules ${$("rule-in").value} / ${$("rule-out").value}`, () =>
    state.viewer.set_rules(key.ch, key.k, $("rule-in").value, $("rule-out").value));
}

function typeKey() {
  const key = state.key;
  if (!key) return;
  const t = Number($("key-time").value);
  const v = Number($("key-value").value);
  if (!Number.isFinite(t) || !Number.isFinite(v) || $("key-time").value.trim() === "" || $("key-value").value.trim() === "") {
    status("key time and value: expected numbers", "error");
    updatePanels();
    return;
  }
  edit(`Key ${key.k}: t ${fmt(t)}, value ${fmt(v)}`, () => {
    state.viewer.begin_drag(key.ch);
    try {
      state.viewer.drag_key(key.ch, key.k, t, v);
    } catch (e) {
      state.viewer.end_drag(false);
      throw e;
    }
    state.viewer.end_drag(true);
  });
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
