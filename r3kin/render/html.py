"""A self-contained interactive HTML view: the silhouette on a 2-D canvas, one slider per
joint, forward kinematics recomputed in the page (no network, no libraries).

The page embeds the NVO chain as JSON — home directions, lengths (m), which joint turns or
extends each row, signs, offsets (SI), limits (declared units) — and evaluates the product
form of docs/conventions.md, "Kinematics" in JavaScript::

    theta_k = mul_k * q_si[driver_k] + off_k   (sign and offset, or a coupling)
    d_k   = R_{k-1} u_k
    P_k   = P_{k-1} + L_k(q) d_k
    R_k   = R_{k-1} R3(u_k, theta_k)        (rotary rows; identity otherwise)

The camera is the same orbit camera as :mod:`r3kin.render.projection` (azimuth from the
CCR x axis, elevation, distance; z up; central projection). Joint values can be set from
the URL: ``page.html?q=10,20,...`` or ``page.html#q=10,20,...`` (declared units). The
current TCP position is in ``<span id="tcp" data-m="[x, y, z]">`` (metres, full precision),
its rotation (rows of the 3x3 matrix, TCP axes as columns) in ``data-r``.
"""

from __future__ import annotations

import html
import json
import os
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

if TYPE_CHECKING:
    from ..robot import Robot


def chain_json(robot: Robot) -> dict[str, Any]:
    """The robot's compiled chain as plain JSON data (SI, except ``limits``/``scale``)."""
    ch = robot.chain
    units = robot.table.units
    joints = []
    for i, spec in enumerate(robot.table.joints):
        scale = units.joint_scale(spec.kind)
        lim = spec.limits
        if lim is None:  # a continuous joint: one turn each way; a stroke of one reach
            half = (np.pi if spec.kind == "rotary" else max(robot.reach, 1.0)) / scale
            lim = (-half, half)
        joints.append({
            "name": spec.name,
            "kind": spec.kind,
            "sign": float(ch.sign[i]),
            "offset": float(ch.offset[i]),
            "scale": float(scale),
            "limits": [float(lim[0]), float(lim[1])],
            "unit": units.angle if spec.kind == "rotary" else units.length,
        })
    # Per row the joint map of the kernels: angle = rot_mul * q[rot] + rot_off (SI), likewise
    # the stroke; a coupled (mimic) row names its driver with the coupling's numbers.
    rows = [{"u": ch.u[k].tolist(), "length": float(ch.length[k]),
             "rot": int(ch.rot_joint[k]), "tel": int(ch.tel_joint[k]),
             "rot_map": [float(ch.model[k, 4]), float(ch.model[k, 5])],
             "tel_map": [float(ch.model[k, 6]), float(ch.model[k, 7])],
             "motion": robot.table.rows[k].motion} for k in range(ch.n_rows)]
    return {
        "name": robot.name,
        "title": robot.table.title,
        "units": {"length": units.length, "angle": units.angle,
                  "length_scale": units.length_scale},
        "base": ch.base.tolist(),
        "tool": ch.tool.tolist(),
        "points": list(robot.point_names),
        "rows": rows,
        "joints": joints,
    }


def html_page(robot: Robot, *, q: ArrayLike | None = None, title: str | None = None) -> str:
    """The page as a string; ``q`` (dof,) in SI is the initial configuration."""
    q0 = robot.zero() if q is None else np.asarray(q, dtype=float)
    data = chain_json(robot)
    data["q0"] = robot.from_si(q0).tolist()
    pts = robot.points(q0)
    reach = max(robot.reach, float(np.max(np.linalg.norm(pts - robot.chain.base, axis=1))))
    data["reach"] = reach
    payload = json.dumps(data).replace("</", "<\\/")
    name = html.escape(title or robot.table.title or robot.name)
    return _TEMPLATE.replace("@@TITLE@@", name).replace("@@DATA@@", payload)


def write_html(robot: Robot, file: str | os.PathLike[str], *, q: ArrayLike | None = None,
               title: str | None = None) -> None:
    """Write :func:`html_page` to ``file`` (UTF-8, atomically: see :mod:`r3kin.fileio`)."""
    from ..fileio import write_atomic

    write_atomic(file, html_page(robot, q=q, title=title))


