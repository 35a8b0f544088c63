"""Cameras and projections for drawing kink points (pure numpy, no plotting).

Conventions (see ``docs/rendering.md``):

* World coordinates are the CCR: right-handed, z up, metres.
* A :class:`Camera` looks from ``eye`` at ``target``. Its position is given by *azimuth*
  (degrees, measured in the xy plane from the CCR +x axis towards +y), *elevation* (degrees
  above the xy plane) and *distance* (m) from the target.
* Camera coordinates: x to the right, y up, z *towards the viewer* (OpenGL style), so a
  visible point has camera z < 0 and depth ``-z > 0``.
* Pixel coordinates: origin in the top-left corner of a ``width x height`` image, u to the
  right, v downwards; the optical axis passes through the image centre
  ``(width / 2, height / 2)``.

:class:`PerspectiveView` is a true central projection with perspective divide;
:class:`OrthoView` gives the paper's plan (top, Fig. 4/5) and side views. Both map
``(..., 3)`` points to pixels and return a depth (larger is farther) for painter's
ordering and a ``visible`` mask (points behind the camera are culled).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Camera-space depth (m) below which a point counts as behind the camera.
NEAR = 1e-6


def _unit(v: Array) -> Array:
    n = float(np.linalg.norm(v))
    if n == 0.0 or not math.isfinite(n):
        raise ValueError(f"Expected a non-zero finite vector, got {v.tolist()}")
    return v / n


def _vec3(v: ArrayLike, name: str) -> Array:
    a = np.asarray(v, dtype=float)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"Expected `{name}` to be 3 finite numbers, got {a.tolist()!r}")
    return a


def orbit_eye(
    target: ArrayLike, azimuth: float, elevation: float, distance: float
) -> Array:
    """Camera position ``(3,)`` (m) at ``distance`` from ``target``, ``azimuth`` degrees from
    the CCR +x axis (towards +y) and ``elevation`` degrees above the xy plane."""
    if not (math.isfinite(distance) and distance > 0.0):
        raise ValueError(f"Expected `distance` > 0 (m), got {distance!r}")
    az, el = math.radians(azimuth), math.radians(elevation)
    direction = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    return _vec3(target, "target") + distance * direction


def look_at(eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 0.0, 1.0)) -> Array:
    """World -> camera view matrix ``(4, 4)``: the camera at ``eye`` looks at ``target``.

    Camera axes: x right, y up (as close to ``up`` as possible), z from target towards eye.
    When the view direction is parallel to ``up`` (looking straight down or up), the camera's
    up falls back to the CCR +y axis (or +x if that is parallel too)."""
    e, t, u = _vec3(eye, "eye"), _vec3(target, "target"), _vec3(up, "up")
    back = _unit(e - t)  # camera +z
    right = np.cross(u, back)
    if np.linalg.norm(right) < 1e-12 * max(1.0, float(np.linalg.norm(u))):
        for alt in ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0)):
            right = np.cross(np.asarray(alt), back)
            if np.linalg.norm(right) > 1e-6:
                break
    right = _unit(right)
    cam_up = np.cross(back, right)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = right, cam_up, back
    view[:3, 3] = -view[:3, :3] @ e
    return view


class View(Protocol):
    """Anything that maps world points to pixels (what :mod:`r3kin.render.draw` needs)."""

    @property
    def width(self) -> int: ...

    @property
    def height(self) -> int: ...

    def project(self, points: ArrayLike) -> tuple[Array, Array, BoolArray]:
        """``(..., 3)`` world points (m) -> pixels ``(..., 2)``, depth ``(...)``, visible."""
        ...

    def clip_segments(self, a: ArrayLike, b: ArrayLike) -> tuple[Array, Array, BoolArray]:
        """Segments ``a -> b`` ``(N, 3)`` cut to their visible part; mask of survivors."""
        ...

    def pixels_per_metre(self, depth: ArrayLike) -> Array:
        """Image scale at ``depth`` (for line widths and marker sizes)."""
        ...


@dataclass(frozen=True)
class Camera:
    """A pinhole camera: position, target, vertical field of view (degrees)."""

    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov: float = 30.0
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def __post_init__(self) -> None:
        if not 0.0 < self.fov < 180.0:
            raise ValueError(f"Expected a field of view in (0, 180) degrees, got {self.fov!r}")
        if np.allclose(self.eye, self.target, rtol=0.0, atol=1e-12):
            raise ValueError("Expected the camera `eye` apart from its `target`")

    @staticmethod
    def orbit(
        target: ArrayLike,
        azimuth: float,
        elevation: float,
        distance: float,
        *,
        fov: float = 30.0,
    ) -> Camera:
        """Camera on a sphere about ``target``; angles in degrees, ``distance`` in m."""
        t = _vec3(target, "target")
        eye = orbit_eye(t, azimuth, elevation, distance)
        return Camera(_tuple3(eye), _tuple3(t), fov)

    @property
    def view_matrix(self) -> Array:
        """World -> camera ``(4, 4)`` (see :func:`look_at`)."""
        return look_at(self.eye, self.target, self.up)

    def focal_pixels(self, height: int) -> float:
        """Focal length in pixels for an image ``height`` pixels high."""
        return (height / 2.0) / math.tan(math.radians(self.fov) / 2.0)


def _tuple3(a: Array) -> tuple[float, float, float]:
    return (float(a[0]), float(a[1]), float(a[2]))


def to_camera(view_matrix: ArrayLike, points: ArrayLike) -> Array:
    """World points ``(..., 3)`` -> camera coordinates ``(..., 3)``."""
    m = np.asarray(view_matrix, dtype=float)
    p = np.asarray(points, dtype=float)
    return np.asarray(p @ m[:3, :3].T + m[:3, 3])


@dataclass(frozen=True)
class PerspectiveView:
    """Central projection of a :class:`Camera` onto a ``width x height`` pixel image.

    ``u = width/2 + f x_c / d``, ``v = height/2 - f y_c / d`` with ``d = -z_c`` the depth and
    ``f`` the focal length in pixels (square pixels, vertical field of view ``camera.fov``).
    """

    camera: Camera
    width: int
    height: int

    def __post_init__(self) -> None:
        _check_size(self.width, self.height)

    @property
    def focal(self) -> float:
        return self.camera.focal_pixels(self.height)

    def camera_points(self, points: ArrayLike) -> Array:
        """World ``(..., 3)`` -> camera coordinates ``(..., 3)``."""
        return to_camera(self.camera.view_matrix, points)

    def project(self, points: ArrayLike) -> tuple[Array, Array, BoolArray]:
        """Pixels ``(..., 2)``, depth ``(...)`` (m along the optical axis) and ``visible``
        (depth > :data:`NEAR`); culled points get NaN pixels."""
        pc = self.camera_points(points)
        depth = -pc[..., 2]
        visible = depth > NEAR
        safe = np.where(visible, depth, np.nan)
        f = self.focal
        uv = np.stack(
            [self.width / 2.0 + f * pc[..., 0] / safe, self.height / 2.0 - f * pc[..., 1] / safe],
            axis=-1,
        )
        return uv, depth, visible

    def clip_segments(self, a: ArrayLike, b: ArrayLike) -> tuple[Array, Array, BoolArray]:
        """Cut segments ``a -> b`` (each ``(N, 3)``, world) at the near plane.

        Returns the new end points (world) and a mask of segments with anything left in
        front of the camera; a segment crossing the plane keeps only its visible part."""
        pa, pb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        da, db = -self.camera_points(pa)[..., 2], -self.camera_points(pb)[..., 2]
        near = 1e3 * NEAR
        keep = (da > near) | (db > near)
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.clip((near - da) / (db - da), 0.0, 1.0)
        cut = pa + s[..., None] * (pb - pa)
        new_a = np.where((da > near)[..., None], pa, cut)
        new_b = np.where((db > near)[..., None], pb, cut)
        return new_a, new_b, keep

    def pixels_per_metre(self, depth: ArrayLike) -> Array:
        return np.asarray(self.focal / np.maximum(np.asarray(depth, dtype=float), NEAR))


def plan(points: ArrayLike) -> Array:
    """Plan (top) view of ``(..., 3)`` points: ``(x, y)``, z dropped (paper Fig. 4/5)."""
    return np.asarray(points, dtype=float)[..., :2]


def side(points: ArrayLike) -> Array:
    """Side view, looking along +y: ``(x, z)``, y dropped."""
    return np.asarray(points, dtype=float)[..., [0, 2]]


@dataclass(frozen=True)
class OrthoView:
    """Orthographic plan or side view scaled into a ``width x height`` pixel image.

    Plan: image right = +x, image up = +y, depth = -z (higher points are drawn on top).
    Side: image right = +x, image up = +z, depth = +y (viewed from -y).
    ``center`` (m, in the view plane) lands at the image centre; ``scale`` is pixels per metre.
    """

    kind: Literal["plan", "side"]
    center: tuple[float, float]
    scale: float
    width: int
    height: int

    def __post_init__(self) -> None:
        _check_size(self.width, self.height)
        if self.kind not in ("plan", "side"):
            raise ValueError(f"Expected kind 'plan' or 'side', got {self.kind!r}")
        if not (math.isfinite(self.scale) and self.scale > 0.0):
            raise ValueError(f"Expected `scale` > 0 (pixels per m), got {self.scale!r}")

    def plane(self, points: ArrayLike) -> Array:
        """The 2-D view-plane coordinates (m): :func:`plan` or :func:`side`."""
        return plan(points) if self.kind == "plan" else side(points)

    def project(self, points: ArrayLike) -> tuple[Array, Array, BoolArray]:
        p = np.asarray(points, dtype=float)
        xy = self.plane(p)
        uv = np.stack(
            [
                self.width / 2.0 + self.scale * (xy[..., 0] - self.center[0]),
                self.height / 2.0 - self.scale * (xy[..., 1] - self.center[1]),
            ],
            axis=-1,
        )
        depth = -p[..., 2] if self.kind == "plan" else p[..., 1]
        return uv, depth, np.ones(depth.shape, dtype=bool)

    def clip_segments(self, a: ArrayLike, b: ArrayLike) -> tuple[Array, Array, BoolArray]:
        pa = np.asarray(a, dtype=float)
        return pa, np.asarray(b, dtype=float), np.ones(pa.shape[:-1], dtype=bool)

    def pixels_per_metre(self, depth: ArrayLike) -> Array:
        return np.full(np.shape(depth), self.scale)


def _check_size(width: int, height: int) -> None:
    if not (int(width) == width and int(height) == height and width > 0 and height > 0):
        raise ValueError(f"Expected a positive integer image size, got {width}x{height}")


def bounding_sphere(points: ArrayLike) -> tuple[Array, float]:
    """Centre ``(3,)`` of the axis-aligned box of ``(..., 3)`` points and the radius (m)
    of the sphere about it that holds them all (at least 1 mm)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.size == 0:
        raise ValueError("Expected at least one finite point to frame")
    lo, hi = p.min(axis=0), p.max(axis=0)
    center = (lo + hi) / 2.0
    radius = float(np.max(np.linalg.norm(p - center, axis=1)))
    return center, max(radius, 1e-3)


