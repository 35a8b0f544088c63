"""The verdicts of inverse kinematics (no solver code here): :class:`IKResult` (one solve),
:class:`IKSolutionSet` (every solution of one target) and :class:`IKSolutions` (every
solution of a batch)."""

from __future__ import annotations

import dataclasses
import operator
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from itertools import repeat
from types import MappingProxyType
from typing import Any, overload

import numpy as np
from numpy.typing import NDArray

from .names import Status

Array = NDArray[np.float64]


@dataclass(frozen=True)
class IKResult:
    """Outcome of :meth:`Robot.ik`, checked by forward kinematics after the last step.

    For one target the fields are scalars and ``q`` is ``(dof,)``; for a batch of ``N``
    targets they are arrays of shape ``(N,)`` and ``q`` is ``(N, dof)``.

    q : joint values (SI, the source's own convention): the solution, or the closest found.
    success : position and orientation errors within tolerance *and* ``q`` within limits.
    position_error : ``|p(q) - p_target|`` in metres.
    orientation_error : angle of ``R(q)^T R_target`` in radians (0 for position-only targets).
    iterations : solver iterations (0 for closed-form solutions).
    strategy : the solver that actually produced ``q`` (a
        :class:`~r3kin.ik.names.StrategyName`, equal to its string). When the requested
        strategy handed the target to another solver (e.g. analytic's numeric fallback),
        ``strategy`` names that solver and ``info["requested"]`` the one asked for. A batch
        solved by several solvers: ``"mixed"``, per target in ``info["strategy"]`` (every
        batch carries that list). ``"none"``: no solver ran (empty batch, no joints).
    reason : human-readable explanation, e.g. ``"converged"`` or ``"target out of reach"``.
    within_limits : ``q`` inside the joint limits.
    info : solver-specific extras (silhouette label, restarts, ...).
    """

    q: Array
    success: Any
    position_error: Any
    orientation_error: Any
    iterations: Any
    strategy: str
    reason: Any
    within_limits: Any
    info: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return bool(np.all(self.success))

    @property
    def status(self) -> Any:
        """:class:`~r3kin.ik.names.Status` of the verdict (a list of them for a batch):
        ``solved``, ``outside-limits`` or ``above-tolerance``."""
        def one(ok: Any, inside: Any) -> Status:
            if ok:
                return Status.SOLVED
            return Status.ABOVE_TOLERANCE if inside else Status.OUTSIDE_LIMITS
        if np.ndim(self.success) == 0:
            return one(self.success, self.within_limits)
        return [one(o, i) for o, i in zip(np.asarray(self.success).tolist(),
                                          np.asarray(self.within_limits).tolist())]


@dataclass(frozen=True)
class IKSolutions:
    """Every solution of ``N`` targets at once (:meth:`Robot.ik_all` on ``(N, 4, 4)``),
    checked by forward kinematics like :class:`IKResult`.

    The solutions sit in ``S`` fixed slots, one per silhouette (``S = 8`` for the closed
    forms, slot ``k`` labelled ``labels[k]``); slots without a solution are masked.

    q : ``(N, S, dof)`` joint values of each slot (meaningful where ``valid``).
    valid : ``(N, S)`` the slot holds a solution: its branch had an exact root, the FK
        errors of ``q`` are within tolerance, and no earlier slot holds the same solution
        (duplicates, where branches merge at singular targets, are masked).
    within_limits : ``(N, S)`` ``q`` inside the joint limits.
    success : ``(N, S)`` ``valid & within_limits`` (what :class:`IKResult` calls success).
    position_error, orientation_error : ``(N, S)`` FK-measured errors (m, rad) of ``q``.
    labels : ``(S,)`` silhouette of each slot, e.g. ``"shoulder=+ elbow=- wrist=+"``.
    branch : ``(S, 3)`` the signs of each slot's roots (shoulder, elbow, wrist).
    strategy : the strategy that produced the solutions.
    info : solver-specific extras (``"structure"``).
    """

    q: Array
    valid: Any
    within_limits: Any
    success: Any
    position_error: Array
    orientation_error: Array
    labels: tuple[str, ...]
    branch: Any
    strategy: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def count(self) -> Any:
        """``(N,)`` number of distinct solutions per target (``valid`` slots)."""
        return np.sum(self.valid, axis=1)

    def solutions(self, i: int) -> list[tuple[str, Array]]:
        """The ``(label, q)`` of target ``i``'s valid slots, in slot order."""
        return [(self.labels[k], self.q[i, k]) for k in np.flatnonzero(self.valid[i])]

    def solution_set(self, i: int) -> IKSolutionSet:
        """Target ``i``'s valid slots as an :class:`IKSolutionSet`, in slot order: the
        batch's labels, ``reasons`` ``"converged"`` (or :data:`CONVERGED_OUTSIDE_LIMITS`),
        ``iterations`` 0, and each solution's ``info`` its ``"silhouette"``, ``"branch"``
        (when the batch has ``branch``) and this batch's ``info``. For ``analytic`` that is
        what :meth:`Robot.ik_all` of target ``i`` alone returns (``q`` to rounding)."""
        i = operator.index(i)
        k = np.flatnonzero(self.valid[i])
        inside = np.asarray(self.within_limits[i, k], dtype=bool)
        return IKSolutionSet(
            self.q[i, k], np.asarray(self.success[i, k], dtype=bool), inside,
            self.position_error[i, k], self.orientation_error[i, k],
            labels=tuple(self.labels[j] for j in k.tolist()), strategy=self.strategy,
            info=self.info, branch=None if self.branch is None else np.asarray(self.branch)[k])


