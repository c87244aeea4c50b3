// Editing: the mouse on the graph (keys, handles, pan, scrub), the keyboard, the side
// panels' fields, undo and redo, and saving.

import { MARGIN, HIT_RADIUS, $, state, status, fmt } from "./state.js";
import { graph, plotRect, tx, vy, xt, scales, frameAll, zoom, pan, handleOf } from "./view.js";
import { renderList, updatePanels, afterSelect, afterEdit, edit } from "./panels.js";
import { setCursor, togglePlay } from "./play.js";

// ---------- mouse ----------
export function hitKey(x, y) {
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

export function hitHandle(x, y) {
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

export function hitCurve(x, y) {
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

export function localXY(ev) {
  const rect = graph().getBoundingClientRect();
  return { x: ev.clientX - rect.left, y: ev.clientY - rect.top };
}

export function onPointerDown(ev) {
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

export function onPointerMove(ev) {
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


export function onPointerUp(ev) {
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

export function onDoubleClick(ev) {
  const { x, y } = localXY(ev);
  if (y < MARGIN.top || hitKey(x, y)) return;
  const hit = hitCurve(x, y);
  const ch = hit >= 0 ? hit : state.active;
  addKeyAt(ch, xt(x));
}

export function addKeyAt(ch, t) {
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

export function onWheel(ev) {
  ev.preventDefault();
  const { x, y } = localXY(ev);
  const f = Math.exp(ev.deltaY * 0.0015);
  zoom(ev.altKey ? 1 : f, ev.shiftKey ? 1 : f, x, y);
}

// ---------- keyboard ----------
export function onKey(ev) {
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

export function undo() {
  edit("Undone", () => {
    if (state.viewer.undo() < 0) throw new Error("nothing to undo");
  });
}
export function redo() {
  edit("Redone", () => {
    if (state.viewer.redo() < 0) throw new Error("nothing to redo");
  });
}
export function deleteKey() {
  const key = state.key;
  if (!key) return;
  edit(`Deleted key ${key.k}`, () => {
    state.viewer.delete_key(key.ch, key.k);
    state.key = null;
  });
}

// ---------- save ----------
export async function save() {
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

// ---------- side panel fields ----------
export function setExtrapolation() {
  const i = state.active;
  if (i < 0) return;
  edit(`Extrapolation of ${state.channels[i].name}: ${$("extrap-before").value} / ${$("extrap-after").value}`, () =>
    state.viewer.set_extrapolation(i, $("extrap-before").value, $("extrap-after").value));
}

export function setTangentOptions() {
  const i = state.active;
  if (i < 0) return;
  const [mode, looped] = [$("anti-regression").value, $("loop-tangents").checked];
  edit(`Tangents of ${state.channels[i].name}: anti-regression ${mode}, loop tangents ${looped ? "on" : "off"}`, () =>
    state.viewer.set_tangent_options(i, mode, looped));
}

export function setRules() {
  const key = state.key;
  if (!key) return;
  edit(`Key ${key.k}: rules ${$("rule-in").value} / ${$("rule-out").value}`, () =>
    state.viewer.set_rules(key.ch, key.k, $("rule-in").value, $("rule-out").value));
}

export function typeKey() {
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