_TEMPLATE = r"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>r3kin: @@TITLE@@</title>
<style>
  body { margin: 0; font: 13px/1.35 system-ui, sans-serif; color: #222; display: flex;
         height: 100vh; background: #fff; }
  #view { flex: 1; position: relative; min-width: 200px; }
  canvas { width: 100%; height: 100%; display: block; cursor: grab; }
  #panel { width: 290px; padding: 10px 12px; border-left: 1px solid #ddd; overflow-y: auto;
           background: #fafafa; }
  h1 { font-size: 14px; margin: 0 0 6px; }
  .joint { margin: 6px 0; }
  .joint label { display: flex; justify-content: space-between; }
  .joint input[type=range] { width: 100%; }
  #tcp-box { margin-top: 10px; font-family: ui-monospace, monospace; font-size: 12px; }
  .hint { color: #777; font-size: 11px; margin-top: 8px; }
  button { margin: 2px 2px 2px 0; }
</style>
</head>
<body>
<div id="view"><canvas id="c"></canvas></div>
<div id="panel">
  <h1>@@TITLE@@</h1>
  <div id="joints"></div>
  <div>
    <button id="zero">mechanical zero</button>
    <button id="persp">perspective</button><button id="top">plan</button>
    <button id="side">side</button>
  </div>
  <div><label><input type="checkbox" id="labels" checked> labels A, B, ...</label></div>
  <div id="tcp-box">TCP: <span id="tcp" data-m="[]"></span></div>
  <div class="hint">Drag to orbit, wheel to zoom. URL <code>?q=v1,v2,...</code> or
  <code>#q=...</code> sets the joints (table units).</div>
</div>
<script>
"use strict";
const ROBOT = @@DATA@@;
const N = ROBOT.rows.length, DOF = ROBOT.joints.length;

// ---- kinematics: the product form of docs/conventions.md, "Kinematics" ----
function matmul(a, b) {
  const r = [[0,0,0],[0,0,0],[0,0,0]];
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++)
    r[i][j] = a[i][0]*b[0][j] + a[i][1]*b[1][j] + a[i][2]*b[2][j];
  return r;
}
function matvec(a, v) {
  return [a[0][0]*v[0] + a[0][1]*v[1] + a[0][2]*v[2],
          a[1][0]*v[0] + a[1][1]*v[1] + a[1][2]*v[2],
          a[2][0]*v[0] + a[2][1]*v[1] + a[2][2]*v[2]];
}
// R3(u, a) = cos a I + sin a [u]x + (1 - cos a) u u^T
function r3(u, a) {
  const c = Math.cos(a), s = Math.sin(a), t = 1 - c, [x, y, z] = u;
  return [[c + t*x*x,     t*x*y - s*z,  t*x*z + s*y],
          [t*x*y + s*z,   c + t*y*y,    t*y*z - s*x],
          [t*x*z - s*y,   t*y*z + s*x,  c + t*z*z]];
}
// q in declared units -> {points (m), dirs, tool rotation}
function fk(q) {
  const qs = ROBOT.joints.map((j, i) => q[i] * j.scale);  // SI
  let R = [[1,0,0],[0,1,0],[0,0,1]];
  let P = ROBOT.base.slice();
  const points = [P.slice()], dirs = [];
  for (const row of ROBOT.rows) {
    const d = matvec(R, row.u);
    dirs.push(d);
    const L = row.length + (row.tel >= 0 ? row.tel_map[0] * qs[row.tel] + row.tel_map[1] : 0);
    if (L !== 0) P = [P[0] + L*d[0], P[1] + L*d[1], P[2] + L*d[2]];
    if (row.rot >= 0) R = matmul(R, r3(row.u, row.rot_map[0] * qs[row.rot] + row.rot_map[1]));
    points.push(P.slice());
  }
  return {points, dirs, tool: matmul(R, ROBOT.tool)};
}

// ---- camera: orbit about a target, central projection (as r3kin.render.projection) ----
const cam = {az: -35, el: 18, dist: 1, target: [0, 0, 0], fov: 30, ortho: null};
function resetCamera(points) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of points.concat([[0,0,0]])) for (let i = 0; i < 3; i++) {
    lo[i] = Math.min(lo[i], p[i]); hi[i] = Math.max(hi[i], p[i]);
  }
  cam.target = [0,1,2].map(i => (lo[i] + hi[i]) / 2);
  let r = 0;
  for (const p of points) {
    r = Math.max(r, Math.hypot(p[0] - cam.target[0], p[1] - cam.target[1], p[2] - cam.target[2]));
  }
  r = Math.max(r, 0.5 * ROBOT.reach, 1e-3);
  cam.dist = 1.15 * r / Math.sin(cam.fov * Math.PI / 360);
}
function viewBasis() {
  const az = cam.az * Math.PI / 180, el = cam.el * Math.PI / 180;
  const back = [Math.cos(el)*Math.cos(az), Math.cos(el)*Math.sin(az), Math.sin(el)];
  const eye = cam.target.map((t, i) => t + cam.dist * back[i]);
  let right = [-back[1], back[0], 0];   // up (0,0,1) x back
  let n = Math.hypot(right[0], right[1]);
  if (n < 1e-9) { right = [1, 0, 0]; n = 1; }
  right = right.map(v => v / n);
  const up = [back[1]*right[2] - back[2]*right[1], back[2]*right[0] - back[0]*right[2],
              back[0]*right[1] - back[1]*right[0]];
  return {eye, right, up, back};
}
function projector(w, h) {
  const B = viewBasis();
  const f = (h / 2) / Math.tan(cam.fov * Math.PI / 360);
  return function (p) {
    const d = [p[0] - B.eye[0], p[1] - B.eye[1], p[2] - B.eye[2]];
    const xc = d[0]*B.right[0] + d[1]*B.right[1] + d[2]*B.right[2];
    const yc = d[0]*B.up[0] + d[1]*B.up[1] + d[2]*B.up[2];
    const depth = -(d[0]*B.back[0] + d[1]*B.back[1] + d[2]*B.back[2]);
    if (cam.ortho) {  // orthographic: scale fixed at the target's depth
      return {u: w/2 + f*xc/cam.dist, v: h/2 - f*yc/cam.dist, depth: depth, ok: true,
              s: f / cam.dist};
    }
    if (depth <= 1e-6) return {u: NaN, v: NaN, depth, ok: false, s: 0};
    return {u: w/2 + f*xc/depth, v: h/2 - f*yc/depth, depth, ok: true, s: f / depth};
  };
}