#: The verdict's reason of a converged solution outside the joint limits.
CONVERGED_OUTSIDE_LIMITS = "converged; solution outside joint limits"


def converged_reasons(inside: Sequence[bool]) -> tuple[str, ...]:
    """The verdict's reasons of converged solutions, one per entry of ``inside`` (within
    the joint limits or not)."""
    return tuple("converged" if x else CONVERGED_OUTSIDE_LIMITS for x in inside)


class _Rows:
    """``q`` / ``position_error`` / ``orientation_error`` of a set of
    :meth:`IKSolutionSet.of_rows`: on first access all three, as read-only views of the
    solver's rows, go into the instance dict (where later look-ups find them first: a
    non-data descriptor)."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, obj: None, cls: type | None = None) -> _Rows: ...

    @overload
    def __get__(self, obj: IKSolutionSet, cls: type | None = None) -> Array: ...

    def __get__(self, obj: IKSolutionSet | None, cls: type | None = None) -> Any:
        if obj is None:
            return self
        d = obj.__dict__
        out = d["_out"]
        k, dof = d["_rows"]
        out.setflags(write=False)  # it owns its data: its views cannot be made writeable
        d["q"] = out[:k, :dof]
        d["position_error"] = out[:k, dof]
        d["orientation_error"] = out[:k, dof + 1]
        return d[self.name]


class IKSolutionSet(Sequence[IKResult]):
    """Every distinct solution of one target (:meth:`Robot.ik_all` on a ``(4, 4)`` pose),
    held as arrays; an immutable sequence of :class:`IKResult`, one per solution.

    With ``k`` solutions (``k = 0`` when none is found; solutions outside the joint limits
    are kept with ``success=False``), in the strategy's order (branch order for the closed
    forms):

    q : ``(k, dof)`` joint values (SI, the source's convention).
    success : ``(k,)`` FK errors within the tolerances *and* ``q`` within the limits.
    within_limits : ``(k,)`` ``q`` inside the joint limits.
    position_error, orientation_error : ``(k,)`` FK-measured errors (m, rad) of ``q``.
    iterations : ``(k,)`` solver iterations (0 for closed-form solutions).
    labels : ``k`` silhouettes, e.g. ``"shoulder=+ elbow=- wrist=+"``
        (``info["silhouette"]`` of each solution; ``""`` where the strategy names none).
    reasons : ``k`` reasons, e.g. ``"converged"``.
    branch : ``(k, 3)`` root signs (shoulder, elbow, wrist) of the closed forms, or None.
    strategy : the solver that produced the solutions (``"none"`` for a table without
        joints).
    info : read-only extras every solution shares (e.g. ``"structure"``).

    The arrays are read-only and attributes cannot be set. ``sols[i]`` (negative ``i``
    counts from the end; ``IndexError`` past either end) and iteration build the
    :class:`IKResult` of a solution on demand, its ``q`` a fresh copy and its fields
    Python scalars, its ``info`` the solution's own (``"silhouette"``, ``"branch"``, and
    the shared ``info``); a slice is again an :class:`IKSolutionSet`. ``len``, ``bool``
    (False when empty), ``in``, ``index``, ``count`` and ``reversed`` behave as for a
    tuple.

    Equality: a set equals another set, a ``list`` or a ``tuple`` of the same length whose
    items are equal solutions in the same order, field by field (``q`` exactly), so
    ``sols == []`` holds for no solution and ``list(sols) == sols``. Sets are unhashable,
    like lists. The ``repr`` names the strategy and lists one line per solution (label,
    success, errors, ``q``).
    """

    # q and the errors: in the instance dict, or (a set of :meth:`of_rows`) views of the
    # solver's rows made on first access (:class:`_Rows`)
    q = _Rows()
    success: NDArray[np.bool_]
    within_limits: NDArray[np.bool_]
    position_error = _Rows()
    orientation_error = _Rows()
    iterations: NDArray[np.int64]
    labels: tuple[str, ...]
    reasons: tuple[str, ...]
    branch: NDArray[np.int64] | None
    strategy: str
    info: Mapping[str, Any]
    _item_info: tuple[dict[str, Any], ...]  # each solution's info, copied per IKResult

    def __init__(self, q: Any, success: Any, within_limits: Any, position_error: Any,
                 orientation_error: Any, *, labels: Sequence[str], strategy: str,
                 iterations: Any = None, reasons: Sequence[str] | None = None,
                 info: Mapping[str, Any] | None = None, branch: Any = None,
                 item_info: Sequence[Mapping[str, Any]] | None = None) -> None:
        """The arrays are copied (read-only); ``q`` ``(k, dof)``, the others ``(k,)``
        (``iterations`` default 0, ``reasons`` default ``"converged"`` / outside the
        limits by ``within_limits``). ``item_info``: each solution's own ``info``
        (default: its label, branch and the shared ``info``)."""
        qa = np.array(q, dtype=float)
        if qa.ndim != 2:
            raise ValueError(f"Expected `q` of shape (k, dof), got {qa.shape}")
        k = qa.shape[0]
        ok, inside = (np.array(x, dtype=bool).reshape(-1) for x in (success, within_limits))
        pe, ae = (np.array(x, dtype=float).reshape(-1) for x in (position_error,
                                                                  orientation_error))
        it = np.zeros(k, dtype=np.int64) if iterations is None else \
            np.array(iterations, dtype=np.int64).reshape(-1)
        labs = tuple(str(x) for x in labels)
        why = converged_reasons(inside.tolist()) if reasons is None else \
            tuple(str(x) for x in reasons)
        br = None if branch is None else np.array(branch, dtype=np.int64).reshape(k, -1)
        shared = {} if info is None else dict(info)
        if item_info is not None:
            own = tuple(dict(x) for x in item_info)
        elif br is not None and br.shape[1:] == (3,):
            own = tuple({"silhouette": lab, "branch": tuple(b), **shared}
                        for lab, b in zip(labs, br.tolist()))
        else:
            own = tuple({"silhouette": lab, **shared} for lab in labs)
        for name, n in (("success", ok.size), ("within_limits", inside.size),
                        ("position_error", pe.size), ("orientation_error", ae.size),
                        ("iterations", it.size), ("labels", len(labs)),
                        ("reasons", len(why)), ("item_info", len(own))):
            if n != k:
                raise ValueError(f"Expected {k} entries in `{name}` (one per row of `q`), "
                                 f"got {n}")
        self._init(_locked(qa), _locked(pe), _locked(ae), self.fields(
            _locked(ok), _locked(inside), _locked(it), labs, why,
            None if br is None else _locked(br), strategy, MappingProxyType(shared), own))

    @staticmethod
    def fields(success: Any, within_limits: Any, iterations: Any, labels: tuple[str, ...],
               reasons: tuple[str, ...], branch: Any, strategy: str, info: Mapping[str, Any],
               item_info: tuple[dict[str, Any], ...], dof: int | None = None
               ) -> dict[str, Any]:
        """The fields of a set besides ``q`` and the errors, as :meth:`wrap` takes them
        (built once for the many sets that share them); with ``dof``: as :meth:`of_rows`
        takes them."""
        d = dict(success=success, within_limits=within_limits, iterations=iterations,
                 labels=labels, reasons=reasons, branch=branch, strategy=strategy,
                 info=info, _item_info=item_info)
        if dof is not None:
            d["_rows"] = (len(labels), dof)
        return d

    def _init(self, q: Array, pe: Array, ae: Array, fields: dict[str, Any]) -> None:
        # updates of the instance dict, past the immutable __setattr__ (an update from a
        # ready dict ~0.2 us; keyword arguments or object.__setattr__ per field cost more)
        d = self.__dict__
        d.update(fields)
        d["q"] = q
        d["position_error"] = pe
        d["orientation_error"] = ae

    @classmethod
    def wrap(cls, q: Array, position_error: Array, orientation_error: Array,
             fields: dict[str, Any]) -> IKSolutionSet:
        """A set around arrays a solver built, without copies or checks (the fast path of
        one target): the arrays must be read-only already (e.g. views of an array whose
        writeable flag the solver cleared) with the shapes and dtypes of the fields
        (``q`` float ``(k, dof)``, the errors ``(k,)``), ``fields`` the others by
        :meth:`fields` (``success`` / ``within_limits`` bool, ``iterations`` int64,
        ``branch`` int64 ``(k, 3)`` or None, read-only; ``info`` a read-only mapping
        (:class:`types.MappingProxyType`), ``item_info`` each solution's ``info``: the set
        hands out copies, never these dicts)."""
        self = object.__new__(cls)
        self._init(q, position_error, orientation_error, fields)
        return self

    @classmethod
    def of_rows(cls, rows: Array, fields: dict[str, Any]) -> IKSolutionSet:
        """A set around a solver's output ``rows`` ``(S, dof + 2)``, float, of which the
        first ``k`` hold the solutions' ``q`` and their two errors, without copies or
        checks (the fast path of one target): ``fields`` by :meth:`fields` with ``dof``.
        ``q`` and the errors are views of ``rows`` made on first access, when the set
        also clears ``rows``' writeable flag: the set takes ``rows`` over (no one else may
        hold it)."""
        self = _new(cls)
        d = fields.copy()
        d["_out"] = rows
        _set(self, "__dict__", d)  # the instance dict given whole (as in new_result)
        return self

    @classmethod
    def from_results(cls, results: Sequence[IKResult], *, dof: int,
                     strategy: str) -> IKSolutionSet:
        """The set of one-target :class:`IKResult` s (all of ``strategy``): indexing it
        gives results equal to them, field by field."""
        if any(r.strategy != strategy for r in results):
            raise ValueError(f"Expected every result to come from {strategy!r}, got "
                             f"{sorted({str(r.strategy) for r in results})}")
        infos = tuple(r.info for r in results)
        q = np.array([r.q for r in results], dtype=float).reshape(len(results), dof)
        br = [i.get("branch") for i in infos]
        branch = np.array(br, dtype=np.int64) if results and all(
            isinstance(b, tuple) and len(b) == 3 for b in br) else None
        shared = {k: v for k, v in infos[0].items() if k not in ("silhouette", "branch")
                  and all(k in i and _same(i[k], v) for i in infos[1:])} if infos else {}
        return cls(q, [r.success for r in results], [r.within_limits for r in results],
                   [r.position_error for r in results], [r.orientation_error for r in results],
                   labels=[str(i.get("silhouette", "")) for i in infos], strategy=strategy,
                   iterations=[r.iterations for r in results],
                   reasons=[str(r.reason) for r in results], info=shared, branch=branch,
                   item_info=infos)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"IKSolutionSet is immutable: cannot set {name!r}")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"IKSolutionSet is immutable: cannot delete {name!r}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.q, self.success, self.within_limits, self.position_error,
                           self.orientation_error, self.labels, self.strategy,
                           self.iterations, self.reasons, dict(self.info), self.branch,
                           self._item_info))

    def __len__(self) -> int:
        return len(self.labels)

    def __bool__(self) -> bool:
        return len(self.labels) > 0

    @overload
    def __getitem__(self, i: int) -> IKResult: ...

    @overload
    def __getitem__(self, i: slice) -> IKSolutionSet: ...

    def __getitem__(self, i: int | slice) -> IKResult | IKSolutionSet:
        if isinstance(i, slice):
            rows = range(len(self))[i]
            k = np.arange(rows.start, rows.stop, rows.step, dtype=np.intp)
            own = self._item_info
            return IKSolutionSet.wrap(
                _locked(self.q[k]), _locked(self.position_error[k]),
                _locked(self.orientation_error[k]), self.fields(
                    _locked(self.success[k]), _locked(self.within_limits[k]),
                    _locked(self.iterations[k]), tuple(self.labels[j] for j in rows),
                    tuple(self.reasons[j] for j in rows),
                    None if self.branch is None else _locked(self.branch[k]),
                    self.strategy, self.info, tuple(own[j] for j in rows)))
        n = len(self)
        j = operator.index(i)
        if not -n <= j < n:
            raise IndexError(f"solution index {j} out of range for {n} solution"
                             f"{'' if n == 1 else 's'}")
        j %= n
        return new_result(self.q[j].copy(), bool(self.success[j]),
                          float(self.position_error[j]), float(self.orientation_error[j]),
                          int(self.iterations[j]), self.strategy, self.reasons[j],
                          bool(self.within_limits[j]), self._item_info[j].copy())

    def __iter__(self) -> Iterator[IKResult]:
        strategy = self.strategy
        return map(new_result, np.array(self.q),  # one writeable copy, a row per result
                   self.success.tolist(), self.position_error.tolist(),
                   self.orientation_error.tolist(), self.iterations.tolist(),
                   repeat(strategy), self.reasons, self.within_limits.tolist(),
                   [i.copy() for i in self._item_info])

    def __contains__(self, value: object) -> bool:
        return any(_same_result(r, value) for r in self)

    def index(self, value: Any, start: int = 0, stop: int | None = None) -> int:
        """The first position of a solution equal to ``value`` (``ValueError`` if none)."""
        for j in range(len(self))[start:stop]:
            if _same_result(self[j], value):
                return j
        raise ValueError("solution not in the set")

    def count(self, value: Any) -> int:
        """How many solutions equal ``value``."""
        return sum(_same_result(r, value) for r in self)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, IKSolutionSet | list | tuple):
            return NotImplemented
        return len(self) == len(other) and all(
            _same_result(a, b) for a, b in zip(self, other))

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        n = len(self)
        head = (f"IKSolutionSet({n} solution{'' if n == 1 else 's'} by "
                f"{str(self.strategy)!r}, {int(self.success.sum())} successful")
        if n == 0:
            return head + ")"
        lines = [
            f"  {j}: {lab!r} success={bool(ok)} error={pe:.2g} m / {ae:.2g} rad "
            f"q={np.array2string(q, precision=4, separator=', ')}"
            for j, (lab, ok, pe, ae, q) in enumerate(zip(
                self.labels, self.success, self.position_error, self.orientation_error,
                self.q))]
        return head + ":\n" + "\n".join(lines) + ")"


def new_result(q: Array, ok: bool, pe: float, ae: float, iterations: int, strategy: str,
               reason: str, inside: bool, info: dict[str, Any]) -> IKResult:
    """``IKResult(...)`` of one target (``info`` taken as given, not copied), built without
    the frozen dataclass's per-field ``object.__setattr__`` (~2 us): the same fields, in
    declaration order. The one builder of the quick paths' and the sets' results."""
    res = _new(IKResult)
    # the instance dict given whole (half the time of an update from keywords)
    _set(res, "__dict__", {"q": q, "success": ok, "position_error": pe,
                           "orientation_error": ae, "iterations": iterations,
                           "strategy": strategy, "reason": reason, "within_limits": inside,
                           "info": info})
    return res


_new = object.__new__
_set = object.__setattr__


def _rebuild(q: Array, success: Any, within_limits: Any, position_error: Array,
             orientation_error: Array, labels: tuple[str, ...], strategy: str,
             iterations: Any, reasons: tuple[str, ...], info: dict[str, Any], branch: Any,
             item_info: tuple[dict[str, Any], ...]) -> IKSolutionSet:
    """Unpickle an :class:`IKSolutionSet`."""
    return IKSolutionSet(q, success, within_limits, position_error, orientation_error,
                         labels=labels, strategy=strategy, iterations=iterations,
                         reasons=reasons, info=info, branch=branch, item_info=item_info)


def _locked(a: Any) -> Any:
    """``a`` read-only for good: its writeable flag cleared and, for an array owning its
    data, a view of it returned (the flag of a view of a read-only array cannot be set
    again). A view is locked with the array it views (the set owns that too)."""
    base = a.base
    if base is None:
        a.setflags(write=False)
        return a.view()
    if isinstance(base, np.ndarray) and base.flags.writeable:
        base.setflags(write=False)
    if a.flags.writeable:
        a.setflags(write=False)
    return a


_FIELDS = tuple(f.name for f in dataclasses.fields(IKResult))


def _same_result(a: object, b: object) -> bool:
    """Two :class:`IKResult` s equal in every field (``q`` and array fields exactly)."""
    if not (isinstance(a, IKResult) and isinstance(b, IKResult)):
        return False
    return all(_same(getattr(a, f), getattr(b, f)) for f in _FIELDS)


def _same(a: Any, b: Any) -> bool:
    """Value equality that also holds for arrays (exact, same shape) and containers."""
    if a is b:
        return True
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return bool(np.shape(a) == np.shape(b) and np.array_equal(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return type(a) is type(b) and len(a) == len(b) and all(map(_same, a, b))
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False
