"""The closed forms of :mod:`r3kin.ik.analytic` as straight-line code, generated per arm.

:func:`generate` traces the subproblem chain of one structure (its constant axes and points
folded in: a product with an exact 0 of an axis-aligned axis is dropped, a 1 not
multiplied) into one Python function computing all 8 branches, each branch in its own
variables (no repeat of the batch per root). Two backends share the trace:

* ``"scalar"``: Python floats (``math``), for one target: ``f(tl, tol)`` with ``tl`` the
  target as nested lists returns 8 ``(angles, exact)`` in branch order;
* ``"array"``: numpy arrays ``(N,)`` per component, for ``N`` targets: ``f(T, tol)`` with
  ``T`` ``(N, 4, 4)`` returns NVO angles ``(N, 8, 6)`` and exactness ``(N, 8)``.

The arithmetic is the one of the tuple code in :mod:`r3kin.ik.analytic`
(``_closed_form_iter``) step for step; ``tol`` is the geometric tolerance of a degenerate
subproblem (``analytic.GEOMETRY_TOL``).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from typing import Any, Union

import numpy as np

Val = Union[float, "Sym"]


class _Code:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.n = 0
        self.memo: dict[str, Sym] = {}

    def var(self, expr: str) -> Sym:
        """A variable holding ``expr``; an expression formed before is reused (every
        expression is pure)."""
        hit = self.memo.get(expr)
        if hit is not None:
            return hit
        name = f"v{self.n}"
        self.n += 1
        self.lines.append(f"    {name} = {expr}")
        sym = self.memo[expr] = Sym(self, name)
        return sym


def _s(x: Val) -> str:
    return x.name if isinstance(x, Sym) else repr(float(x))


class Sym:
    """A traced value: a generated variable (constants stay Python floats)."""

    __slots__ = ("code", "name", "neg")

    def __init__(self, code: _Code, name: str) -> None:
        self.code, self.name = code, name
        self.neg: Sym | None = None  # the variable holding -self, once formed

    def __add__(self, o: Val) -> Val:
        if not isinstance(o, Sym) and o == 0.0:
            return self
        return self.code.var(f"{self.name} + {_s(o)}")

    def __radd__(self, o: Val) -> Val:
        if not isinstance(o, Sym) and o == 0.0:
            return self
        return self.code.var(f"{_s(o)} + {self.name}")

    def __sub__(self, o: Val) -> Val:
        if not isinstance(o, Sym) and o == 0.0:
            return self
        return self.code.var(f"{self.name} - {_s(o)}")

    def __rsub__(self, o: Val) -> Val:
        if not isinstance(o, Sym) and o == 0.0:
            return -self
        return self.code.var(f"{_s(o)} - {self.name}")

    def __mul__(self, o: Val) -> Val:
        if not isinstance(o, Sym):
            if o == 0.0:
                return 0.0
            if o == 1.0:
                return self
            if o == -1.0:
                return -self
        return self.code.var(f"{self.name} * {_s(o)}")

    def __rmul__(self, o: Val) -> Val:
        if not isinstance(o, Sym):
            if o == 0.0:
                return 0.0
            if o == 1.0:
                return self
            if o == -1.0:
                return -self
        return self.code.var(f"{_s(o)} * {self.name}")

    def __truediv__(self, o: Val) -> Val:
        return self.code.var(f"{self.name} / {_s(o)}")

    def __rtruediv__(self, o: Val) -> Val:
        return self.code.var(f"{_s(o)} / {self.name}")

    def __neg__(self) -> Val:
        if self.neg is None:
            self.neg = self.code.var(f"-{self.name}")
            self.neg.neg = self  # -(-x) is x
        return self.neg


class _Ops:
    """The functions of one backend, emitting calls (constants are computed at once)."""

    def __init__(self, code: _Code, array: bool) -> None:
        self.code, self.array = code, array
        self._trig: dict[str, tuple[Val, Val, Val]] = {}

    def cs(self, a: Val) -> tuple[Val, Val, Val]:
        """``cos a``, ``sin a`` and ``1 - cos a``, formed once per traced angle."""
        if not isinstance(a, Sym):
            return math.cos(a), math.sin(a), 1.0 - math.cos(a)
        hit = self._trig.get(a.name)
        if hit is None:
            c = self.cos(a)
            hit = self._trig[a.name] = (c, self.sin(a), 1.0 - c)
        return hit

    def _call(self, fn: str, const: Callable[..., float], *args: Val) -> Val:
        if not any(isinstance(a, Sym) for a in args):
            return const(*args)
        return self.code.var(f"{fn}({', '.join(map(_s, args))})")

    def cos(self, a: Val) -> Val:
        return self._call("_cos", math.cos, a)

    def sin(self, a: Val) -> Val:
        return self._call("_sin", math.sin, a)

    def atan2(self, y: Val, x: Val) -> Val:
        return self._call("_atan2", math.atan2, y, x)

    def hypot(self, x: Val, y: Val) -> Val:
        return self._call("_hypot", math.hypot, x, y)

    def sqrt(self, x: Val) -> Val:
        return self._call("_sqrt", math.sqrt, x)

    def acos_clip(self, x: Val) -> Val:
        """``acos`` of ``x`` clipped to [-1, 1]."""
        if not isinstance(x, Sym):
            return math.acos(min(1.0, max(-1.0, x)))
        if self.array:
            return self.code.var(f"_acos_clip({x.name})")
        n = x.name
        return self.code.var(f"_acos(1.0 if {n} > 1.0 else -1.0 if {n} < -1.0 else {n})")

    def where(self, c: Val, a: Val, b: Val) -> Val:
        if not isinstance(c, Sym):
            return a if c else b
        if not isinstance(a, Sym) and not isinstance(b, Sym) and a == b:
            return a
        if self.array:
            return self.code.var(f"_where({c.name}, {_s(a)}, {_s(b)})")
        return self.code.var(f"{_s(a)} if {c.name} else {_s(b)}")

    def big(self, r: Val) -> Val:
        """``r > tol`` (tol, the geometric tolerance, at run time); decided here for a
        constant ``r`` clear of any tolerance (constant geometry: 0 or of order 1)."""
        if not isinstance(r, Sym) and (r > 1e-6 or r < 1e-12):
            return r > 1e-6
        return self.code.var(f"{_s(r)} > tol")

    def exact(self, big: Val, c: Val) -> Val:
        """``big and |c| <= 1 + 1e-9``."""
        if not isinstance(c, Sym):
            return self.both(big, abs(c) <= 1.000000001)
        e = self.code.var(f"_abs({c.name}) <= 1.000000001")
        return self.both(big, e)

    def both(self, a: Val, b: Val) -> Val:
        if not isinstance(a, Sym):
            return b if a else False
        if not isinstance(b, Sym):
            return a if b else False
        return self.code.var(f"{a.name} {'&' if self.array else 'and'} {b.name}")


V = tuple[Val, Val, Val]
M = tuple[V, V, V]


def _d(a: V, b: V) -> Val:
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _sub(a: V, b: V) -> V:
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def _add(a: V, b: V) -> V:
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _mv(m: M, v: V) -> V:
    return (m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2])


def _mtv(m: M, v: V) -> V:
    return (m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
            m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
            m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2])


def _length(v: V) -> float:
    """Length of a constant vector (geometry of the structure)."""
    x = _d(v, v)
    assert not isinstance(x, Sym)
    return math.sqrt(x)


def _apply1(F: _Ops, k: V, a: Val, p: V, inverse: bool = False) -> V:
    """``R3(k, a) p`` (``inverse``: ``R3(k, -a) p``, the same sine and cosine)."""
    c, s, v = F.cs(a)
    if inverse:
        s = -s
    kx, ky, kz = k
    px, py, pz = p
    kp = (px * kx + py * ky + pz * kz) * v
    return (px * c + (ky * pz - kz * py) * s + kp * kx,
            py * c + (kz * px - kx * pz) * s + kp * ky,
            pz * c + (kx * py - ky * px) * s + kp * kz)


def _sp1(F: _Ops, k: V, p: V, q: V) -> Val:
    kx, ky, kz = k
    px, py, pz = p
    qx, qy, qz = q
    return F.atan2(-(px * (ky * qz - kz * qy) + py * (kz * qx - kx * qz)
                     + pz * (kx * qy - ky * qx)),
                   px * qx + py * qy + pz * qz
                   - (px * kx + py * ky + pz * kz) * (qx * kx + qy * ky + qz * kz))


def _sp4(F: _Ops, h: V, k: V, p: V, d: Val) -> tuple[tuple[Val, Val], Val]:
    hx, hy, hz = h
    kx, ky, kz = k
    px, py, pz = p
    kp = px * kx + py * ky + pz * kz
    hk = hx * kx + hy * ky + hz * kz
    a_ = px * hx + py * hy + pz * hz - kp * hk
    b_ = hx * (ky * pz - kz * py) + hy * (kz * px - kx * pz) + hz * (kx * py - ky * px)
    r = F.hypot(a_, b_)
    phi = F.atan2(b_, a_)
    big = F.big(r)
    c = F.where(big, (d - kp * hk) / F.where(big, r, 1.0), 1.0)
    w = F.acos_clip(c)
    return (phi + w, phi - w), F.exact(big, c)


def _sp3(F: _Ops, k: V, p: V, q: V, d: float) -> tuple[tuple[Val, Val], Val]:
    return _sp4(F, q, k, p, 0.5 * (_d(p, p) + _d(q, q) - d * d))


def _sp2(F: _Ops, k1: V, k2: V, p1: V, p2: V) -> tuple[list[tuple[Val, Val]], Val]:
    a1, ok = _sp4(F, k2, k1, p1, _d(p2, k2))
    return [(a, _sp1(F, k2, p2, _apply1(F, k1, a, p1))) for a in a1], ok


def _trace(F: _Ops, ss: Any, rtg: M, tp: V, only: int | None = None
           ) -> list[tuple[list[Val], Val]]:
    """All 8 ``(angles, exact)`` of the structure ``ss`` in branch order: the subproblems
    of ``analytic._closed_form_iter``, with every rotation applied to the one vector it
    acts on instead of multiplying 3x3 matrices (the same angles up to rounding).
    ``only``: trace that one branch alone (the others stay empty)."""

    def want(i: int, level: int) -> bool:  # root i of the step at bit `level` of only
        return only is None or (only >> level) & 1 == i

    h, o, w = ss.h, ss.o, ss.w
    mr = ss.mr

    def rt(v: V) -> V:  # rt v with rt = R* mr^T (the product of the six NVO rotations)
        return _mv(rtg, _mtv(mr, v))

    def rtt(v: V) -> V:  # rt^T v
        return _mv(mr, _mtv(rtg, v))

    wt = _add(tp, rt(_sub(w, ss.mp)))
    out: list[tuple[list[Val], Val]] = [([], False)] * 8
    if ss.kind == "three-parallel":
        a0, ok0 = _sp4(F, h[1], h[0], _sub(wt, o[0]), _d(h[1], _sub(w, o[0])))
        o21, o32, w3 = _sub(o[2], o[1]), _sub(o[3], o[2]), _sub(w, o[3])
        l32 = _length(o32)
        s2, s3 = _d(h[2], h[1]), _d(h[3], h[1])
        for i0, m0 in enumerate(a0):
            if not want(i0, 2):
                continue
            # r0t = R3(h0, m0) = R0^T and g = r0t rt = R1 ... R5, applied to vectors.
            x = _add(_apply1(F, h[0], m0, _sub(wt, o[0])), o[0])
            gt_h1 = rtt(_apply1(F, h[0], m0, h[1], inverse=True))  # g^T h1
            a4, ok4 = _sp4(F, h[1], h[4], h[5], _d(gt_h1, h[5]))
            for i4 in (0, 1):
                if not want(i4, 0):
                    continue
                t4 = a4[i4]
                t5 = -_sp1(F, h[5], _apply1(F, h[4], t4, h[1], inverse=True), gt_h1)
                # r123 perp1 = g (R4 R5)^T perp1
                v = _apply1(F, h[5], t5, _apply1(F, h[4], t4, ss.perp1, inverse=True),
                            inverse=True)
                t123 = _sp1(F, h[1], ss.perp1, _apply1(F, h[0], m0, rt(v)))
                y = _sub(_sub(x, o[1]), _apply1(F, h[1], t123, w3))
                a1, ok1 = _sp3(F, h[1], o21, y, l32)
                ok04 = F.both(F.both(ok0, ok4), ok1)
                for i1 in (0, 1):
                    if not want(i1, 1):
                        continue
                    t1 = a1[i1]
                    u = _sub(_apply1(F, h[1], t1, y, inverse=True), o21)
                    t2 = _sp1(F, h[1], o32, u)
                    out[i0 * 4 + i1 * 2 + i4] = (
                        [-m0, t1, s2 * t2, s3 * (t123 - t1 - t2), t4, t5], ok04)
        return out
    rt_h5, rt_p5 = rt(h[5]), rt(ss.perp5)
    for ip, (p0, p1, p2), okp in _positions(F, ss, wt, None if only is None else only >> 1):
        def rwv(v: V, p0: Val = p0, p1: Val = p1, p2: Val = p2) -> V:
            # rw v = (R0 R1 R2)^T v
            return _apply1(F, h[2], p2, _apply1(F, h[1], p1, _apply1(F, h[0], p0, v, True),
                                                True), True)
        rw_h5, rw_p5 = rwv(rt_h5), rwv(rt_p5)
        pairs, ok34 = _sp2(F, h[3], h[4], rw_h5, h[5])
        ok = F.both(okp, ok34)
        for i34, (m3, t4) in enumerate(pairs):
            if not want(i34, 0):
                continue
            # r5 perp5 = (R3(h3, -m3) R4)^T rw perp5
            r5p = _apply1(F, h[4], t4, _apply1(F, h[3], m3, rw_p5), inverse=True)
            t5 = _sp1(F, h[5], ss.perp5, r5p)
            out[ip * 2 + i34] = ([p0, p1, p2, -m3, t4, t5], ok)
    return out


def _positions(F: _Ops, ss: Any, wt: V, only: int | None = None
               ) -> list[tuple[int, tuple[Val, Val, Val], Val]]:
    """Joints 1-3 placing the wrist centre at ``wt``, (shoulder, elbow) order; ``only``:
    that position branch alone."""

    def want(i: int, level: int) -> bool:
        return only is None or (only >> level) & 1 == i

    h, o, w = ss.h, ss.o, ss.w
    res: list[tuple[int, tuple[Val, Val, Val], Val]] = []
    if ss.case == "parallel-23":
        a0, ok0 = _sp4(F, h[1], h[0], _sub(wt, o[0]), _d(h[1], _sub(w, o[0])))
        o21, w2 = _sub(o[2], o[1]), _sub(w, o[2])
        lw2 = _length(w2)
        for i0, m0 in enumerate(a0):
            if not want(i0, 1):
                continue
            y = _sub(_add(_apply1(F, h[0], m0, _sub(wt, o[0])), o[0]), o[1])
            a1, ok1 = _sp3(F, h[1], o21, y, lw2)
            ok = F.both(ok0, ok1)
            for i1, t1 in enumerate(a1):
                if not want(i1, 0):
                    continue
                t2 = _sp1(F, h[2], w2, _sub(_apply1(F, h[1], t1, y, inverse=True), o21))
                res.append((i0 * 2 + i1, (-m0, t1, t2), ok))
    elif ss.case == "intersect-12":
        c = o[0]
        w2, c2, wc = _sub(w, o[2]), _sub(c, o[2]), _sub(wt, c)
        lwc = F.sqrt(_d(wc, wc))
        a2, ok2 = _sp4(F, c2, h[2], w2, 0.5 * (_d(w2, w2) + _d(c2, c2) - lwc * lwc))
        shoulders: list[tuple[list[tuple[Val, Val]], Val]] = []
        for i2 in (0, 1):
            if not want(i2, 0):
                shoulders.append(([(0.0, 0.0), (0.0, 0.0)], False))
                continue
            v = _add(_apply1(F, h[2], a2[i2], w2), _sub(o[2], c))
            shoulders.append(_sp2(F, h[0], h[1], wc, v))
        for i01 in (0, 1):
            for i2 in (0, 1):
                if not (want(i01, 1) and want(i2, 0)):
                    continue
                pairs, ok01 = shoulders[i2]
                m0, t1 = pairs[i01]
                res.append((i01 * 2 + i2, (-m0, t1, a2[i2]), F.both(ok2, ok01)))
    else:  # intersect-23
        dd = o[1]
        wd = _sub(w, dd)
        a0, ok0 = _sp3(F, h[0], _sub(wt, o[0]), _sub(dd, o[0]), _length(wd))
        for i0, m0 in enumerate(a0):
            if not want(i0, 1):
                continue
            x = _add(_apply1(F, h[0], m0, _sub(wt, o[0])), o[0])
            pairs, ok12 = _sp2(F, h[1], h[2], _sub(x, dd), wd)
            for i12, (m1, t2) in enumerate(pairs):
                if not want(i12, 0):
                    continue
                res.append((i0 * 2 + i12, (-m0, -m1, t2), F.both(ok0, ok12)))
    return res


_ASSIGN = re.compile(r"^    (v\d+) = (.*)$")
_NAME = re.compile(r"\bv\d+\b")


def _inline(lines: list[str], ret: str, max_depth: int = 40) -> tuple[list[str], str]:
    """Substitute every variable used exactly once into its user (parenthesised; fewer
    loads and stores: the scalar code runs ~1.3x faster) and drop unused ones. The
    expressions are pure, so the order of evaluation does not matter."""
    uses: dict[str, int] = {}
    for line in [*lines, ret]:
        m = _ASSIGN.match(line)
        for name in _NAME.findall(m.group(2) if m else line):
            uses[name] = uses.get(name, 0) + 1
    expr: dict[str, tuple[str, int]] = {}  # inlined: (text, nesting depth)

    def sub(text: str) -> tuple[str, int]:
        depth = 0

        def one(m: re.Match[str]) -> str:
            nonlocal depth
            hit = expr.pop(m.group(0), None)
            if hit is None:
                return m.group(0)
            depth = max(depth, hit[1])
            return hit[0]
        return _NAME.sub(one, text), depth

    out = []
    for line in lines:
        m = _ASSIGN.match(line)
        if m is None:
            out.append(sub(line)[0])
            continue
        name = m.group(1)
        text, depth = sub(m.group(2))
        n = uses.get(name, 0)
        if n == 0:
            continue
        if n == 1 and depth < max_depth:
            expr[name] = (f"({text})", depth + 1)
        else:
            out.append(f"    {name} = {text}")
    return out, sub(ret)[0]


def generate(ss: Any, backend: str, branch: int | None = None) -> Callable[..., Any]:
    """Compile the closed form of ``ss`` (an ``analytic._ScalarStructure``) for
    ``backend`` ``"scalar"`` or ``"array"`` (see the module docstring). ``branch``: that
    branch alone (index of ``analytic.BRANCHES``), returning its angles ``(N, 6)`` (array)
    or a list of 6 (scalar) without the exactness flag."""
    code = _Code()
    array = backend == "array"
    F = _Ops(code, array)
    if array:
        code.lines.append("    n = T.shape[0]")
        code.lines.append("    c = T.reshape(n, 16)[:, :12].T.copy()")
        comp = [code.var(f"c[{i}]") for i in range(12)]
    else:
        comp = [code.var(f"T[{i // 4}][{i % 4}]") for i in range(12)]
    rtg: M = tuple(tuple(comp[4 * r + k] for k in range(3)) for r in range(3))  # type: ignore[assignment]
    tp: V = (comp[3], comp[7], comp[11])
    branches = _trace(F, ss, rtg, tp, branch)
    if branch is not None:
        theta = branches[branch][0]
        if array:
            code.lines.append("    out = _empty((6, n))")
            for j, t in enumerate(theta):
                code.lines.append(f"    out[{j}] = {_s(t)}")
            ret = "out.T.copy()"
        else:
            ret = f"[{', '.join(map(_s, theta))}]"
    elif array:
        code.lines.append("    out = _empty((8, 6, n))")
        code.lines.append("    ok = _empty((8, n), dtype=bool)")
        for b, (theta, ok) in enumerate(branches):
            for j, t in enumerate(theta):
                code.lines.append(f"    out[{b}, {j}] = {_s(t)}")
            code.lines.append(f"    ok[{b}] = {_s(ok) if isinstance(ok, Sym) else bool(ok)}")
        ret = "out.transpose(2, 0, 1).copy(), ok.T.copy()"
    else:
        ret = "[" + ", ".join(
            f"([{', '.join(map(_s, theta))}], {_s(ok) if isinstance(ok, Sym) else bool(ok)})"
            for theta, ok in branches) + "]"
    lines, ret = _inline(code.lines, ret)
    src = "def _f(T, tol):\n" + "\n".join(lines) + f"\n    return {ret}\n"
    if array:
        scope: dict[str, Any] = {
            "_cos": np.cos, "_sin": np.sin, "_atan2": np.arctan2, "_hypot": np.hypot,
            "_sqrt": np.sqrt, "_abs": np.abs, "_where": np.where, "_empty": np.empty,
            "_acos_clip": lambda x: np.arccos(np.clip(x, -1.0, 1.0))}
    else:
        scope = {"_cos": math.cos, "_sin": math.sin, "_atan2": math.atan2,
                 "_hypot": math.hypot, "_sqrt": math.sqrt, "_abs": abs, "_acos": math.acos}
    exec(compile(src, f"<r3kin closed form {ss.kind} {ss.case} {backend}>", "exec"), scope)
    fn: Callable[..., Any] = scope["_f"]
    fn.source = src  # type: ignore[attr-defined]
    return fn