// ---- drawing ----
const canvas = document.getElementById("c"), ctx = canvas.getContext("2d");
const COLOR = "#22304a", LIGHT = "#a3aab7", AXES = ["#d62728", "#2ca02c", "#1f5fd6"];
let state = null;
function draw() {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth || 800, h = canvas.clientHeight || 600;
  if (canvas.width !== Math.round(w*dpr) || canvas.height !== Math.round(h*dpr)) {
    canvas.width = Math.round(w*dpr); canvas.height = Math.round(h*dpr);
  }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, w, h);
  const proj = projector(w, h), S = state, R = ROBOT.reach;
  const unit = Math.max(Math.min(w, h) / 100, 1);
  const items = [];  // [depth, fn]
  function seg(a, b, width, color, dash) {
    const pa = proj(a), pb = proj(b);
    if (!pa.ok || !pb.ok) return;
    items.push([(pa.depth + pb.depth) / 2, () => {
      ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []);
      ctx.lineCap = "round"; ctx.beginPath(); ctx.moveTo(pa.u, pa.v); ctx.lineTo(pb.u, pb.v);
      ctx.stroke(); ctx.setLineDash([]);
    }]);
  }
  function arrow(a, b, width, color, label) {
    const pa = proj(a), pb = proj(b);
    if (!pa.ok || !pb.ok) return;
    items.push([(pa.depth + pb.depth) / 2 - 1e-6, () => {
      ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = width;
      ctx.beginPath(); ctx.moveTo(pa.u, pa.v); ctx.lineTo(pb.u, pb.v); ctx.stroke();
      const dx = pb.u - pa.u, dy = pb.v - pa.v, n = Math.hypot(dx, dy);
      if (n > 3) {
        const ux = dx/n, uy = dy/n, s = Math.min(1.4*unit, 0.8*n);
        ctx.beginPath(); ctx.moveTo(pb.u, pb.v);
        ctx.lineTo(pb.u - s*ux - 0.45*s*uy, pb.v - s*uy + 0.45*s*ux);
        ctx.lineTo(pb.u - s*ux + 0.45*s*uy, pb.v - s*uy - 0.45*s*ux); ctx.fill();
        if (label) {
          ctx.font = "italic 12px sans-serif"; ctx.fillText(label, pb.u + 6*ux, pb.v + 6*uy);
        }
      }
    }]);
  }
  // ground grid at z = 0 (drawn first)
  const step = Math.pow(10, Math.floor(Math.log10(R / 2)));
  const nGrid = Math.ceil(0.8 * R / step);
  const cx = Math.round(cam.target[0] / step) * step, cy = Math.round(cam.target[1] / step) * step;
  const ground = Math.min(0, ...S.points.map(p => p[2]));
  ctx.strokeStyle = "#e2e2e2"; ctx.lineWidth = 1;
  for (let i = -nGrid; i <= nGrid; i++) {
    const g = nGrid * step;
    for (const [a, b] of [[[cx + i*step, cy - g, ground], [cx + i*step, cy + g, ground]],
                          [[cx - g, cy + i*step, ground], [cx + g, cy + i*step, ground]]]) {
      const pa = proj(a), pb = proj(b);
      if (!pa.ok || !pb.ok) continue;
      ctx.beginPath(); ctx.moveTo(pa.u, pa.v); ctx.lineTo(pb.u, pb.v); ctx.stroke();
    }
  }
  // CCR axes
  for (let k = 0; k < 3; k++) {
    const e = [0, 0, 0]; e[k] = 0.14 * R;
    arrow([0, 0, 0], e, 1.5, AXES[k], "xyz"[k]);
  }
  // links by motion type
  const P = S.points, D = S.dirs, mk = 0.05 * R;
  const pScale = (p) => { const q = proj(p); return q.ok ? q.s / proj(cam.target).s : 1; };
  for (let k = 0; k < N; k++) {
    const a = P[k], b = P[k + 1], d = D[k], row = ROBOT.rows[k];
    const len = Math.hypot(b[0]-a[0], b[1]-a[1], b[2]-a[2]);
    const mid = [(a[0]+b[0])/2, (a[1]+b[1])/2, (a[2]+b[2])/2];
    const lw = unit * Math.max(0.4, Math.min(2.5, pScale(mid)));
    const rot = row.motion.includes("rotary"), tel = row.motion.includes("telescope");
    if (len > 1e-12) {
      if (tel) { seg(a, b, 1.5*lw, LIGHT); seg(a, b, 0.35*lw, COLOR); }
      else if (rot) { seg(a, b, 1.7*lw, "#c7ccd6"); seg(a, b, 0.45*lw, COLOR); }
      else seg(a, b, lw, COLOR);
    }
    if (rot) {
      const t0 = len > 1e-12 ? -0.35*mk : -0.5*mk, t1 = len > 1e-12 ? 0.6*mk : 0.8*mk;
      const base = len > 1e-12 ? b : a;
      arrow([a[0] + t0*d[0], a[1] + t0*d[1], a[2] + t0*d[2]],
            [base[0] + t1*d[0], base[1] + t1*d[1], base[2] + t1*d[2]], 1.2, COLOR);
    }
  }
  // kink points and labels
  const showLabels = document.getElementById("labels").checked;
  let i = 0;
  while (i < P.length) {
    let j = i;
    const same = (m) => Math.hypot(P[m][0]-P[i][0], P[m][1]-P[i][1], P[m][2]-P[i][2]) <= 1e-9;
    while (j + 1 < P.length && same(j + 1)) j++;
    const pp = proj(P[i]), names = ROBOT.points.slice(i, j + 1).join("=");
    // label outside the bend: away from the neighbouring points on screen
    let ox = 0, oy = 0;
    for (const nb of [i - 1, j + 1]) {
      if (nb < 0 || nb >= P.length) continue;
      const pn = proj(P[nb]);
      const dx = pn.u - pp.u, dy = pn.v - pp.v, n = Math.hypot(dx, dy);
      if (pn.ok && n > 1) { ox -= dx / n; oy -= dy / n; }
    }
    const on = Math.hypot(ox, oy);
    if (on < 0.3) { ox = 0.7; oy = -0.7; } else { ox /= on; oy /= on; }
    if (pp.ok) items.push([pp.depth - 2e-6, () => {
      ctx.fillStyle = "#fff"; ctx.strokeStyle = COLOR; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.arc(pp.u, pp.v, j > i ? 0.9*unit + 2 : 0.6*unit + 1, 0, 2*Math.PI);
      ctx.fill(); ctx.stroke();
      if (showLabels) {
        ctx.font = "bold 12px sans-serif"; ctx.lineWidth = 3; ctx.strokeStyle = "#fff";
        ctx.textAlign = ox > 0.35 ? "left" : ox < -0.35 ? "right" : "center";
        ctx.textBaseline = oy > 0.35 ? "top" : oy < -0.35 ? "bottom" : "middle";
        const lx = pp.u + 10 * ox, ly = pp.v + 10 * oy;
        ctx.strokeText(names, lx, ly); ctx.fillStyle = "#111"; ctx.fillText(names, lx, ly);
        ctx.textAlign = "left"; ctx.textBaseline = "alphabetic";
      }
    }]);
    i = j + 1;
  }
  // TCP frame
  const tcp = P[P.length - 1];
  for (let k = 0; k < 3; k++) {
    const e = [0, 1, 2].map(r => tcp[r] + 0.09 * R * S.tool[r][k]);
    arrow(tcp, e, 2.5, AXES[k]);
  }
  items.sort((x, y) => y[0] - x[0]);
  for (const it of items) it[1]();
}