def framing_distance(radius: float, fov: float, width: int, height: int,
                     margin: float = 1.12) -> float:
    """Distance (m) at which a sphere of ``radius`` fits the image with ``margin``."""
    half_v = math.radians(fov) / 2.0
    half_h = math.atan(math.tan(half_v) * width / height)
    return margin * radius / math.sin(min(half_v, half_h))


def fit_camera(
    points: ArrayLike,
    width: int,
    height: int,
    *,
    azimuth: float = -60.0,
    elevation: float = 20.0,
    distance: float | None = None,
    target: ArrayLike | None = None,
    fov: float = 30.0,
) -> PerspectiveView:
    """A perspective view that frames ``points`` (m); ``distance`` (m) defaults to the one
    that fits their bounding sphere, ``target`` to its centre."""
    center, radius = bounding_sphere(points)
    t = center if target is None else _vec3(target, "target")
    if target is not None:
        radius = float(np.max(np.linalg.norm(
            np.asarray(points, dtype=float).reshape(-1, 3) - t, axis=1)))
        radius = max(radius, 1e-3)
    d = framing_distance(radius, fov, width, height) if distance is None else float(distance)
    return PerspectiveView(Camera.orbit(t, azimuth, elevation, d, fov=fov), width, height)


def fit_ortho(
    points: ArrayLike, kind: Literal["plan", "side"], width: int, height: int,
    margin: float = 0.1,
) -> OrthoView:
    """A plan or side view scaled so that ``points`` (m) fill the image up to ``margin``
    (fraction of the image on each side)."""
    p = np.asarray(points, dtype=float).reshape(-1, 3)
    p = p[np.all(np.isfinite(p), axis=1)]
    if p.size == 0:
        raise ValueError("Expected at least one finite point to frame")
    xy = plan(p) if kind == "plan" else side(p)
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    span = np.maximum(hi - lo, 1e-3)
    usable = (1.0 - 2.0 * margin) * np.array([width, height], dtype=float)
    scale = float(np.min(usable / span))
    c = (lo + hi) / 2.0
    return OrthoView(kind, (float(c[0]), float(c[1])), scale, width, height)
