"""Drawing robot silhouettes and TCP paths with matplotlib (Agg), imported lazily.

Every primitive is projected by r3kin's own :mod:`~r3kin.render.projection` into pixel
coordinates; matplotlib only draws 2-D lines and polygons on an axes that spans the whole
``width x height`` image, in painter's order (far first).

Segments by motion (one colour per silhouette):

* ``fixed`` rows (swivel arms): thick links;
* ``rotary`` rows: thinner segment plus a dash-dotted axis marker with an arrowhead in the
  row's current direction; zero-length rotary rows get a short marker about their point;
* ``telescope`` rows: a hollow rail (thick light line with a dark core), distinct from links;
* zero-length moving rows (ball joints, wrist centres): a joint ring at the shared point.
"""

from __future__ import annotations

import io
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import MissingDependency
from .projection import Array, View, fit_camera, fit_ortho
from .protocol import MotionProtocol

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from ..robot import Robot

#: Silhouette colours, in overlay order (the first is the paper's dark robot, then blue).
PALETTE = ("#22304a", "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
           "#e377c2", "#17becf", "#7f7f7f")
#: TCP / CCR axis colours x, y, z.
AXIS_COLORS = ("#d62728", "#2ca02c", "#1f5fd6")
PATH_COLOR = "#c2185b"
DPI = 100
#: Legend entries shown before "... N more".
LEGEND_MAX = 10

ViewKind = Literal["perspective", "plan", "side"]


def _matplotlib() -> Any:
    """``matplotlib`` with the Agg backend, or :class:`MissingDependency`."""
    try:
        import matplotlib
    except ImportError:
        raise MissingDependency("matplotlib", "plot", "r3kin render") from None
    matplotlib.use("Agg", force=True)
    return matplotlib


def _pillow() -> Any:
    try:
        from PIL import Image
    except ImportError:
        raise MissingDependency("pillow", "plot", "writing animated GIFs") from None
    return Image


@dataclass(frozen=True)
class Silhouette:
    """One robot configuration to draw: ``q`` (dof,) in SI, a legend ``label``, a colour."""

    q: Array
    label: str = ""
    color: str | None = None


@dataclass
class Scene:
    """What to draw. Lengths in m; ``path`` TCP positions ``(N, 3)``, ``deviation`` (N,) m."""

    robot: Robot
    silhouettes: list[Silhouette]
    labels: bool = True
    path: Array | None = None
    deviation: Array | None = None
    path_upto: int | None = None
    caption: str = ""
    corner_text: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


# -- framing ----------------------------------------------------------------------------
def scene_points(robot: Robot, qs: Sequence[Array], path: Array | None = None) -> Array:
    """Every point worth framing (m): kink points of every ``q``, the path, the origin."""
    pts = [np.asarray(robot.points(np.asarray(qs))).reshape(-1, 3), np.zeros((1, 3))]
    if path is not None:
        pts.append(np.asarray(path, dtype=float).reshape(-1, 3))
    return np.concatenate(pts)


def make_view(
    points: Array,
    width: int,
    height: int,
    *,
    kind: ViewKind = "perspective",
    azimuth: float = -35.0,
    elevation: float = 18.0,
    distance: float | None = None,
    fov: float = 30.0,
    target: Array | None = None,
) -> View:
    """A view framing ``points``: perspective from (azimuth, elevation[, distance m]) looking
    at ``target`` (m; default the centre of the points), or the plan / side view."""
    if kind == "perspective":
        return fit_camera(points, width, height, azimuth=azimuth, elevation=elevation,
                          distance=distance, fov=fov, target=target)
    if kind in ("plan", "side"):
        return fit_ortho(points, kind, width, height)
    raise ValueError(f"Expected view kind perspective, plan or side, got {kind!r}")


def _nice_step(span: float) -> float:
    raw = span / 8.0
    mag = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 2.5, 5.0, 10.0):
        if m * mag >= raw:
            return m * mag
    return 10.0 * mag


