"""What to validate: a robot name, table file or URDF becomes a :class:`Case` — the r3kin
robot plus the independent references it is compared against.

* a table whose ``source.kind`` is ``"urdf"``: Pinocchio's model of the same URDF file;
* a URDF file given by the user: converted on the fly with ``r3kin.from_urdf``, then as above;
* a table whose ``source.kind`` is ``"dh"``: the textbook DH product and a Pinocchio model
  built programmatically from the same DH rows (:mod:`r3kin_validation.dh_reference`);
* any other table (the paper's robots): its own URDF export (``Robot.to_urdf``), loaded by
  Pinocchio, with every kink point and named frame mapped;
* xacro and MJCF files, tables converted from them, and ``--reference mujoco``: see
  :mod:`r3kin_validation.description_cases`.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import pinocchio as pin

import r3kin
from r3kin import Robot
from r3kin.catalog import robots_dir

from . import dh_reference as dh
from .pinocchio_model import PinocchioReference, ReferenceResult, model_from_urdf
from .results import Array
from .urdf_mimic import add_pinocchio_mimic, urdf_mimics


class Reference(Protocol):
    label: str

    def evaluate(self, q: Array, *, jacobian: bool = True) -> ReferenceResult: ...


@dataclass
class Case:
    """One robot to validate and its references (``label -> reference``)."""

    name: str
    kind: str
    source: str
    robot: Robot
    references: dict[str, Reference] = field(default_factory=dict)
    ik_reference: PinocchioReference | None = None
    mapping_errors: dict[str, str] = field(default_factory=dict)
    notes: dict[str, str] = field(default_factory=dict)  # label -> how it was compared


def example_robot_data_dir() -> Path:
    """The ``share/example-robot-data`` folder of the installed example-robot-data package."""
    try:
        from r3kin.convert import sources  # the converter's locator, when present

        for attr in ("example_robot_data_dir", "example_robot_data_root", "share_dir"):
            fn = getattr(sources, attr, None)
            if callable(fn):
                return Path(fn())
    except ImportError:
        pass
    import importlib.metadata as md

    try:
        dist = md.distribution("example-robot-data")
        cand = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data")))
        if cand.is_dir():
            return cand
    except md.PackageNotFoundError:
        pass
    import sys

    for prefix in (sys.prefix, os.environ.get("CONDA_PREFIX", "")):
        cand = Path(prefix) / "share" / "example-robot-data"
        if prefix and cand.is_dir():
            return cand
    raise FileNotFoundError("example-robot-data is not installed; pip install "
                            "'r3kin[validate]' (or pip install example-robot-data)")


def source_file(source: Mapping[str, Any], table_path: str | None) -> Path:
    """The file a table's ``source`` names, resolved like the converters do."""
    file = str(source.get("file", ""))
    if not file:
        raise FileNotFoundError("the table's [source] names no file")
    p = Path(file)
    if p.is_absolute():
        candidates = [p]
    elif source.get("package") == "example-robot-data":
        candidates = [example_robot_data_dir() / p]
    else:
        candidates = []
        if p.parts and p.parts[0] == "robots":
            candidates.append(robots_dir().joinpath(*p.parts[1:]))
        if table_path:
            candidates.append(Path(table_path).parent / p)
        candidates += [robots_dir() / p, Path.cwd() / p]
    for c in candidates:
        if c.is_file():
            return c
    raise FileNotFoundError(f"source file {file!r} not found (looked in "
                            f"{', '.join(str(c) for c in candidates)})")


def _pinocchio_urdf(robot: Robot, urdf: Path, tip: str, label: str,
                    point_frames: Mapping[int, str] | None = None) -> PinocchioReference:
    return PinocchioReference(model_from_urdf(urdf), robot.joint_names, tip,
                              frame_names=robot.frame_names, point_frames=point_frames,
                              label=label, mimics=urdf_mimics(urdf.read_text("utf-8")))


def _add(case: Case, label: str, build: Any) -> None:
    """Add the reference ``build()`` makes, or record why it could not be built."""
    try:
        ref = build()
    except Exception as exc:
        case.mapping_errors[label] = f"{type(exc).__name__}: {exc}"
        return
    case.references[label] = ref
    if case.ik_reference is None and isinstance(ref, PinocchioReference):
        case.ik_reference = ref


def urdf_case(robot: Robot, urdf: Path, name: str, kind: str) -> Case:
    """A robot converted from ``urdf``, against Pinocchio's model of the same file."""
    src = robot.table.source
    tip = str(src.get("tip_link", ""))
    case = Case(name, kind, f"{urdf.name} ({src.get('base_link', '?')} -> {tip})", robot)
    _add(case, "pinocchio-urdf", lambda: _pinocchio_urdf(robot, urdf, tip, "pinocchio-urdf"))
    add_pinocchio_mimic(case, robot, urdf.read_text("utf-8"), tip)
    return case


def dh_case(robot: Robot, name: str) -> Case:
    """A DH-sourced table against the DH product and a Pinocchio model of the same rows."""
    src = robot.table.source
    path = source_file(src, robot.path)
    rows, convention, base, tool = read_dh_file(path, src)
    case = Case(name, "dh", f"{path.name} ({convention} DH)", robot)
    if len(rows) != robot.dof:
        case.mapping_errors["dh"] = (f"{path.name} has {len(rows)} DH rows but the table has "
                                     f"{robot.dof} joints")
        return case
    names = robot.frame_names
    _add(case, "dh-product",
         lambda: dh.DHProductReference(rows, convention, base, tool, frame_names=names))

    def pin_ref() -> PinocchioReference:
        model = dh.pinocchio_model_from_dh(rows, convention, base, tool, robot.joint_names)
        frames = [n for n in names if n.startswith("dh_") and model.existFrame(n)]
        return PinocchioReference(model, robot.joint_names, "tcp", frame_names=frames,
                                  label="pinocchio-dh")

    _add(case, "pinocchio-dh", pin_ref)
    return case


