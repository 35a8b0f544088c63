"""Hypothesis strategies shared by the tests: unit vectors, angles, random NVO tables."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from r3kin import NvoTable, Row, Units
from r3kin.table import JointSpec, Mimic

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
#: Angles in [-2 pi, 2 pi], with the near-identity and near-pi cases drawn often.
angles = st.one_of(
    st.floats(-2 * np.pi, 2 * np.pi, allow_nan=False),
    st.sampled_from([0.0, 1e-7, -1e-7, np.pi, -np.pi, np.pi - 1e-7, 2 * np.pi]),
)

_AXES = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (-1.0, 0.0, 0.0),
         (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)]


@st.composite
def unit_vectors(draw: st.DrawFn, axis_aligned_bias: bool = True) -> tuple[float, float, float]:
    """Unit vectors: axis-aligned ones often (as in the paper's tables), else uniform."""
    if axis_aligned_bias and draw(st.booleans()):
        return draw(st.sampled_from(_AXES))
    v = np.array([draw(st.floats(-1, 1)) for _ in range(3)])
    n = float(np.linalg.norm(v))
    if n < 1e-3:
        return (0.0, 0.0, 1.0)
    v = v / n
    return (float(v[0]), float(v[1]), float(v[2]))


@st.composite
def rotations(draw: st.DrawFn) -> np.ndarray:
    """Random rotation matrices (3, 3) from unit quaternions."""
    q = np.array([draw(st.floats(-1, 1)) for _ in range(4)])
    n = np.linalg.norm(q)
    if n < 1e-3:
        return np.eye(3)
    w, x, y, z = q / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


@st.composite
def nvo_tables(draw: st.DrawFn, max_rows: int = 9) -> NvoTable:
    """Random valid tables: every motion, zero-length rows, ball joints, signs and offsets."""
    n = draw(st.integers(1, max_rows))
    rows = []
    for k in range(n):
        motion = draw(st.sampled_from(["fixed", "rotary", "rotary", "telescope",
                                       "rotary+telescope"]))
        nvo = draw(unit_vectors())
        length = draw(st.one_of(st.just(0.0), st.floats(0.0, 2.0)))
        joints = []
        for kind in {"fixed": [], "rotary": ["rotary"], "telescope": ["telescope"],
                     "rotary+telescope": ["rotary", "telescope"]}[motion]:
            joints.append(JointSpec(
                name=f"j{k}{kind[0]}",
                kind=kind,  # type: ignore[arg-type]
                limits=None,
                sign=draw(st.sampled_from([1, -1])),
                offset=draw(st.floats(-1.0, 1.0)),
            ))
        rows.append(Row(nvo, length, motion, tuple(joints)))
        if motion == "rotary" and draw(st.integers(0, 4)) == 0:
            # a ball joint: two more zero-length rotary rows through the same point
            for extra in range(2):
                rows.append(Row(draw(unit_vectors()), 0.0, "rotary",
                                (JointSpec(f"ball{k}_{extra}", "rotary"),)))
    tool = draw(rotations())
    base = tuple(draw(st.floats(-1.0, 1.0)) for _ in range(3))
    return NvoTable(rows=tuple(rows), units=Units("m", "rad"), base=base,
                    tool_axes=tuple(tuple(float(c) for c in tool[:, i]) for i in range(3)))


@st.composite
def coupled_tables(draw: st.DrawFn) -> NvoTable:
    """Random tables in which some joints follow an earlier joint (free or itself coupled:
    chains of couplings, rotary and telescope mixed), in m/rad or mm/deg."""
    import dataclasses

    base = draw(nvo_tables())
    units = draw(st.sampled_from([Units("m", "rad"), Units("mm", "deg")]))
    # a driver that turns no row of its own (a URDF mimic driver off the chain), sometimes
    driver = JointSpec("drv", draw(st.sampled_from(["rotary", "telescope"])),
                       draw(st.sampled_from([None, (-1.0, 2.0)])))
    with_driver = draw(st.booleans())
    earlier: list[str] = ["drv"] if with_driver else []
    rows = []
    for row in base.rows:
        specs = []
        for j in row.joints:
            if earlier and draw(st.integers(0, 2)) > 0:
                mimic = Mimic(draw(st.sampled_from(earlier)), draw(st.floats(-3.0, 3.0)),
                              draw(st.floats(-1.0, 1.0)))
                j = dataclasses.replace(j, mimic=mimic)
            specs.append(j)
        earlier += [j.name for j in specs]
        rows.append(dataclasses.replace(row, joints=tuple(specs)))
    used = any(j.mimic is not None and j.mimic.joint == "drv" for r in rows for j in r.joints)
    return dataclasses.replace(base, rows=tuple(rows), units=units,
                               drivers=(driver,) if used else ())


def free_twin(table: NvoTable) -> NvoTable:
    """``table`` with every coupling removed: each row's joint free (drivers dropped)."""
    import dataclasses

    rows = tuple(dataclasses.replace(r, joints=tuple(dataclasses.replace(j, mimic=None)
                                                     for j in r.joints)) for r in table.rows)
    return dataclasses.replace(table, rows=rows, drivers=())