# -- the drawing ------------------------------------------------------------------------
class _Painter:
    """Projects world primitives and draws them at a depth-dependent z-order."""

    def __init__(self, ax: Axes, view: View, ref_depth: float, depth_span: float) -> None:
        self.ax, self.view = ax, view
        self.ref_depth = ref_depth
        self.depth_span = max(depth_span, 1e-9)
        self.px = min(view.width, view.height)

    def z(self, depth: float) -> float:
        """Near things on top: z-order 10 ... 1010."""
        return 10.0 + 1000.0 * float(np.clip(1.0 - (depth - self.ref_depth + self.depth_span)
                                             / (2 * self.depth_span), 0.0, 1.0))

    def scale(self, depth: float) -> float:
        """Perspective size factor relative to the reference depth (1 for ortho views)."""
        ppm = float(self.view.pixels_per_metre(np.asarray(depth)))
        ref = float(self.view.pixels_per_metre(np.asarray(self.ref_depth)))
        return float(np.clip(ppm / ref, 0.4, 2.5))

    def seg(self, a: Array, b: Array) -> tuple[Array, Array, float] | None:
        """Pixels of the visible part of ``a -> b`` and its mean depth, or None."""
        ca, cb, keep = self.view.clip_segments(a[None], b[None])
        if not keep[0]:
            return None
        uv, depth, _ = self.view.project(np.stack([ca[0], cb[0]]))
        return uv[0], uv[1], float(depth.mean())

    def line(self, a: Array, b: Array, *, width: float, color: Any, depth_bias: float = 0.0,
             scale_width: bool = True, **kw: Any) -> tuple[Array, Array] | None:
        s = self.seg(a, b)
        if s is None:
            return None
        ua, ub, d = s
        lw = width * (self.scale(d) if scale_width else 1.0)
        kw.setdefault("solid_capstyle", "round")
        self.ax.plot([ua[0], ub[0]], [ua[1], ub[1]], color=color, lw=lw * 72.0 / DPI,
                     zorder=self.z(d) + depth_bias, **kw)
        return ua, ub

    def arrow_head(self, tail: Array, tip: Array, *, size: float, color: str,
                   zorder: float) -> None:
        d = tip - tail
        n = float(np.hypot(*d))
        if n < 2.0:
            return
        d = d / n
        perp = np.array([-d[1], d[0]])
        s = min(size, 0.8 * n)
        tri = np.array([tip, tip - s * d + 0.45 * s * perp, tip - s * d - 0.45 * s * perp])
        from matplotlib.patches import Polygon

        self.ax.add_patch(Polygon(tri, closed=True, color=color, zorder=zorder, lw=0))

    def point(self, p: Array) -> tuple[Array, float] | None:
        uv, depth, vis = self.view.project(p[None])
        if not vis[0] or not np.all(np.isfinite(uv[0])):
            return None
        return uv[0], float(depth[0])


def _lighter(color: str, amount: float) -> tuple[float, float, float]:
    from matplotlib.colors import to_rgb

    r, g, b = to_rgb(color)
    return (r + (1 - r) * amount, g + (1 - g) * amount, b + (1 - b) * amount)


