"""Cases for robot description files beyond plain URDF: xacro (expanded, then Pinocchio's
model of the expanded URDF), MJCF (MuJoCo's model of the same file), and a second
reference for URDF (MuJoCo compiling the URDF), plus the check where two references
disagree with each other.

``references`` names the engines to compare with: ``"pinocchio"``, ``"mujoco"`` or both.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from r3kin import Robot
from r3kin.convert.xacro import expand_xacro, is_xacro, parse_package_map, parse_xacro_args
from r3kin.rotation import rotation_distance

from .cases import Case, _add
from .pinocchio_model import MappingError, PinocchioReference
from .results import Array, CheckResult, Thresholds
from .urdf_mimic import add_pinocchio_mimic, urdf_mimics

ENGINES = ("pinocchio", "mujoco")


def parse_references(text: str) -> tuple[str, ...]:
    """``"pinocchio,mujoco"`` -> ``("pinocchio", "mujoco")``; a ValueError names a typo."""
    names = tuple(dict.fromkeys(n.strip().lower() for n in text.split(",") if n.strip()))
    bad = [n for n in names if n not in ENGINES]
    if bad or not names:
        raise ValueError(f"--reference {text!r}: choose among {', '.join(ENGINES)}")
    return names


def urdf_text(path: Path, source: Mapping[str, Any]) -> str:
    """The URDF text of ``path``: the file, or xacro's expansion with the package map and
    arguments a table's ``source`` records."""
    if not is_xacro(path):
        return path.read_text(encoding="utf-8")
    packages = parse_package_map(list(source.get("packages", [])))
    args = parse_xacro_args(list(source.get("xacro_args", [])))
    return expand_xacro(path, packages, args)


def note_check(reference: str, message: str) -> CheckResult:
    """A passing line in the report that says how a reference was built and what it could
    not compare (never a silent skip)."""
    return CheckResult("note", reference, "", np.zeros(1), 0.0, worst_item=message)


def add_urdf_references(case: Case, robot: Robot, path: Path, references: Sequence[str]
                        ) -> None:
    """Pinocchio and/or MuJoCo models of the (expanded) URDF at ``path`` into ``case``."""
    src = robot.table.source
    tip = str(src.get("tip_link", ""))
    text = urdf_text(path, src)
    if "pinocchio" in references:
        label = "pinocchio-xacro" if is_xacro(path) else "pinocchio-urdf"

        def pin_ref() -> PinocchioReference:
            import pinocchio as pin

            return PinocchioReference(pin.buildModelFromXML(text), robot.joint_names, tip,
                                      frame_names=robot.frame_names, label=label,
                                      mimics=urdf_mimics(text))

        _add(case, label, pin_ref)
        add_pinocchio_mimic(case, robot, text, tip)
    if "mujoco" in references:
        _add_mujoco_urdf(case, robot, text, tip, str(path))


def _add_mujoco_urdf(case: Case, robot: Robot, text: str, tip: str, file: str) -> None:
    from .mujoco_model import MujocoReference, missing_bodies, model_from_urdf_text

    label = "mujoco-urdf"
    try:
        model = model_from_urdf_text(text, file)
        chain_links = [tip, *robot.frame_names]
        lost = missing_bodies(model, chain_links)
        if tip in lost:
            raise MappingError(f"MuJoCo's model of the URDF has no body {tip!r} (the tip); "
                               "it fused or discarded it")
        # MuJoCo keeps a <mimic> as an equality constraint, which kinematics does not
        # apply: the URDF's relations are applied to its joints (as for Pinocchio's model)
        ref = MujocoReference(model, robot.joint_names, tip, frame_names=robot.frame_names,
                              label=label, mimics=urdf_mimics(text))
    except Exception as exc:
        case.mapping_errors[label] = f"{type(exc).__name__}: {exc}"
        return
    case.references[label] = ref
    import xml.etree.ElementTree as ET

    links = len(ET.fromstring(text).findall("link"))
    msg = (f"MuJoCo compiled the URDF's {links} links to {model.nbody} bodies, world "
           "included (static bodies kept: fusestatic off)")
    if ref.unmapped_frames:
        msg += ("; frames MuJoCo does not have, not compared: "
                + ", ".join(ref.unmapped_frames))
    case.notes[label] = msg


def mjcf_case(robot: Robot, path: Path, name: str, kind: str,
              references: Sequence[str]) -> Case:
    """A robot converted from an MJCF file, against MuJoCo's model of the same file (and
    Pinocchio's MJCF parser when asked for)."""
    from .mujoco_model import model_from_mjcf

    src = robot.table.source
    site = src.get("tip_site")
    tip = str(site if site else src.get("tip_body", ""))
    case = Case(name, kind, f"{path.name} ({src.get('base_body', '?')} -> {tip})", robot)
    if "mujoco" in references:
        _add(case, "mujoco-mjcf",
             lambda: _mjcf_reference(model_from_mjcf(path), robot, tip, bool(site)))
    if "pinocchio" in references:
        case.mapping_errors["pinocchio-mjcf"] = (
            "Pinocchio is not a reference for MJCF files in r3kin validate (its MJCF parser "
            "covers a subset of the format); use --reference mujoco")
    if case.ik_reference is None:
        case.ik_reference = case.references.get("mujoco-mjcf")  # type: ignore[assignment]
    return case


