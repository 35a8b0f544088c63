"""Random 6R arms of each closed-form family as (H, P) and as r3kin Robots (for the
family tests): axes and offsets drawn at random, constrained only by the family's
condition (never axis-aligned)."""

from __future__ import annotations

import numpy as np

from r3kin import NvoTable, Robot, Row

KINDS = ("three-parallel", "spherical-parallel", "spherical-intersecting",
         "spherical-shoulder", "spherical-general", "shoulder-general",
         "three-inner-parallel", "first-three-parallel", "mirrored-three-parallel",
         "mirrored-three-inner-parallel", "mirrored-first-three-parallel")


def _unit(rng: np.random.Generator) -> np.ndarray:
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def random_arm(kind: str, rng: np.random.Generator, antiparallel: bool = True
               ) -> tuple[np.ndarray, np.ndarray]:
    """``(H (6, 3), P (7, 3))`` of a random arm of ``kind`` (parallel axes in either
    sense, or all in the same sense unless ``antiparallel``)."""
    h = np.array([_unit(rng) for _ in range(6)])
    o = rng.normal(scale=0.3, size=(7, 3))  # points on the axes, then the TCP
    sgn = rng.choice([-1.0, 1.0], size=6) if antiparallel else np.ones(6)
    if kind == "three-parallel":
        h[2], h[3] = sgn[2] * h[1], sgn[3] * h[1]
        w = o[4] + rng.normal(scale=0.2) * h[4]  # axes 5 and 6 meet in w
        o[5] = w + rng.normal(scale=0.2) * h[5]
    elif kind == "first-three-parallel":
        h[1], h[2] = sgn[1] * h[0], sgn[2] * h[0]
        o[5] = o[4] + rng.normal(scale=0.2) * h[4] + rng.normal(scale=0.2) * h[5]
    elif kind == "mirrored-first-three-parallel":
        h[4], h[5] = sgn[4] * h[3], sgn[5] * h[3]
        o[0] = o[1] + rng.normal(scale=0.2) * h[1] + rng.normal(scale=0.2) * h[0]
    elif kind == "three-inner-parallel":
        h[2], h[3] = sgn[2] * h[1], sgn[3] * h[1]
    elif kind == "mirrored-three-inner-parallel":
        h[3], h[4] = sgn[3] * h[2], sgn[4] * h[2]
    elif kind == "mirrored-three-parallel":
        h[3], h[4] = sgn[3] * h[2], sgn[4] * h[2]
        c = o[1] + rng.normal(scale=0.2) * h[1]  # axes 1 and 2 meet in c
        o[0] = c + rng.normal(scale=0.2) * h[0]
    elif kind == "shoulder-general":
        c = rng.normal(scale=0.5, size=3)  # the shoulder centre, offsets along axes 1-3
        for j in (0, 1, 2):
            o[j] = c + rng.normal(scale=0.2) * h[j]
    else:
        w = rng.normal(scale=0.5, size=3)  # the wrist centre, offsets along axes 4-6
        for j in (3, 4, 5):
            o[j] = w + rng.normal(scale=0.2) * h[j]
        if kind == "spherical-parallel":
            h[2] = sgn[2] * h[1]
        elif kind == "spherical-intersecting":
            d = rng.normal(scale=0.3, size=3)
            o[1], o[2] = d + rng.normal(scale=0.2) * h[1], d + rng.normal(scale=0.2) * h[2]
        elif kind == "spherical-shoulder":
            c = rng.normal(scale=0.3, size=3)
            o[0], o[1] = c + rng.normal(scale=0.2) * h[0], c + rng.normal(scale=0.2) * h[1]
    return h, np.diff(o, axis=0, prepend=np.zeros((1, 3)))


def robot_of(h: np.ndarray, p: np.ndarray, name: str = "random-family-arm") -> Robot:
    """The arm (``h`` (n, 3), ``p`` (n + 1, 3)) as an NVO table: a zero-length rotary row
    per joint, fixed rows between."""
    rows = []
    for j in range(len(p)):
        n = float(np.linalg.norm(p[j]))
        if n > 0.0:
            rows.append(Row.fixed(p[j] / n, n))
        if j < len(h):
            rows.append(Row.rotary(h[j], 0.0, f"j{j + 1}"))
    return Robot(NvoTable(rows=tuple(rows), name=name))