def read_dh_file(path: Path, source: Mapping[str, Any]
                 ) -> tuple[list[dh.DHRow], str, Array | None, Array | None]:
    """DH rows, convention, base and tool ``(4, 4)`` (SI) from a DH table file (TOML).

    Reads the file itself (with ``tomllib``) so that the reference does not rest on the
    converter's parser.
    """
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib

    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    units = doc.get("units", {})
    ls = {"m": 1.0, "cm": 0.01, "mm": 0.001}[units.get("length", "m")]
    ang = {"rad": 1.0, "deg": np.pi / 180.0}[units.get("angle", "rad")]
    convention = str(source.get("convention") or doc.get("convention", "standard"))
    raw = doc.get("rows")
    if not raw:
        raise ValueError(f"{path.name}: no DH rows found (expected 'rows')")
    rows = dh.rows_from_dicts(raw, length_scale=ls, angle_scale=ang)
    return rows, dh.convention_name(convention), _pose(doc.get("base"), ls), \
        _pose(doc.get("tool"), ls)


def _pose(raw: Any, length_scale: float) -> Array | None:
    """A ``(4, 4)`` pose from a 4x4 list, or a table with ``position`` and x/y/z axes or rpy."""
    if raw is None:
        return None
    if isinstance(raw, list):
        m = np.array(raw, dtype=float)
        m[:3, 3] *= length_scale
        return m
    m = np.eye(4)
    if "position" in raw or "xyz" in raw:
        m[:3, 3] = np.array(raw.get("position", raw.get("xyz")), dtype=float) * length_scale
    if all(k in raw for k in "xyz"):
        m[:3, :3] = np.array([raw["x"], raw["y"], raw["z"]], dtype=float).T
    elif "rpy" in raw:
        r, p, y = (float(v) for v in raw["rpy"])
        cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
        m[:3, :3] = np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                              [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                              [-sp, cp * sr, cp * cr]])
    return m


#: Name of the TCP link and the kink-point link pattern of ``Robot.to_urdf``.
EXPORT_TIP = "tcp"


def export_point_frame(label: str) -> str:
    """Link name ``Robot.to_urdf`` gives kink point ``label``."""
    return f"point_{label}"


def export_case(robot: Robot, name: str, workdir: Path) -> Case:
    """A table without a source model, against Pinocchio's model of its URDF export."""
    case = Case(name, "export", f"{robot.table.source.get('kind', 'table')} table via "
                "Robot.to_urdf", robot)
    to_urdf = getattr(robot, "to_urdf", None)
    if to_urdf is None:
        case.mapping_errors["pinocchio-export"] = "r3kin has no Robot.to_urdf yet"
        return case
    urdf = workdir / f"{name or 'robot'}.urdf"

    def build() -> PinocchioReference:
        to_urdf(urdf)
        model = model_from_urdf(urdf)
        # Every kink point and every named frame must be in the export.
        points = {i: export_point_frame(label) for i, label in enumerate(robot.point_names)}
        frames = {}
        for f in robot.frame_names:
            frames[f] = f if model.existFrame(f, pin.FrameType.BODY) else f"frame_{f}"
        return PinocchioReference(model, robot.joint_names, EXPORT_TIP, frame_names=frames,
                                  point_frames=points, label="pinocchio-export",
                                  mimics=urdf_mimics(urdf.read_text("utf-8")))

    _add(case, "pinocchio-export", build)
    return case


def build_case(spec: str, workdir: Path, *, base_link: str | None = None,
               tip_link: str | None = None, references: tuple[str, ...] | None = None,
               **description: Any) -> Case:
    """The case for ``spec``: a bundled robot name, a table file (.toml) or a URDF, xacro or
    MJCF file (``description``: ``tip_site``, ``packages``, ``xacro_args``, ``name``, see
    :func:`~r3kin_validation.description_cases.description_case`). ``references``: the
    engines to compare with (default Pinocchio, MuJoCo for MJCF)."""
    from . import description_cases as dc

    if spec.lower().endswith((".urdf", ".xml", ".xacro")):
        return dc.description_case(spec, base_link=base_link, tip_link=tip_link,
                                   references=references, **description)
    robot = r3kin.load(spec)
    name = robot.name or Path(spec).stem
    kind = str(robot.table.source.get("kind", ""))
    if kind == "mjcf":
        return dc.mjcf_case(robot, source_file(robot.table.source, robot.path), name, kind,
                            references or ("mujoco",))
    if kind == "urdf" and (references or str(robot.table.source.get("file", "")).endswith(
            ".xacro")):
        return dc.urdf_file_case(robot, source_file(robot.table.source, robot.path), name,
                                 kind, references or ("pinocchio",))
    if kind == "urdf":
        return urdf_case(robot, source_file(robot.table.source, robot.path), name, "urdf")
    case = dh_case(robot, name) if kind == "dh" else export_case(robot, name, workdir)
    if references and "mujoco" in references:
        dc.add_mujoco_to_table_case(case, workdir / f"{name or 'robot'}.urdf")
    return case


def make_workdir() -> tempfile.TemporaryDirectory[str]:
    """A temporary folder for URDF exports (removed by the caller)."""
    return tempfile.TemporaryDirectory(prefix="r3kin-validate-")