def _mjcf_reference(model: Any, robot: Robot, tip: str, site: bool) -> Any:
    """MuJoCo's model of the MJCF, with its joint equalities applied (kinematics ignores
    them) as the file states them."""
    from .mujoco_model import MujocoReference, mjcf_mimics

    return MujocoReference(model, robot.joint_names, tip, tip_is_site=site,
                           frame_names=robot.frame_names, label="mujoco-mjcf",
                           mimics=mjcf_mimics(model))


def disagreement_checks(case: Case, q: Array, results: Mapping[str, Any],
                        thresholds: Thresholds) -> list[CheckResult]:
    """Where two references disagree with each other (TCP pose, Jacobian), one check per
    quantity and pair, labelled ``A~B``. ``results``: label -> ReferenceResult at ``q``."""
    out: list[CheckResult] = []
    labels = list(results)
    ptol = thresholds.position_for(case.robot.reach)
    for i, a in enumerate(labels):
        for b in labels[i + 1:]:
            ra, rb = results[a], results[b]
            pair = f"{a}~{b}"
            pos = np.linalg.norm(ra.tcp[:, :3, 3] - rb.tcp[:, :3, 3], axis=-1)
            rot = rotation_distance(ra.tcp[:, :3, :3], rb.tcp[:, :3, :3])
            out.append(_pair_check("tcp_position", pair, "m", pos, q, ptol))
            out.append(_pair_check("tcp_rotation", pair, "rad", rot, q, thresholds.rotation))
            if ra.jacobian is not None and rb.jacobian is not None:
                diff = np.abs(ra.jacobian - rb.jacobian)
                out.append(_pair_check("jacobian", pair, "m|rad",
                                       diff.reshape(diff.shape[0], -1).max(axis=1, initial=0.0),
                                       q, min(ptol, thresholds.rotation)))
    return out


def _pair_check(name: str, pair: str, unit: str, errors: Array, q: Array,
                threshold: float) -> CheckResult:
    s = int(np.argmax(errors)) if errors.size else 0
    return CheckResult(name, pair, unit, errors, threshold,
                       worst_q=q[s].tolist() if q.size else [])


def urdf_file_case(robot: Robot, path: Path, name: str, kind: str,
                   references: Sequence[str]) -> Case:
    """A robot converted from a URDF or xacro file, against the engines in ``references``."""
    src = robot.table.source
    case = Case(name, kind, f"{path.name} ({src.get('base_link', '?')} -> "
                f"{src.get('tip_link', '?')})", robot)
    try:
        add_urdf_references(case, robot, path, references)
    except Exception as exc:  # the xacro no longer expands, the file went away
        case.mapping_errors["urdf"] = f"{type(exc).__name__}: {exc}"
    if case.ik_reference is None and case.references:
        case.ik_reference = next(iter(case.references.values()))  # type: ignore[assignment]
    return case


def description_case(spec: str, *, base_link: str | None = None, tip_link: str | None = None,
                     tip_site: str | None = None,
                     packages: Mapping[str, str] | None = None,
                     xacro_args: Mapping[str, str] | None = None,
                     references: Sequence[str] | None = None, name: str | None = None
                     ) -> Case:
    """The case for a URDF, xacro or MJCF file given on the command line: converted on the
    fly, compared with Pinocchio (URDF/xacro) or MuJoCo (MJCF) unless ``references`` says
    otherwise."""
    from r3kin.convert.formats import description_format, load_description
    from r3kin.convert.xacro import description_stem

    path = Path(spec).resolve()
    fmt = description_format(path)
    robot = load_description(path, base_link, tip_link, tip_site=tip_site, packages=packages,
                             xacro_args=xacro_args, name=name)
    label = name or description_stem(spec)
    if fmt == "mjcf":
        return mjcf_case(robot, path, label, "mjcf-file", references or ("mujoco",))
    return urdf_file_case(robot, path, label, f"{fmt}-file", references or ("pinocchio",))


def add_mujoco_to_table_case(case: Case, export: Path) -> None:
    """``--reference mujoco`` for a table without a source model: MuJoCo compiling the
    table's URDF export (written by :func:`~r3kin_validation.cases.export_case` to
    ``export``); DH tables keep their DH references only. Either way the report says so."""
    from .cases import EXPORT_TIP
    from .mujoco_model import MujocoReference, model_from_urdf

    label = "mujoco-export"
    if case.kind != "export" or not export.is_file():
        case.notes[label] = (f"MuJoCo is not a reference for {case.kind} tables (compared "
                             "with the DH product and Pinocchio's model of the DH rows)")
        return
    _add(case, label, lambda: MujocoReference(model_from_urdf(export), case.robot.joint_names,
                                              EXPORT_TIP, label=label))
    if label in case.references:
        case.notes[label] = ("MuJoCo compiled the table's URDF export; TCP, joints and "
                             "Jacobian compared (named frames only against Pinocchio)")
