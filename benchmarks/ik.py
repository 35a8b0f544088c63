"""IK acceptance sweep (issues 6, 14): r3kin against Pinocchio CLIK and installed peers.

    OPENBLAS_NUM_THREADS=1 python benchmarks/ik.py [--robots ur5,panda,...] [--n 1000]
        [--single 200] [--peer-n 200] [--no-peers] [--peers eaik,...]
        [--strategies numeric,analytic,...]

``iiwa14`` (not bundled) is the KUKA LBR iiwa 14 table of ``tests/redundant_arms.py``,
checked by Pinocchio FK of its own URDF export; a table from another source (DH: PUMA 560)
likewise. For each robot: ``n`` random reachable targets (FK of q uniform within limits,
fixed seed). Every solver's returned q is checked by **Pinocchio FK of the source URDF**
(tip link, body frame): success = position error <= 1e-12 m and orientation error <= 1e-12
rad *and* q within the URDF limits. Printed: success %, within limits %, error
percentiles, time per target (single call median, and a batched call: the best of 3),
solutions per target for ``ik_all`` and whether they contain the generating q (modulo
2 pi), the batched all-candidates time per target, and ratios r3kin / peer measured in the
same process. Peers (optional, skipped when not installed): Pinocchio's CLIK loop (damped
Gauss-Newton with ``pin.log6``, from Python), roboticstoolbox ``ik_LM`` (C++), ikpy, EAIK
(analytic, 6-axis). The machine is shared: read the ratios. Not a test.

Issue 14's numeric acceptance is printed per robot as one line ``ACCEPT numeric``: the
single-target ``Robot.ik(T, strategy="numeric")`` median and p95 in units of one Pinocchio
``forwardKinematics`` + ``updateFramePlacements`` call from Python (goals <= 30x and
<= 150x) and the batched targets/s (goal >= 50 k/s on 2 cores). The unit quoted is the
median Pinocchio call of a block of calls timed right after each IK call (the same
statistic for both, side by side: the shared machine's speed drifts 2x within a run); the
ratio against the best Pinocchio call of separate loops is printed beside it.
Against EAIK the closed-form acceptance (issue 15) is printed: ``ik_all`` / ``ik``
single-call times over EAIK's all-solutions call (with ``analytic``, with no strategy, and
with every solution of the returned ``IKSolutionSet`` built as an ``IKResult``), then the
same calls and EAIK's alternating target by target in one loop (the figure to quote: the
machine's load swings between the separate loops), batched throughputs over EAIK's batched
call (separate best-of loops, then alternated round by round on every target: the batched
figure to quote), and the number of targets whose solution sets differ.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import r3kin
from r3kin.convert.sources import source_path
from r3kin.ik.families.structure import structure as family_structure
from r3kin.ik.limits import wrap_into_limits
from r3kin.rotation import rotation_distance

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from redundant_arms import iiwa14

ROBOTS = ("ur5", "panda", "kinova", "xarm7", "z1", "talos-left-arm", "baxter-left-arm")
TOL = 1e-12
#: Batched calls are timed this many times (r3kin and EAIK alike), the best kept.
BATCH_REPEATS = 3


# ---------------------------------------------------------------------------------------
# Reference: Pinocchio model of the arm's joints (others locked at neutral)
# ---------------------------------------------------------------------------------------


class Reference:
    def __init__(self, rob: r3kin.Robot, urdf: Path | None = None) -> None:
        """Pinocchio of the robot's source URDF, or of ``urdf`` (an export of the table:
        root link ``ccr``, tip link ``tcp``); a table from another source (DH: PUMA 560) is
        measured on its own URDF export, which Pinocchio builds itself."""
        import pinocchio as pin

        self.pin = pin
        src = rob.table.source
        if urdf is not None:
            self.urdf = str(urdf)
            self.base_link, self.tip_link = "ccr", "tcp"
        elif src.get("kind") == "urdf":
            self.urdf = str(source_path(src))
            self.base_link, self.tip_link = src["base_link"], src["tip_link"]
        else:
            import tempfile

            self._tmp = tempfile.TemporaryDirectory()
            self.urdf = str(Path(self._tmp.name) / f"{rob.name or 'robot'}.urdf")
            rob.to_urdf(self.urdf)
            self.base_link, self.tip_link = "ccr", "tcp"
        full = pin.buildModelFromUrdf(self.urdf)
        keep = set(rob.joint_names)
        lock = [full.getJointId(n) for n in list(full.names)[1:] if n not in keep]
        self.model = (pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full)
        self.data = self.model.createData()
        self.tip = self.model.getFrameId(self.tip_link, pin.FrameType.BODY)
        self.jidx = []
        for n in rob.joint_names:
            jm = self.model.joints[self.model.getJointId(n)]
            self.jidx.append((jm.idx_q, jm.nq == 2))

    def config(self, q: np.ndarray) -> np.ndarray:
        out = self.pin.neutral(self.model)
        for j, (i, unb) in enumerate(self.jidx):
            if unb:
                out[i], out[i + 1] = np.cos(q[j]), np.sin(q[j])
            else:
                out[i] = q[j]
        return out

    def angles(self, qp: np.ndarray) -> np.ndarray:
        return np.array([np.arctan2(qp[i + 1], qp[i]) if unb else qp[i]
                         for i, unb in self.jidx])

    def fk(self, q: np.ndarray) -> np.ndarray:
        out = np.empty((q.shape[0], 4, 4))
        for s in range(q.shape[0]):
            self.pin.framesForwardKinematics(self.model, self.data, self.config(q[s]))
            out[s] = self.data.oMf[self.tip].homogeneous
        return out


@dataclass
class Row:
    solver: str
    n: int
    success: float = float("nan")
    inside: float = float("nan")
    perr: tuple[float, ...] = ()
    aerr: tuple[float, ...] = ()
    single_ms: float = float("nan")
    batch_per_s: float = float("nan")
    sols: float = float("nan")
    contains: float = float("nan")
    note: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def verdict(ref: Reference, rob: r3kin.Robot, q: np.ndarray, targets: np.ndarray,
            row: Row) -> None:
    ok_q = np.all(np.isfinite(q), axis=1)
    qq = np.where(ok_q[:, None], q, 0.0)
    pose = ref.fk(qq)
    perr = np.where(ok_q, np.linalg.norm(pose[:, :3, 3] - targets[:, :3, 3], axis=1), np.inf)
    aerr = np.where(ok_q, rotation_distance(pose[:, :3, :3], targets[:, :3, :3]), np.inf)
    inside = rob.within_limits(qq) & ok_q
    row.success = 100.0 * float(np.mean((perr <= TOL) & (aerr <= TOL) & inside))
    row.inside = 100.0 * float(np.mean(inside))
    fin = np.isfinite(perr)
    row.perr = tuple(np.percentile(perr[fin], [50, 99, 100])) if fin.any() else ()
    row.aerr = tuple(np.percentile(aerr[fin], [50, 99, 100])) if fin.any() else ()


def median_time(fn: Callable[[int], Any], idx: range) -> float:
    return call_times(fn, idx)[0]


def call_times(fn: Callable[[int], Any], idx: range) -> tuple[float, float]:
    """(median, 95th percentile) of the wall time of ``fn(i)`` over ``idx``."""
    ts = []
    for i in idx:
        t0 = time.perf_counter()
        fn(i)
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), float(np.percentile(ts, 95))


#: Pinocchio FK calls timed after each single IK call (interleaved unit).
PIN_BLOCK = 10


def call_ratios(fn: Callable[[int], Any], idx: range, ref: Reference
                ) -> tuple[float, float, float]:
    """``fn(i)`` over ``idx``, each call followed by ``PIN_BLOCK`` Pinocchio
    ``forwardKinematics`` + ``updateFramePlacements`` calls timed as one block: the median
    and 95th percentile of the IK times in units of the median Pinocchio call of the same
    loop (one statistic for both, measured side by side: a shared machine's speed drifts
    within a run), and that unit (s)."""
    pin, model, data = ref.pin, ref.model, ref.data
    x = pin.neutral(model)
    ts, us = [], []
    for i in idx:
        t0 = time.perf_counter()
        fn(i)
        t1 = time.perf_counter()
        for _ in range(PIN_BLOCK):
            pin.forwardKinematics(model, data, x)
            pin.updateFramePlacements(model, data)
        us.append((time.perf_counter() - t1) / PIN_BLOCK)
        ts.append(t1 - t0)
    unit = statistics.median(us)
    return statistics.median(ts) / unit, float(np.percentile(ts, 95)) / unit, unit


def pin_fk_call(ref: Reference, calls: int = 5000) -> float:
    """Median-free best estimate (s) of one Pinocchio ``forwardKinematics`` +
    ``updateFramePlacements`` call from Python on the arm's model: the unit of the
    single-target IK ratios (issue 14)."""
    pin, model, data = ref.pin, ref.model, ref.data
    x = pin.neutral(model)
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            pin.forwardKinematics(model, data, x)
            pin.updateFramePlacements(model, data)
        best = min(best, (time.perf_counter() - t0) / calls)
    return best


# ---------------------------------------------------------------------------------------
# Solvers
# ---------------------------------------------------------------------------------------


def r3kin_rows(rob: r3kin.Robot, ref: Reference, targets: np.ndarray, q_true: np.ndarray,
               n_single: int, only: set[str] | None = None) -> list[Row]:
    """r3kin's strategies (numeric, and analytic / redundant where the geometry has a
    closed form; ``only`` a subset): batch over all targets, single calls on the first
    ``n_single``, ``ik_all`` (analytic) on every target."""
    from r3kin.ik.strategies import redundant

    rows = []
    strategies = ["numeric"] + (["analytic"] if family_structure(rob) is not None else []) \
        + (["redundant"] if redundant.reduction(rob) is not None else [])
    strategies = [s for s in strategies if only is None or s in only]
    opts = dict(position_tol=TOL, orientation_tol=TOL)
    for strat in strategies:
        row = Row(f"r3kin {strat}", len(targets))
        rob.ik(targets[:4], strategy=strat, **opts)  # warm-up (seed library, caches)
        rob.ik(targets[:128], strategy=strat, **opts)  # and the batch kernels
        res, best = None, float("inf")
        for _ in range(BATCH_REPEATS):  # best of a few: one batch is one noisy sample
            t0 = time.perf_counter()
            res = rob.ik(targets, strategy=strat, **opts)
            best = min(best, time.perf_counter() - t0)
        assert res is not None
        row.batch_per_s = len(targets) / best
        verdict(ref, rob, res.q, targets, row)
        def one(i: int, s: str = strat) -> Any:
            return rob.ik(targets[i], strategy=s, **opts)

        med, p95 = call_times(one, range(n_single))
        row.single_ms = 1e3 * med
        row.extra["p95_ms"] = 1e3 * p95
        row.extra["interleaved"] = call_ratios(one, range(n_single), ref)
        own = float(np.mean(res.success)) * 100.0
        row.note = f"own verdict {own:.1f}%"
        if strat == "analytic":
            counts, hits, sets = [], [], []
            for i in range(len(targets)):  # every target: the >= 99.9 % criterion
                sols = rob.ik_all(targets[i], strategy="analytic", **opts)
                counts.append(len(sols))
                qs = np.array(sols.q)  # (k, dof): the IKSolutionSet's arrays
                sets.append(qs)
                d = np.where(rob.is_rotary, np.angle(np.exp(1j * (qs - q_true[i]))),
                             qs - q_true[i])
                hits.append(bool(len(qs)) and float(np.min(np.max(np.abs(d), axis=1))) < 1e-6)
            row.sols = float(np.mean(counts))
            row.contains = 100.0 * float(np.mean(hits))
            row.extra["sets"] = sets
            # ik_all with "analytic" and with the defaults (no strategy: what ik_all
            # chooses on this arm), alternating target by target in one loop of calls
            # alone (as EAIK's are timed): the two are measured alike.
            runs: list[tuple[dict[str, Any], list[float]]] = [
                (dict(opts, strategy="analytic"), []), (opts, [])]
            for i in range(n_single):
                for kw, ts in runs if i % 2 else runs[::-1]:
                    t0 = time.perf_counter()
                    rob.ik_all(targets[i], **kw)
                    ts.append(time.perf_counter() - t0)
            row.extra["ik_all_ms"] = 1e3 * statistics.median(runs[0][1])
            row.extra["ik_all_auto_ms"] = 1e3 * statistics.median(runs[1][1])
            row.extra["ik_auto_ms"] = 1e3 * median_time(
                lambda i: rob.ik(targets[i], **opts), range(n_single))
            row.extra["ik_all_auto_strategy"] = str(rob.ik_all(targets[0], **opts).strategy)
            # ik_all and every solution as an IKResult object (what iterating the set costs)
            row.extra["ik_all_items_ms"] = 1e3 * median_time(
                lambda i: list(rob.ik_all(targets[i], strategy="analytic", **opts)),
                range(n_single))
            row.extra["ik_auto_strategy"] = str(rob.ik(targets[0], **opts).strategy)
            # Every solution of every target in one vectorized, FK-checked call.
            best = float("inf")
            for _ in range(BATCH_REPEATS):
                t0 = time.perf_counter()
                rob.ik_all(targets, strategy="analytic", **opts)
                best = min(best, time.perf_counter() - t0)
            row.extra["all_batch_us"] = 1e6 * best / len(targets)
        rows.append(row)
    return rows


def pinocchio_clik(rob: r3kin.Robot, ref: Reference, targets: np.ndarray,
                   n: int) -> Row:
    pin = ref.pin
    model, data, fid = ref.model, ref.data, ref.tip
    row = Row("pinocchio CLIK", n)
    pin.seed(0)

    def solve(i: int) -> np.ndarray:
        odes = pin.SE3(targets[i][:3, :3], targets[i][:3, 3])
        q = pin.randomConfiguration(model)  # within the URDF limits
        for attempt in range(6):
            for _ in range(100):
                pin.framesForwardKinematics(model, data, q)
                imd = data.oMf[fid].actInv(odes)
                err = pin.log(imd).vector
                if np.linalg.norm(err[:3]) < 0.5 * TOL and np.linalg.norm(err[3:]) < 0.5 * TOL:
                    return q
                jac = pin.computeFrameJacobian(model, data, q, fid)
                jac = -pin.Jlog6(imd.inverse()) @ jac
                v = -jac.T @ np.linalg.solve(jac @ jac.T + 1e-12 * np.eye(6), err)
                q = pin.integrate(model, q, v)
            q = pin.randomConfiguration(model) if attempt < 5 else q
        return q

    qs, ts = [], []
    for i in range(n):
        t0 = time.perf_counter()
        qs.append(ref.angles(solve(i)))
        ts.append(time.perf_counter() - t0)
    verdict(ref, rob, np.array(qs), targets[:n], row)
    row.single_ms = 1e3 * statistics.median(ts)
    row.batch_per_s = n / sum(ts)
    row.note = "Gauss-Newton + log6 from a random q within limits, <= 5 restarts, no limits"
    return row


def rtb_ik_lm(rob: r3kin.Robot, ref: Reference, targets: np.ndarray, n: int) -> Row | None:
    try:
        import roboticstoolbox as rtb
    except Exception:
        return None
    row = Row("rtb ik_LM (C++)", n)
    try:
        import re

        from roboticstoolbox.models.URDF.URDFRobot import URDF_file

        def strip(text: str) -> str:  # meshes and transmissions are not kinematics
            return re.sub(r"<(visual|collision|transmission)\b.*?</\1>", "", text,
                          flags=re.S)

        elinks, name, *_ = URDF_file(ref.urdf, patch=strip)
        ets = rtb.Robot(elinks, name=name).ets(start=ref.base_link, end=ref.tip_link)
    except Exception as exc:
        row.note = f"could not load: {type(exc).__name__}: {exc}"[:120]
        return row
    names = [et.jindex for et in ets if et.isjoint]
    if len(names) != rob.dof:
        row.note = f"chain has {len(names)} joints, table {rob.dof}"
        return row
    qs, ts = [], []
    for i in range(n):
        t0 = time.perf_counter()
        sol = ets.ik_LM(targets[i], ilimit=30, slimit=100, tol=1e-13, joint_limits=True)
        ts.append(time.perf_counter() - t0)
        qs.append(np.asarray(sol.q, float))
    verdict(ref, rob, np.array(qs), targets[:n], row)
    row.single_ms = 1e3 * statistics.median(ts)
    row.batch_per_s = n / sum(ts)
    row.note = "tol 1e-13 (its own squared-error measure), joint_limits=True"
    return row


def ikpy_solver(rob: r3kin.Robot, ref: Reference, targets: np.ndarray, n: int) -> Row | None:
    try:
        import warnings

        from ikpy.chain import Chain
    except Exception:
        return None
    row = Row("ikpy", n)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            chain = Chain.from_urdf_file(ref.urdf, base_elements=_urdf_path(ref),
                                         last_link_vector=None)
    except Exception as exc:
        row.note = f"could not load: {type(exc).__name__}: {exc}"[:120]
        return row
    active = [i for i, link in enumerate(chain.links) if link.name in rob.joint_names]
    if len(active) != rob.dof:
        row.note = f"chain has {len(active)} of the {rob.dof} joints"
        return row
    qs, ts, errors = [], [], 0
    for i in range(n):
        t0 = time.perf_counter()
        try:
            sol = np.asarray(chain.inverse_kinematics_frame(targets[i], orientation_mode="all"))
        except ValueError:  # e.g. scipy refusing the bounds of a continuous joint
            errors += 1
            sol = np.full(len(chain.links), np.nan)
        ts.append(time.perf_counter() - t0)
        qs.append(sol[active])
    verdict(ref, rob, np.array(qs), targets[:n], row)
    row.single_ms = 1e3 * statistics.median(ts)
    row.batch_per_s = n / sum(ts)
    row.note = "inverse_kinematics_frame, orientation_mode='all'" + (
        f"; {errors} calls raised" if errors else "")
    return row


def _urdf_path(ref: Reference) -> list[str]:
    """Alternating link and joint names from the base link to the tip link (for ikpy)."""
    import xml.etree.ElementTree as ET

    root = ET.parse(ref.urdf).getroot()
    parent: dict[str, tuple[str, str]] = {}
    for j in root.findall("joint"):
        child, par = j.find("child"), j.find("parent")
        if child is not None and par is not None:
            parent[str(child.get("link"))] = (str(j.get("name")), str(par.get("link")))
    out = [ref.tip_link]
    link = ref.tip_link
    while link != ref.base_link:
        joint, link = parent[link]
        out += [joint, link]
    return out[::-1]


def eaik_solver(rob: r3kin.Robot, ref: Reference, targets: np.ndarray, q_true: np.ndarray,
                n: int) -> Row | None:

    st = family_structure(rob)
    if rob.dof != 6 or st is None:
        return None
    try:
        from eaik.IK_HP import HPRobot
    except Exception:
        return None
    row = Row("EAIK (C++, analytic)", n)
    ch = rob.chain
    from eaik.IK_URDF import UrdfRobot

    # EAIK's own URDF parser first (its q = the URDF's q); its tip frame may differ from
    # the table's by a constant transform B: T_r3kin = T_eaik B.
    try:
        bot: Any = UrdfRobot(ref.urdf)
        probe = np.random.default_rng(1).uniform(-1, 1, (3, 6))
        tips = [np.linalg.inv(bot.fwdKin(p)) @ rob.fk(p) for p in probe]
        same = max(np.abs(t - tips[0]).max() for t in tips) < 1e-9
    except Exception:
        same = False
    if same:
        b_inv = np.linalg.inv(tips[0])
        poses = targets @ b_inv

        def to_q(theta: np.ndarray) -> np.ndarray:
            return np.asarray(theta, float)
        row.note = "UrdfRobot; "
    else:
        # The same geometry as r3kin's closed form: home axes and axis-point offsets.
        pts = np.vstack([ch.base, st.o, st.m[:3, 3]])
        hh = np.where(np.abs(st.h) < 1e-9, 0.0, st.h)
        hh /= np.linalg.norm(hh, axis=1, keepdims=True)
        # EAIK 1.2.2 returns wrong solutions when a parallel axis points the other way
        # (tests/test_families.py): same-sense axes, R(-h, -t) = R(h, t).
        flip = np.ones(6)
        for j in range(1, 6):
            for k in range(j):
                if np.linalg.norm(np.cross(hh[k], hh[j])) < 1e-9:
                    flip[j] = flip[k] * np.sign(hh[k] @ hh[j])
        bot = HPRobot(hh * flip[:, None], np.diff(pts, axis=0))
        poses = targets.copy()
        poses[:, :3, :3] = targets[:, :3, :3] @ st.m[:3, :3].T

        def to_q(theta: np.ndarray) -> np.ndarray:
            return np.asarray((flip * theta - ch.offset) * ch.sign, float)
        row.note = "HPRobot from the NVO axes (same-sense parallel axes); "

    qs, ts, counts, hits = [], [], [], []
    lo, hi = rob.limits[:, 0], rob.limits[:, 1]
    for i in range(n):
        sol = bot.IK(poses[i])
        cand = [to_q(np.asarray(qq)) for qq, ls in zip(sol.Q, sol.is_LS) if not ls]
        counts.append(len(cand))
        row.extra.setdefault("sets", []).append(np.array(cand).reshape(-1, 6))
        best = None
        for c in cand:
            c = wrap_into_limits(c, rob)
            if np.all((c >= lo) & (c <= hi)):
                best = c
                break
        qs.append(best if best is not None else np.full(rob.dof, np.nan))
        cq = np.array(cand).reshape(-1, 6)
        d = np.angle(np.exp(1j * (cq - q_true[i])))
        hits.append(bool(len(cq)) and float(np.min(np.max(np.abs(d), axis=1))) < 1e-6)
    verdict(ref, rob, np.array(qs), targets[:n], row)
    for i in range(n):  # the calls alone (as r3kin's ik_all is timed)
        t0 = time.perf_counter()
        bot.IK(poses[i])
        ts.append(time.perf_counter() - t0)
    row.single_ms = 1e3 * statistics.median(ts)
    best = float("inf")
    for _ in range(BATCH_REPEATS):
        t0 = time.perf_counter()
        bot.IK_batched(poses[:n], num_worker_threads=2)
        best = min(best, time.perf_counter() - t0)
    row.batch_per_s = n / best
    row.sols = float(np.mean(counts))
    row.contains = 100.0 * float(np.mean(hits))
    row.note += "all solutions (time = ik_all); verdict on the first within limits"
    row.extra["call"] = lambda i: bot.IK(poses[i])  # for the interleaved timing
    row.extra["batch_call"] = lambda: bot.IK_batched(poses, num_worker_threads=2)
    return row


# ---------------------------------------------------------------------------------------


def differing_sets(mine: list[np.ndarray], theirs: list[np.ndarray],
                   rotary: np.ndarray) -> int:
    """Targets whose solution sets differ (each ``(k, dof)``; modulo 2 pi on rotary joints,
    duplicates within 1e-6 rad merged, as tests/test_families.py compares them)."""
    def dist(a: np.ndarray, b: np.ndarray) -> float:
        d = a - b
        return float(np.max(np.abs(np.where(rotary, np.angle(np.exp(1j * d)), d))))

    def uniq(a: np.ndarray) -> list[np.ndarray]:
        out: list[np.ndarray] = []
        for x in a:
            if all(dist(x, y) > 1e-6 for y in out):
                out.append(x)
        return out
    bad = 0
    for a, b in zip(mine, theirs):
        ua, ub = uniq(a), uniq(b)
        bad += not (len(ua) == len(ub) and all(min(dist(x, y) for y in ub) < 1e-6
                                               for x in ua))
    return bad


def interleaved(rob: r3kin.Robot, eaik: Callable[[int], Any], targets: np.ndarray,
                n: int) -> dict[str, float]:
    """Median single-call times (s) of EAIK's all-solutions call ``eaik(i)`` and of
    r3kin's ``ik_all`` / ``ik`` calls on the first ``n`` targets, all taken target by
    target in one loop (in a random order per target): what the machine's load does to
    one it does to all."""
    opts: dict[str, Any] = dict(position_tol=TOL, orientation_tol=TOL)
    an = dict(opts, strategy="analytic")
    calls: list[tuple[str, Callable[[int], Any]]] = [
        ("EAIK", eaik),
        ("ik_all analytic", lambda i: rob.ik_all(targets[i], **an)),
        ("ik_all no strategy", lambda i: rob.ik_all(targets[i], **opts)),
        ("ik analytic", lambda i: rob.ik(targets[i], **an)),
        ("ik no strategy", lambda i: rob.ik(targets[i], **opts)),
    ]
    return {k: statistics.median(v) for k, v in alternated(calls, range(n)).items()}


def alternated(calls: list[tuple[str, Callable[[int], Any]]], rounds: Any
               ) -> dict[str, list[float]]:
    """Per call, its times (s) of ``f(i)`` for each ``i`` of ``rounds``, the calls taken one
    after the other in a fresh random order per round: a call right after EAIK's finds the
    caches cold (~+30 % measured), and a fixed cyclic order would always put the same one
    there."""
    ts: dict[str, list[float]] = {k: [] for k, _ in calls}
    rng = np.random.default_rng(0)
    for i in rounds:
        for c in rng.permutation(len(calls)).tolist():
            k, f = calls[c]
            t0 = time.perf_counter()
            f(i)
            ts[k].append(time.perf_counter() - t0)
    return ts


#: Rounds of :func:`interleaved_batches`.
BATCH_ROUNDS = 9


def interleaved_batches(rob: r3kin.Robot, eaik: Callable[[], Any], targets: np.ndarray
                        ) -> dict[str, float]:
    """Median throughputs (targets/s) of EAIK's batched call ``eaik()`` and of r3kin's
    batched ``ik_all`` / ``ik`` (analytic) on ``targets``, the three taken one after the
    other in each of :data:`BATCH_ROUNDS` rounds (a random order per round): the batched
    figure to quote on a shared machine, where the separate best-of loops above meet
    different loads."""
    an: dict[str, Any] = dict(position_tol=TOL, orientation_tol=TOL, strategy="analytic")
    calls: list[tuple[str, Callable[[int], Any]]] = [
        ("EAIK", lambda _: eaik()), ("ik_all", lambda _: rob.ik_all(targets, **an)),
        ("ik", lambda _: rob.ik(targets, **an))]
    ts = alternated(calls, range(BATCH_ROUNDS))
    return {k: len(targets) / statistics.median(v) for k, v in ts.items()}


def eaik_ratios(rows: list[Row], peer: Row, rob: r3kin.Robot, targets: np.ndarray) -> None:
    """The closed-form acceptance (issue 15) against EAIK, same run: single-call times of
    ``ik_all`` and ``ik`` over EAIK's all-solutions call (from the rows, then
    :func:`interleaved`), batched throughputs over its batched call, and the targets
    whose solution sets differ."""
    mine = next((r for r in rows if r.solver == "r3kin analytic"), None)
    if mine is None or "ik_all_ms" not in mine.extra:
        return
    e = peer.single_ms
    print(f"    vs EAIK ik_all (same run): ik_all single {mine.extra['ik_all_ms'] / e:.2f}x "
          f"(no strategy: {mine.extra['ik_all_auto_ms'] / e:.2f}x, "
          f"{mine.extra['ik_all_auto_strategy']}; with every IKResult built "
          f"{mine.extra['ik_all_items_ms'] / e:.2f}x); ik single (analytic) "
          f"{mine.single_ms / e:.2f}x (no strategy: {mine.extra['ik_auto_ms'] / e:.2f}x, "
          f"{mine.extra['ik_auto_strategy']}); batched throughput ik "
          f"{mine.batch_per_s / peer.batch_per_s:.2f}x, ik_all "
          f"{1e6 / mine.extra['all_batch_us'] / peer.batch_per_s:.2f}x", flush=True)
    inter = interleaved(rob, peer.extra["call"], targets, len(peer.extra.get("sets", [])))
    e = inter.pop("EAIK")
    print("    interleaved with EAIK's call, target by target (medians; EAIK "
          f"{e * 1e6:.1f} us): " + ", ".join(f"{k} {v / e:.2f}x" for k, v in inter.items()),
          flush=True)
    rates = interleaved_batches(rob, peer.extra["batch_call"], targets)
    e = rates.pop("EAIK")
    print(f"    interleaved with EAIK's two-thread batch ({len(targets)} targets, "
          f"{BATCH_ROUNDS} rounds, median throughputs; EAIK {e:.0f}/s): "
          + ", ".join(f"{k} {v / e:.2f}x" for k, v in rates.items()), flush=True)
    theirs = peer.extra.get("sets", [])
    m = len(theirs)
    bad = differing_sets(mine.extra["sets"][:m], theirs, np.asarray(rob.is_rotary))
    print(f"    solution sets: {bad} of {m} targets differ from EAIK's", flush=True)


def fmt(row: Row) -> str:
    def p(v: tuple[float, ...]) -> str:
        return "/".join(f"{x:.1e}" for x in v) if v else "-"
    sols = "" if np.isnan(row.sols) else f" sols {row.sols:.2f} gen {row.contains:.1f}%"
    allms = f" ik_all {row.extra['ik_all_ms']:.3f} ms" if "ik_all_ms" in row.extra else ""
    if "all_batch_us" in row.extra:
        allms += f" (batched {row.extra['all_batch_us']:.1f} us/target)"
    return (f"  {row.solver:<22} n={row.n:<5} ok {row.success:6.2f}%  in-limits "
            f"{row.inside:6.2f}%  pos p50/99/max {p(row.perr)} m  rot {p(row.aerr)} rad  "
            f"single {row.single_ms:8.3f} ms  batch {row.batch_per_s:9.0f}/s{sols}{allms}"
            f"  [{row.note}]")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--n", type=int, default=1000, help="targets per robot (r3kin batch)")
    ap.add_argument("--single", type=int, default=200, help="targets timed one by one")
    ap.add_argument("--peer-n", type=int, default=200, help="targets for the Python peers")
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--peers", default="pinocchio,rtb,eaik,ikpy",
                    help="comma list of the peers to run")
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--strategies", default="",
                    help="comma-separated subset of numeric,analytic,redundant (default all)")
    args = ap.parse_args(argv)
    only = set(args.strategies.split(",")) if args.strategies else None
    tmp = tempfile.TemporaryDirectory()
    for name in args.robots.split(","):
        if name == "iiwa14":
            rob = iiwa14()
            urdf = Path(tmp.name) / "iiwa14.urdf"
            rob.to_urdf(urdf)
            ref = Reference(rob, urdf)
        else:
            rob = r3kin.load(name)
            ref = Reference(rob)
        lo = np.where(np.isfinite(rob.limits[:, 0]), rob.limits[:, 0], -np.pi)
        hi = np.where(np.isfinite(rob.limits[:, 1]), rob.limits[:, 1], np.pi)
        q = np.random.default_rng(args.seed).uniform(lo, hi, size=(args.n, rob.dof))
        targets = ref.fk(q)  # the reference's FK defines the targets
        print(f"{name}: {rob.dof} joints, {args.n} targets (seed {args.seed})", flush=True)
        unit_before = pin_fk_call(ref)
        rows = r3kin_rows(rob, ref, targets, q, min(args.single, args.n), only)
        # the unit: the quicker of two measurements around the r3kin timings (a shared
        # machine's load changes during a run)
        unit = min(unit_before, pin_fk_call(ref))
        for r in rows:
            print(fmt(r), flush=True)
            if "p95_ms" in r.extra:
                im, ip, iu = r.extra["interleaved"]
                print(f"    single median {1e-3 * r.single_ms / unit:.1f}x, p95 "
                      f"{1e-3 * r.extra['p95_ms'] / unit:.1f}x the best Pinocchio FK call "
                      f"({unit * 1e6:.2f} us, same run); interleaved with Pinocchio calls: "
                      f"median {im:.1f}x, p95 {ip:.1f}x its median call ({iu * 1e6:.2f} us)",
                      flush=True)
            if r.solver == "r3kin numeric":
                im, ip, _ = r.extra["interleaved"]
                print(f"  ACCEPT numeric {name}: single median {im:.1f}x (goal <= 30x), "
                      f"p95 {ip:.1f}x (goal <= 150x) interleaved (against the best "
                      f"Pinocchio call: {1e-3 * r.single_ms / unit:.1f}x / "
                      f"{1e-3 * r.extra['p95_ms'] / unit:.1f}x), batched "
                      f"{r.batch_per_s:.0f} targets/s (goal >= 50000), success "
                      f"{r.success:.2f}% at {TOL:g}, in limits {r.inside:.2f}%", flush=True)
        if args.no_peers:
            continue
        m = min(args.peer_n, args.n)
        which = set(args.peers.split(","))
        peers: list[Row | None] = []
        if "pinocchio" in which:
            peers.append(pinocchio_clik(rob, ref, targets, m))
        if "rtb" in which:
            peers.append(rtb_ik_lm(rob, ref, targets, m))
        if "eaik" in which:
            peers.append(eaik_solver(rob, ref, targets, q, m))
        if "ikpy" in which:
            peers.append(ikpy_solver(rob, ref, targets, min(m, 50)))
        best = min(rows, key=lambda r: r.single_ms)
        for peer in peers:
            if peer is None:
                continue
            print(fmt(peer), flush=True)
            if peer.solver.startswith("EAIK"):
                eaik_ratios(rows, peer, rob, targets)
            if not np.isnan(peer.single_ms):
                fast = max(rows, key=lambda r: r.batch_per_s)
                print(f"    ratio vs {peer.solver}: single-call time r3kin "
                      f"{best.solver.split()[-1]}/peer = "
                      f"{best.single_ms / peer.single_ms:.2f}; throughput r3kin "
                      f"{fast.solver.split()[-1]} batched / peer = "
                      f"{fast.batch_per_s / peer.batch_per_s:.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
