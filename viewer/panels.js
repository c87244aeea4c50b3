// The channel list, the readout and the side panels (channel, key), and what follows a
// selection or an edit.

import { $, state, status, color, fmt } from "./state.js";
import { draw } from "./view.js";

export function fillSelect(sel, words) {
  sel.innerHTML = "";
  for (const w of words) {
    const o = document.createElement("option");
    o.value = w;
    o.textContent = w;
    sel.append(o);
  }
}

export function refreshChannels() {
  state.channels = JSON.parse(state.viewer.channels_json());
}

// ---------- channel list ----------
export function visibleIndices() {
  const q = $("search").value.trim().toLowerCase();
  const matches = (c) => c.name.toLowerCase().includes(q) || c.label.toLowerCase().includes(q);
  return state.channels.map((c, i) => i).filter((i) => !q || matches(state.channels[i]));
}

export function renderList() {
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

export function clickChannel(i, ev, shown) {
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

// ---------- readout and panels ----------
export function updateReadout() {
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

export function updatePanels() {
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
export function afterSelect() {
  renderList();
  updatePanels();
  draw();
}

/** Show what an edit (or a step of a drag) changed: channel facts, panels, curves. */
export function afterEdit() {
  refreshChannels();
  updatePanels();
  draw();
}

// Run one edit through the core; a refusal is shown, never thrown further.
export function edit(what, fn) {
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
