// The editor's shared state and small helpers: what every other module reads.

import { format_number } from "/pkg/animcurve_wasm.js";

export const PALETTE = ["#5aa9ff", "#ff8a5b", "#5fd08a", "#d77cff", "#ffd25b", "#4fd6d6", "#ff6b9a",
  "#a3c85a", "#8f9bff", "#e0a46b", "#6be0a8", "#ff9de2"];
export const MARGIN = { left: 64, top: 26, right: 12, bottom: 22 };
export const KEY_RADIUS = 4.5;
export const HIT_RADIUS = 8;
export const HANDLE_PX = 46;

export const $ = (id) => document.getElementById(id);
export const state = {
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
export function status(text, kind = "") {
  const el = $("status");
  el.textContent = text;
  el.className = "status " + kind;
}

export function color(i) {
  return PALETTE[i % PALETTE.length];
}

export function fmt(x) {
  return format_number(x);
}

// ---------- theme colours and frame rates ----------
export function css(name) {
  return getComputedStyle(document.documentElement).getPropertyValue(name).trim();
}

/** A rate from the menu: "30", or an exact ratio "30000/1001" (NTSC). */
export function rateOf(text) {
  const [num, den] = String(text).split("/").map(Number);
  return den ? num / den : num;
}