def draw_scene(scene: Scene, view: View) -> Figure:
    """A matplotlib figure of exactly ``view.width x view.height`` pixels (at :data:`DPI`)."""
    _matplotlib()
    from matplotlib.figure import Figure

    robot = scene.robot
    w, h = view.width, view.height
    fig = Figure(figsize=(w / DPI, h / DPI), dpi=DPI, facecolor="white")
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_xlim(0, w)
    ax.set_ylim(h, 0)
    ax.set_axis_off()
    ax.set_facecolor("white")

    qs = [s.q for s in scene.silhouettes]
    frame_pts = scene_points(robot, qs, scene.path)
    _, depths, vis = view.project(frame_pts)
    ref = float(np.median(depths[vis])) if np.any(vis) else 1.0
    span = float(np.ptp(depths[vis])) if np.any(vis) else 1.0
    pt = _Painter(ax, view, ref, span + 1e-3)
    # the robot's size on screen sets every width, so small images stay readable
    pts_m = frame_pts
    extent = float(np.max(np.ptp(pts_m, axis=0))) if len(pts_m) > 1 else 1.0
    extent = max(extent, 1e-3)
    unit_px = max(min(w, h) / 100.0, 1.0)  # ~1 % of the image
    font = max(6.0, min(11.0, min(w, h) / 55.0))

    ground = 0.0  # the grid is the CCR xy plane; anything below it is drawn over it
    _draw_grid(pt, view, pts_m, ground, extent)
    _draw_ccr_axes(pt, extent, unit_px, font)
    _draw_base(pt, robot, extent, ground)

    for i, sil in enumerate(scene.silhouettes):
        color = sil.color or PALETTE[i % len(PALETTE)]
        _draw_silhouette(pt, robot, sil.q, color, unit_px, extent,
                         labels=scene.labels and i == 0, font=font, primary=i == 0)

    if scene.path is not None:
        _draw_path(fig, pt, scene, unit_px, font)

    if len(scene.silhouettes) > 1 or any(s.label for s in scene.silhouettes[1:]):
        from matplotlib.lines import Line2D

        handles = [Line2D([], [], color=s.color or PALETTE[i % len(PALETTE)], lw=3,
                          label=s.label or f"q{i + 1}")
                   for i, s in enumerate(scene.silhouettes[:LEGEND_MAX])]
        if len(scene.silhouettes) > LEGEND_MAX:
            handles.append(Line2D([], [], color="none",
                                  label=f"... {len(scene.silhouettes) - LEGEND_MAX} more"))
        leg = ax.legend(handles=handles, loc="upper right", fontsize=font, frameon=True)
        leg.set_zorder(3000)
    if scene.caption:
        ax.text(0.012 * w, h - 0.015 * h, scene.caption, fontsize=font, color="#444444",
                ha="left", va="bottom", zorder=3000)
    if scene.corner_text:
        ax.text(0.012 * w, 0.015 * h, scene.corner_text, fontsize=font, color="#222222",
                ha="left", va="top", zorder=3000, family="monospace")
    return fig


def _draw_grid(pt: _Painter, view: View, pts: Array, ground: float, extent: float) -> None:
    kind = getattr(view, "kind", "perspective")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.2 * extent
    if kind == "side":
        step = _nice_step(max(hi[0] - lo[0], hi[2] - lo[2]) + 2 * pad)
        xs = np.arange(math.floor((lo[0] - pad) / step), math.ceil((hi[0] + pad) / step) + 1)
        zs = np.arange(math.floor((lo[2] - pad) / step), math.ceil((hi[2] + pad) / step) + 1)
        y = hi[1] + extent  # behind everything
        for x in xs * step:
            pt.line(np.array([x, y, zs[0] * step]), np.array([x, y, zs[-1] * step]), width=0.8,
                    color="#e4e4e4", scale_width=False)
        for z in zs * step:
            pt.line(np.array([xs[0] * step, y, z]), np.array([xs[-1] * step, y, z]), width=0.8,
                    color="#e4e4e4", scale_width=False)
        pt.line(np.array([xs[0] * step, y - extent, ground]),
                np.array([xs[-1] * step, y - extent, ground]), width=1.6, color="#9a9a9a",
                scale_width=False)
        return
    step = _nice_step(max(hi[0] - lo[0], hi[1] - lo[1]) + 2 * pad)
    xs = np.arange(math.floor((lo[0] - pad) / step), math.ceil((hi[0] + pad) / step) + 1) * step
    ys = np.arange(math.floor((lo[1] - pad) / step), math.ceil((hi[1] + pad) / step) + 1) * step
    for x in xs:
        pt.line(np.array([x, ys[0], ground]), np.array([x, ys[-1], ground]), width=0.8,
                color="#dddddd", scale_width=False, depth_bias=-2000)
    for y in ys:
        pt.line(np.array([xs[0], y, ground]), np.array([xs[-1], y, ground]), width=0.8,
                color="#dddddd", scale_width=False, depth_bias=-2000)


