"""The one place r3kin meets numba: ``kernel`` / ``njit`` (``@njit(cache=True)``, one
compiled specialisation per argument *type*, never per constant value) and the first-call
guard that reports a cold compile and turns a compile failure into one line."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any, TypeVar, overload

import numba
from numba.core import types
from numba.core.errors import NumbaError

# numba's private ``_nrt`` target option (present in numba 0.68); without it, kernel(nrt=False)
# compiles with the runtime (a few ns slower per array argument, same results).
try:
    from numba.core.cpu import CPUTargetOptions

    _HAS_NRT_OPTION = hasattr(CPUTargetOptions, "_nrt")
except ImportError:  # numba internals moved
    _HAS_NRT_OPTION = False


class KernelCompileError(RuntimeError):
    """numba could not compile a kernel (unsupported platform or numba version)."""


def kernel(fn: Callable[..., Any] | None = None, *, parallel: bool = False,
           inline: bool | tuple[str, ...] = False, nrt: bool = True,
           nogil: bool = False) -> Any:
    """``numba.njit(cache=True)``: compiled on the first call, cached on disk after.

    ``inline``: True copies the function's body into every caller (numba IR inlining, for
    small helpers); a tuple of function names copies it only into the callers of those
    names (a large body inlined into the hot loops only: each copy costs compile time) and
    calls it elsewhere. Inline also a thin kernel over a deep one (a dispatch, a loop over
    the targets): every compiled kernel links the code of all the kernels it calls, and
    LLVM optimises that whole tree again in it, so each kernel between a caller and a
    large callee costs one more optimisation of the callee. ``nrt=False``: without numba's
    reference-counted runtime (its private ``_nrt`` option), for a kernel that allocates
    nothing (views only): its array arguments are read in place, ~35 ns less per array and
    call (no per-argument MemInfo, no GIL round trip to release it). ``nogil=True``: the
    kernel releases the GIL, so that :func:`r3kin.kernels.threads.split` can run it on
    parts of a batch in Python threads (no second compiled copy, unlike ``parallel``)."""
    def wrap(f: Callable[..., Any]) -> Any:
        extra: dict[str, Any] = {} if nrt or not _HAS_NRT_OPTION else {"_nrt": False}
        return _by_type(numba.njit(cache=True, parallel=parallel, error_model="numpy",
                                   inline=_how(inline), nogil=nogil, **extra)(f))

    return wrap if fn is None else wrap(fn)


F = TypeVar("F", bound=Callable[..., Any])


@overload
def njit(fn: F) -> F: ...
@overload
def njit(*, cache: bool = ..., parallel: bool = ..., inline: bool | tuple[str, ...] = ...,
         nogil: bool = ...) -> Callable[[F], F]: ...
def njit(fn: Callable[..., Any] | None = None, *, cache: bool = True, parallel: bool = False,
         inline: bool | tuple[str, ...] = False, nogil: bool = False) -> Any:
    """``numba.njit(cache=True)`` (numba's default error model) with the one-type rule and
    the ``inline`` and ``nogil`` of :func:`kernel`: for the modules whose
    kernels keep Python's division semantics."""
    def wrap(f: Callable[..., Any]) -> Any:
        return _by_type(numba.njit(cache=cache, parallel=parallel, inline=_how(inline),
                                   nogil=nogil)(f))

    return wrap if fn is None else wrap(fn)


def _how(inline: bool | tuple[str, ...]) -> Any:
    if isinstance(inline, tuple):
        return _into(frozenset(inline))
    return "always" if inline else "never"


def _by_type(disp: Any) -> Any:
    """Make compiled callers of ``disp`` pick its specialisation by the arguments' types,
    not their constant values: numba types a constant argument (``f(x, 0)``, ``f(x, True)``)
    as a literal and compiles the callee once more for each literal value met, each a full
    compile of the callee and of everything linked into it (a third of the cold compile of
    the kernel set was such copies). Literal arguments become their plain types (int64,
    bool, float64) before the callee is looked up or compiled."""
    orig = getattr(disp, "get_call_template", None)
    if orig is None:  # numba internals moved: one compile per literal again, still correct
        return disp

    def get_call_template(args: Any, kws: Any) -> Any:
        return orig(tuple(types.unliteral(a) for a in args),
                    {k: types.unliteral(v) for k, v in kws.items()})

    disp.get_call_template = get_call_template
    return disp


def _into(callers: frozenset[str]) -> Callable[[Any, Any, Any], bool]:
    """numba's inlining cost model: inline into the functions named ``callers`` only."""
    def model(expr: Any, caller_ir: Any, callee_ir: Any) -> bool:
        return bool(caller_ir.func_id.func_qualname in callers)

    return model


def entry_point(disp: Any, *args: Any) -> Callable[..., Any]:
    """The compiled overload of the dispatcher ``disp`` for the numba types of ``args``
    (compiled or loaded from the disk cache now), callable directly: that skips the
    dispatcher's type resolution (~0.2 us a call). Only for call sites whose argument
    types never change (same dtypes, dimensions, C layout, writeable and aligned arrays);
    ``disp`` itself when numba does not expose the entry point."""
    try:
        sig = tuple(numba.typeof(a) for a in args)
        disp.compile(sig)
        return disp.overloads[sig].entry_point
    except Exception:  # numba internals moved, or no compile: the dispatcher (it raises)
        return disp


_announced = False


def _cached_on_disk(disp: Any) -> bool:
    try:
        return bool(os.path.exists(disp._cache._cache_file._index_path))
    except AttributeError:  # numba internals moved: assume cached (say nothing)
        return True


def _entry(disp: Any) -> Any:
    """The compiled entry of ``disp``'s one overload (no type resolution per call, ~0.2 us
    less than the dispatcher), or the dispatcher when numba's internals differ."""
    try:
        (only,) = disp.overloads.values()
        return only.entry_point
    except (AttributeError, ValueError):
        return disp


def guard(module: Any, names: tuple[str, ...], exact: tuple[str, ...] = ()) -> None:
    """Wrap the dispatchers ``names`` of ``module``: the first call of each prints
    "compiling kernels (once)…" to stderr when numba has no disk cache for it, and raises
    :class:`KernelCompileError` (one line, naming numba) when compilation fails. After a
    successful first call the module attribute is the bare dispatcher again (no cost), or,
    for the names in ``exact``, its compiled entry: those are called with one signature
    only (their callers check types, layout and shape first)."""
    for name in names + exact:
        disp = getattr(module, name)

        def first(*args: Any, _d: Any = disp, _n: str = name) -> Any:
            global _announced
            if not _announced and not _cached_on_disk(_d):
                _announced = True
                print("r3kin: compiling kernels (once)…", file=sys.stderr, flush=True)
            try:
                out = _d(*args)
            except NumbaError as exc:
                line = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
                raise KernelCompileError(
                    f"numba {numba.__version__} could not compile r3kin kernel {_n!r}: {line}"
                ) from None
            setattr(module, _n, _entry(_d) if _n in exact else _d)
            return out

        first.__name__ = name
        first.__doc__ = disp.__doc__
        setattr(module, name, first)
