// The time cursor and playback: the scrub bar, frame and timecode readout, play, loop and
// the events play passes, and the mixer panel's line.

import { $, state, status, fmt } from "./state.js";
import { draw } from "./view.js";
import { updateReadout } from "./panels.js";

/** The mixer panel's line: the weight and the second clip's time at the cursor. */
export function updateBlend() {
  if (!state.viewer || !state.viewer.blend_name()) return;
  const v = state.viewer.blend_values(state.cursor);
  $("blend-readout").textContent = `weight ${fmt(state.viewer.blend_weight())}, ${state.viewer.blend_name()} at t ${fmt(v[v.length - 1])}`;
}

/**
 * SMPTE timecode HH:MM:SS:FF of a (fractional) frame at `fps`: frames counted at the
 * nominal rate (30 for 29.97); 29.97 and 59.94 are drop-frame (";" before the frames:
 * frame numbers 0 and 1, or 0 to 3, skipped each minute except every tenth), as
 * broadcast clocks show them. Negative frames are signed.
 */
export function timecode(frame, fps) {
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
export function setCursor(t, fromScrub = false) {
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

let lastFrame = 0;
export function togglePlay() {
  state.playing = !state.playing;
  $("play").textContent = state.playing ? "❚❚ Pause" : "▶ Play";
  if (state.playing) {
    lastFrame = performance.now();
    requestAnimationFrame(tick);
  }
}

/** The markers play passes from `from` to `to` (the core's events; `loop`: the range repeating). */
export function eventsBetween(from, to, loop) {
  return JSON.parse(state.viewer.events_between(from, to, loop));
}

export function tick(now) {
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