def _draw_ccr_axes(pt: _Painter, extent: float, unit_px: float, font: float) -> None:
    length = 0.14 * extent
    o = np.zeros(3)
    for k, (name, color) in enumerate(zip("xyz", AXIS_COLORS)):
        e = np.zeros(3)
        e[k] = length
        s = pt.line(o, e, width=0.22 * unit_px, color=color, ls=(0, (4, 2)),
                    scale_width=False, depth_bias=-1500, alpha=0.9)
        if s is None:
            continue
        ua, ub = s
        pt.arrow_head(ua, ub, size=1.3 * unit_px, color=color, zorder=20)
        d = ub - ua
        n = float(np.hypot(*d)) or 1.0
        lab = ub + 1.2 * unit_px * d / n
        pt.ax.text(lab[0], lab[1], name, color=color, fontsize=font, ha="center",
                   va="center", zorder=25, style="italic")


def _draw_base(pt: _Painter, robot: Robot, extent: float, ground: float) -> None:
    from matplotlib.patches import Polygon

    a = np.asarray(robot.chain.base, dtype=float)
    r = 0.06 * extent
    corners = np.array([[a[0] + dx * r, a[1] + dy * r, ground]
                        for dx, dy in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
    uv, _, vis = pt.view.project(corners)
    if not np.all(vis):
        return
    pt.ax.add_patch(Polygon(uv, closed=True, facecolor="#b8bcc4", edgecolor="#555b66",
                            lw=1.0, zorder=9, hatch="////", alpha=0.8))
    if a[2] > ground + 1e-9:  # a pedestal up to A
        pt.line(np.array([a[0], a[1], ground]), a, width=3.0, color="#555b66",
                scale_width=False)


def _draw_silhouette(pt: _Painter, robot: Robot, q: Array, color: str, unit_px: float,
                     extent: float, *, labels: bool, font: float, primary: bool) -> None:
    fwd = robot.forward(q)
    p = fwd.points[0]
    dirs = fwd.directions[0]
    rows = robot.table.rows
    link_w = (1.0 if primary else 0.7) * unit_px
    light = _lighter(color, 0.55)
    marker_len = 0.05 * extent
    zero_rows: dict[int, int] = {}  # point index -> number of zero-length moving rows
    for k, row in enumerate(rows):
        a, b, d = p[k], p[k + 1], dirs[k]
        seg_len = float(np.linalg.norm(b - a))
        rotary = "rotary" in row.motion
        tele = "telescope" in row.motion
        if seg_len > 1e-12:
            if tele:
                pt.line(a, b, width=1.5 * link_w, color=light, depth_bias=0.1)
                pt.line(a, b, width=0.35 * link_w, color=color, depth_bias=0.2)
                # the rail's end stops
                for end in (a, b):
                    s = pt.point(end)
                    if s is not None:
                        pt.ax.plot(*s[0], marker="s", ms=0.9 * link_w * 72 / DPI * 1.3,
                                   color=color, zorder=pt.z(s[1]) + 0.3)
            elif rotary:
                # a joint housing: wide, light, with the chain's line through it
                pt.line(a, b, width=1.7 * link_w, color=light, depth_bias=0.1,
                        solid_capstyle="butt")
                pt.line(a, b, width=0.45 * link_w, color=color, depth_bias=0.15)
            else:
                pt.line(a, b, width=link_w, color=color, depth_bias=0.1)
        elif row.motion != "fixed":
            zero_rows[k] = zero_rows.get(k, 0) + 1
        if rotary:
            # axis marker: dash-dot along the current direction, arrowhead at the + end
            if seg_len > 1e-12:
                m0, m1 = a - 0.35 * marker_len * d, b + 0.6 * marker_len * d
            else:
                m0, m1 = a - 0.5 * marker_len * d, a + 0.8 * marker_len * d
            mk = pt.line(m0, m1, width=0.22 * unit_px, color=color, ls=(0, (5, 2, 1, 2)),
                         scale_width=False, depth_bias=0.4, alpha=0.85)
            if mk is not None:
                sd = pt.seg(m0, m1)
                z = pt.z(sd[2]) + 0.5 if sd else 500.0
                pt.arrow_head(mk[0], mk[1], size=1.2 * unit_px, color=color, zorder=z)
    # kink points and joint rings
    groups = _coincident(p)
    placed: list[tuple[Array, str, list[int]]] = []  # label position, text, point run
    for members in groups:
        sp = pt.point(p[members[0]])
        if sp is None:
            continue
        uv, depth = sp
        z = pt.z(depth) + 0.6
        n_zero = sum(1 for k in members[:-1] if k in zero_rows)
        if n_zero:
            size = (1.6 + 0.35 * min(n_zero, 3)) * unit_px * pt.scale(depth)
            pt.ax.plot(*uv, marker="o", ms=size * 72 / DPI, mfc="white", mec=color,
                       mew=max(1.0, 0.25 * unit_px), zorder=z)
            pt.ax.plot(*uv, marker="o", ms=0.45 * size * 72 / DPI, color=color, zorder=z + 0.01)
        else:
            pt.ax.plot(*uv, marker="o", ms=1.05 * link_w * 72 / DPI * pt.scale(depth),
                       mfc="white", mec=color, mew=max(0.8, 0.18 * unit_px), zorder=z)
        if labels:
            names = [robot.point_names[i] for i in members]
            text = names[0] if len(names) == 1 else "=".join(names)
            # points that meet on screen only (not in space) share one label: "C, D"
            if placed and float(np.hypot(*(placed[-1][0] - uv))) < 0.5 * font:
                placed[-1] = (placed[-1][0], f"{placed[-1][1]}, {text}",
                              placed[-1][2] + members)
            else:
                placed.append((uv, text, list(members)))
    if labels:
        from matplotlib import patheffects

        boxes: list[Array] = []
        for uv, text, run in placed:
            xy, off = _free_spot(uv, _label_offset(pt, p, run), text, 1.9 * unit_px,
                                 font * DPI / 72.0, boxes, pt.view.width, pt.view.height)
            pt.ax.text(xy[0], xy[1], text, fontsize=font, color="#111111",
                       ha=_ha(off), va=_va(off), zorder=2000, weight="bold",
                       path_effects=[patheffects.withStroke(linewidth=2.5, foreground="white")])
    _draw_tcp_frame(pt, robot, q, extent, unit_px, primary=primary)


def _ha(off: Array) -> str:
    return "left" if off[0] > 0.35 else "right" if off[0] < -0.35 else "center"


def _va(off: Array) -> str:  # pixel v grows downwards: "top" puts the text below the point
    return "top" if off[1] > 0.35 else "bottom" if off[1] < -0.35 else "center"


def _free_spot(uv: Array, off: Array, text: str, gap: float, font_px: float,
               boxes: list[Array], width: int, height: int) -> tuple[Array, Array]:
    """Label anchor and direction: the preferred ``off`` unless its (estimated) text box
    overlaps a label already placed or leaves the image; then the nearest free direction.
    The chosen box is appended to ``boxes`` (x0, y0, x1, y1 in pixels)."""
    w, h = 0.64 * font_px * len(text), 1.15 * font_px

    def box(o: Array) -> Array:
        xy = uv + gap * o
        x0 = xy[0] if _ha(o) == "left" else xy[0] - w if _ha(o) == "right" else xy[0] - w / 2
        y0 = xy[1] if _va(o) == "top" else xy[1] - h if _va(o) == "bottom" else xy[1] - h / 2
        return np.array([x0, y0, x0 + w, y0 + h])

    def free(b: Array) -> bool:
        inside = b[0] >= 0 and b[1] >= 0 and b[2] <= width and b[3] <= height
        return inside and not any(b[0] < c[2] and c[0] < b[2] and b[1] < c[3] and c[1] < b[3]
                                  for c in boxes)

    for angle in (0, 45, -45, 90, -90, 135, -135, 180):
        a = np.radians(angle)
        o = np.array([np.cos(a) * off[0] - np.sin(a) * off[1],
                      np.sin(a) * off[0] + np.cos(a) * off[1]])
        b = box(o)
        if free(b):
            boxes.append(b)
            return uv + gap * o, o
    boxes.append(box(off))
    return uv + gap * off, off


def _label_offset(pt: _Painter, p: Array, members: list[int]) -> Array:
    """Unit pixel direction for a label: outside the bend of the chain at this point."""
    here = pt.point(p[members[0]])
    if here is None:
        return np.array([0.7071, -0.7071])
    acc = np.zeros(2)
    first = np.array([0.0, 1.0])
    for j in (members[0] - 1, members[-1] + 1):
        k = j
        # skip neighbours that coincide on screen
        while 0 <= k < len(p):
            s = pt.point(p[k])
            if s is not None and float(np.hypot(*(s[0] - here[0]))) > 1.0:
                d = s[0] - here[0]
                acc += d / float(np.hypot(*d))
                first = d / float(np.hypot(*d))
                break
            k += -1 if j < members[0] else 1
    n = float(np.hypot(*acc))
    if n < 0.3:  # straight through (or an end): perpendicular to the chain, up-right
        perp = np.array([-first[1], first[0]])
        return perp if perp[0] + -perp[1] >= 0 else -perp
    return -acc / n


def _coincident(p: Array, tol: float = 1e-9) -> list[list[int]]:
    """Runs of consecutive kink points that coincide (zero-length rows), in order."""
    groups: list[list[int]] = []
    for i in range(len(p)):
        if groups and float(np.linalg.norm(p[i] - p[groups[-1][0]])) <= tol:
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def _draw_tcp_frame(pt: _Painter, robot: Robot, q: Array, extent: float,
                    unit_px: float, *, primary: bool = True) -> None:
    pose = robot.fk(q)
    o = pose[:3, 3]
    length = (0.09 if primary else 0.05) * extent
    for k, color in enumerate(AXIS_COLORS):
        e = o + length * pose[:3, k]
        s = pt.line(o, e, width=(0.45 if primary else 0.3) * unit_px, color=color,
                    depth_bias=0.7)
        if s is not None:
            sd = pt.seg(o, e)
            pt.arrow_head(s[0], s[1], size=1.4 * unit_px, color=color,
                          zorder=(pt.z(sd[2]) + 0.8) if sd else 500.0)


def _draw_path(fig: Figure, pt: _Painter, scene: Scene, unit_px: float, font: float) -> None:
    from matplotlib.collections import LineCollection

    assert scene.path is not None
    path = np.asarray(scene.path, dtype=float)
    n = len(path)
    upto = n if scene.path_upto is None else scene.path_upto
    a, b, keep = pt.view.clip_segments(path[:-1], path[1:])
    uva, _, _ = pt.view.project(a)
    uvb, _, _ = pt.view.project(b)
    segs = np.stack([uva, uvb], axis=1)[keep]
    idx = np.arange(n - 1)[keep]
    if scene.deviation is not None:
        unit = scene.robot.table.units.length
        dev = np.asarray(scene.deviation, dtype=float) / scene.robot.table.units.length_scale
        vals = 0.5 * (dev[:-1] + dev[1:])[keep]
        lc = LineCollection(list(segs), array=vals, cmap="viridis", lw=0.45 * unit_px * 72 / DPI,
                            zorder=1500)
        lc.set_clim(float(np.min(dev)), float(max(np.max(dev), np.min(dev) + 1e-30)))
        pt.ax.add_collection(lc)
        cax = fig.add_axes((0.93, 0.25, 0.018, 0.5))
        cb = fig.colorbar(lc, cax=cax)
        cb.set_label(f"deviation ({unit})", fontsize=font)
        cb.ax.tick_params(labelsize=font * 0.85)
    else:
        done = idx < upto - 1
        if np.any(~done):
            pt.ax.add_collection(LineCollection(list(segs[~done]), colors=PATH_COLOR,
                                                lw=0.25 * unit_px * 72 / DPI, alpha=0.35,
                                                zorder=1490, linestyles=(0, (3, 2))))
        if np.any(done):
            pt.ax.add_collection(LineCollection(list(segs[done]), colors=PATH_COLOR,
                                                lw=0.45 * unit_px * 72 / DPI, zorder=1500))
    for i, mk in ((0, "o"), (n - 1, "s")):
        s = pt.point(path[i])
        if s is not None:
            pt.ax.plot(*s[0], marker=mk, ms=1.1 * unit_px * 72 / DPI, color=PATH_COLOR,
                       zorder=1510)


# -- files ------------------------------------------------------------------------------
def save_figure(fig: Figure, file: str | os.PathLike[str]) -> None:
    """Write ``fig`` as PNG or SVG (by extension), at its own pixel size."""
    suffix = Path(file).suffix.lower()
    if suffix not in (".png", ".svg"):
        raise ValueError(f"Expected an output file ending in .png, .svg or .gif, got {file!s}")
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    fig.savefig(os.fspath(file), dpi=DPI, format=suffix[1:], facecolor="white")


def figure_image(fig: Figure) -> Any:
    """``fig`` as a Pillow RGB image."""
    image = _pillow()
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    buf = io.BytesIO()
    canvas.print_png(buf)
    buf.seek(0)
    return image.open(buf).convert("RGB")


def render_gif(
    robot: Robot,
    protocol: MotionProtocol,
    file: str | os.PathLike[str],
    *,
    width: int = 640,
    height: int = 480,
    kind: ViewKind = "perspective",
    azimuth: float = -35.0,
    elevation: float = 18.0,
    distance: float | None = None,
    fov: float = 30.0,
    target: Array | None = None,
    every: int = 1,
    fps: float | None = None,
    labels: bool = True,
    deviation: bool = False,
    caption: str = "",
    progress: Callable[[int, int], None] | None = None,
) -> int:
    """Animated GIF of ``protocol``: one frame per ``every``-th step (the last step always
    included), one fixed camera framing the whole motion. Returns the number of frames.

    Frame durations follow the protocol's ``time`` column unless ``fps`` is given;
    ``progress(done, total)`` is called after each frame."""
    if every < 1:
        raise ValueError(f"Expected `every` >= 1, got {every}")
    image = _pillow()
    _matplotlib()
    path = protocol.tcp if protocol.tcp is not None else robot.fk(protocol.q)[:, :3, 3]
    steps = list(range(0, len(protocol), every))
    if steps[-1] != len(protocol) - 1:
        steps.append(len(protocol) - 1)
    view = make_view(scene_points(robot, list(protocol.q), path), width, height, kind=kind,
                     azimuth=azimuth, elevation=elevation, distance=distance, fov=fov,
                     target=target)
    frames = []
    unit = robot.table.units.length
    nd = {"mm": 1, "cm": 2}.get(unit, 4)  # about 0.1 mm in any unit
    for i in steps:
        t = protocol.time[i]
        tcp = path[i] / robot.table.units.length_scale
        text = (f"step {int(protocol.step[i])}  " + (f"t = {t:.3f} s  " if np.isfinite(t) else "")
                + "TCP " + " ".join(f"{v:.{nd}f}" for v in tcp) + f" {unit}")
        scene = Scene(robot, [Silhouette(protocol.q[i])], labels=labels, path=path,
                      deviation=protocol.deviation if deviation else None, path_upto=i + 1,
                      caption=caption, corner_text=text)
        frames.append(figure_image(draw_scene(scene, view)).convert(
            "P", palette=image.Palette.ADAPTIVE, colors=255))
        if progress is not None:
            progress(len(frames), len(steps))
    durations = _durations(protocol, steps, fps)
    frames[0].save(os.fspath(file), format="GIF", save_all=True, append_images=frames[1:],
                   duration=durations, loop=0, disposal=1, optimize=False)
    return len(frames)


def _durations(protocol: MotionProtocol, steps: list[int], fps: float | None) -> list[int]:
    """Milliseconds per frame (GIF resolution 10 ms, at least 20 ms)."""
    if fps is not None:
        if not fps > 0:
            raise ValueError(f"Expected `fps` > 0, got {fps}")
        return [max(20, round(1000.0 / fps / 10) * 10)] * len(steps)
    t = protocol.time[steps]
    if len(steps) > 1 and np.all(np.isfinite(t)) and np.all(np.diff(t) > 0):
        dt = np.diff(t)
        dt = np.append(dt, dt[-1])
        return [max(20, round(float(x) * 100) * 10) for x in dt]
    return [100] * len(steps)
