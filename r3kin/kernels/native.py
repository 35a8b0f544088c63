"""Calling a compiled kernel through its native address: compiled once, linked into none.

numba links the code of every kernel a kernel calls into the caller's own module and
optimises that tree again there (docs/kernels.md, "First call"). A large kernel shared by
several callers, or one whose caller would only optimise it again, is instead compiled as
a C-callable ``numba.cfunc`` (cached on disk like the rest) whose address the callers get
as a run-time value (in a packed setup) and call with :func:`call`: an indirect call, no
copy of the callee in the caller.

The C side takes arrays as data pointers (C-contiguous, the cfunc views them with
``numba.carray`` in a cached kernel of its own: ``carray`` in the cfunc itself compiles
again in every process) and int64 / float64 scalars, and returns nothing (outputs are
arrays).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from llvmlite import ir
from numba import cfunc, types
from numba.core import cgutils
from numba.core.errors import NumbaError, TypingError
from numba.extending import intrinsic

from ._jit import KernelCompileError

#: C-callable kernels compiled (not loaded from the disk cache) in this process: numba
#: reports no compile event for them (``r3kin compile`` adds this count to its own).
compiled = 0


def c_kernel(signature: Any, fn: Callable[..., Any], name: str) -> Any:
    """``numba.cfunc(signature, cache=True)(fn)``: compiled now, or loaded from the disk
    cache. Raises :class:`~r3kin.kernels._jit.KernelCompileError` (one line naming numba
    and ``name``) when numba cannot compile it."""
    global compiled
    try:
        c = cfunc(signature, cache=True)(fn)
    except NumbaError as exc:
        line = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise KernelCompileError(f"numba could not compile r3kin kernel {name!r}: {line}"
                                 ) from None
    compiled += c.cache_hits == 0
    return c


def address_of(c: Any) -> int:
    """The native address of the C-callable kernel ``c``, checked to fit a float64 (the
    packed setups that carry it are float arrays; no platform r3kin runs on maps code
    above 2**53)."""
    addr = int(c.address)
    if addr >= 2 ** 53:
        raise RuntimeError(f"a compiled kernel's address {addr:#x} does not fit a float")
    return addr


def _call(typingctx: Any, addr: Any, args: Any) -> Any:
    """``call(addr, (a, b, ...))``: the C function at ``addr`` (int64) with each array of
    the tuple as its data pointer and each int64 / float64 as itself."""
    if not isinstance(addr, types.Integer) or not isinstance(args, types.BaseTuple):
        raise TypingError("call(address, (arguments, ...)) takes an integer and a tuple")
    for ty in _elements(args):
        if not isinstance(ty, (types.Array, types.Integer, types.Float)):
            raise TypingError(f"call passes arrays, integers and floats, not {ty}")
    sig = types.void(addr, args)

    def codegen(context: Any, builder: Any, signature: Any, llargs: Any) -> Any:
        tys = _elements(signature.args[1])
        vals = cgutils.unpack_tuple(builder, llargs[1], len(tys))
        passed = [context.make_array(ty)(context, builder, value=v).data
                  if isinstance(ty, types.Array) else v for ty, v in zip(tys, vals)]
        fnty = ir.FunctionType(ir.VoidType(), [v.type for v in passed])
        builder.call(builder.inttoptr(llargs[0], fnty.as_pointer()), passed)
        return context.get_dummy_value()

    return sig, codegen


def _elements(tuple_type: Any) -> tuple[Any, ...]:
    return tuple(tuple_type.types)


call: Any = intrinsic(_call)