// ---- UI ----
const sliders = [];
function fmt(v) { return (Math.abs(v) >= 100 ? v.toFixed(1) : v.toFixed(3)); }
function update() {
  const q = sliders.map(s => parseFloat(s.input.value));
  sliders.forEach((s, i) => { s.out.textContent = fmt(q[i]) + " " + ROBOT.joints[i].unit; });
  state = fk(q);
  const t = state.points[state.points.length - 1], ls = ROBOT.units.length_scale;
  const span = document.getElementById("tcp");
  span.dataset.m = JSON.stringify(t);
  span.dataset.r = JSON.stringify(state.tool);
  span.textContent = t.map(v => (v / ls).toFixed(3)).join("  ") + " " + ROBOT.units.length;
  draw();
}
function setQ(values) {
  values.forEach((v, i) => { if (i < DOF && isFinite(v)) sliders[i].input.value = v; });
  update();
}
function urlQ() {
  const m = (location.hash + "&" + location.search).match(/[#?&]q=([^&]*)/);
  return m ? decodeURIComponent(m[1]).split(",").map(Number) : null;
}
const box = document.getElementById("joints");
ROBOT.joints.forEach((j, i) => {
  const div = document.createElement("div"); div.className = "joint";
  const lab = document.createElement("label");
  const name = document.createElement("span"); name.textContent = j.name;
  const out = document.createElement("span");
  lab.append(name, out);
  const input = document.createElement("input");
  input.type = "range"; input.id = "q" + i; input.min = j.limits[0]; input.max = j.limits[1];
  input.step = "any"; input.value = ROBOT.q0[i];
  input.addEventListener("input", update);
  div.append(lab, input); box.append(div);
  sliders.push({input, out});
});
document.getElementById("zero").onclick = () =>
  setQ(ROBOT.joints.map(j => -j.offset / j.scale * j.sign));
function setView(ortho, az, el) { cam.ortho = ortho; cam.az = az; cam.el = el; draw(); }
document.getElementById("persp").onclick = () => setView(null, -35, 18);
document.getElementById("top").onclick = () => setView("plan", -90, 90);
document.getElementById("side").onclick = () => setView("side", -90, 0);
document.getElementById("labels").onchange = draw;
let drag = null;
canvas.addEventListener("pointerdown", e => {
  drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId);
});
canvas.addEventListener("pointerup", () => { drag = null; });
canvas.addEventListener("pointermove", e => {
  if (!drag) return;
  cam.az -= 0.4 * (e.clientX - drag[0]);
  cam.el = Math.max(-89.9, Math.min(89.9, cam.el + 0.4 * (e.clientY - drag[1])));
  drag = [e.clientX, e.clientY]; draw();
});
canvas.addEventListener("wheel", e => {
  e.preventDefault(); cam.dist *= Math.exp(0.001 * e.deltaY); draw();
}, {passive: false});
window.addEventListener("resize", draw);
window.addEventListener("hashchange", () => { const q = urlQ(); if (q) setQ(q); });
resetCamera(fk(ROBOT.q0).points);
const q = urlQ();
if (q) setQ(q); else update();
</script>
</body>
</html>
"""
