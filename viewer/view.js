// The graph: time and value to pixels and back, framing, zoom and pan, and drawing the
// curves, keys, handles, grid, ruler and cursor.

import { MARGIN, KEY_RADIUS, HANDLE_PX, $, state, color, css } from "./state.js";
import { drawRig } from "./rig.js";

// ---------- view transforms ----------
export const graph = () => $("graph");
export function plotRect() {
  const c = graph();
  const w = c.clientWidth;
  const h = c.clientHeight;
  return { x: MARGIN.left, y: MARGIN.top, w: Math.max(10, w - MARGIN.left - MARGIN.right), h: Math.max(10, h - MARGIN.top - MARGIN.bottom) };
}
export function tx(t) {
  const r = plotRect();
  return r.x + ((t - state.view.t0) / (state.view.t1 - state.view.t0)) * r.w;
}
export function vy(v) {
  const r = plotRect();
  return r.y + ((state.view.v1 - v) / (state.view.v1 - state.view.v0)) * r.h;
}
export function xt(x) {
  const r = plotRect();
  return state.view.t0 + ((x - r.x) / r.w) * (state.view.t1 - state.view.t0);
}
export function yv(y) {
  const r = plotRect();
  return state.view.v1 - ((y - r.y) / r.h) * (state.view.v1 - state.view.v0);
}
export function scales() {
  const r = plotRect();
  return { sx: r.w / (state.view.t1 - state.view.t0), sy: r.h / (state.view.v1 - state.view.v0) };
}

// The largest magnitude the view takes. Past it a span overflows (hi - lo is Infinity),
// grid steps vanish beside their values and the page once threw and drew nothing.
const MAX_VIEW = 1e150;

// `[lo, hi]` clamped to what can be drawn, widened when it is one value (relative to its
// size, so 1e20 gets a visible span), then padded by `padBefore`/`padAfter` of its width.
export function viewRange(lo, hi, padBefore, padAfter) {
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

export function frameAll() {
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

export function zoom(factorT, factorV, x, y) {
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

export function pan(dxPx, dyPx) {
  const { sx, sy } = scales();
  state.view.t0 -= dxPx / sx;
  state.view.t1 -= dxPx / sx;
  state.view.v0 += dyPx / sy;
  state.view.v1 += dyPx / sy;
  draw();
}

// ---------- drawing ----------
export function niceStep(rough) {
  const p = Math.pow(10, Math.floor(Math.log10(rough)));
  const m = rough / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}

export function label(x) {
  const s = Math.abs(x) < 1e-12 ? "0" : String(+x.toPrecision(6));
  return s;
}

export function resize() {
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
export function draw() {
  if (drawQueued) return;
  drawQueued = true;
  requestAnimationFrame(() => {
    drawQueued = false;
    drawNow();
  });
}

export function drawNow() {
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

export function drawGrid(ctx, r, W, H) {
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

export function strokePolyline(ctx, pts) {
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

export function drawCurve(ctx, i, stats) {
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
export function handleOf(keys, weights, k, side) {
  const t = keys[4 * k];
  const v = keys[4 * k + 1];
  const slope = keys[4 * k + (side < 0 ? 2 : 3)];
  const w = weights[2 * k + (side < 0 ? 0 : 1)];
  if (Number.isFinite(w)) return { x: tx(t + side * w), y: vy(v + side * slope * w), weighted: true };
  return { ...handlePoint(tx(t), vy(v), slope, side), weighted: false };
}

export function handlePoint(x, y, slope, side) {
  const { sx, sy } = scales();
  const dx = sx;
  const dy = -slope * sy;
  const len = Math.hypot(dx, dy) || 1;
  return { x: x + (side * dx * HANDLE_PX) / len, y: y + (side * dy * HANDLE_PX) / len };
}

export function drawCursor(ctx, r) {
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
