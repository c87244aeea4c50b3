// The 3-D stick figure beside the graph: the rig's pose at the cursor, orbit and zoom.

import { $, state, fmt, css } from "./state.js";
import { draw } from "./view.js";

export function setupRig() {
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
export function bounds(points) {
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

export function drawRig() {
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
