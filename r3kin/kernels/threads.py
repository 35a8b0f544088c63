"""A batch over threads without a second compiled copy: a ``nogil`` kernel run on
contiguous parts of the batch in Python threads (``threading`` releases nothing itself:
the kernel drops the GIL while it runs). numba's ``parallel=True`` instead compiles (and
optimises) the whole kernel tree once more, tens of seconds for the closed forms, and its
OpenMP workers spin at a barrier on a loaded machine.

The thread count is numba's ``NUMBA_NUM_THREADS`` (default: the machine's cores; read from
numba's config, which does not start numba's own threading layer): 1 runs every batch in
the caller's thread.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba

#: Fewest rows per thread: below it the batch runs in the caller's thread (a thread
#: hand-off costs ~50 us, a closed-form target ~10 us).
MIN_ROWS = 128

_lock = threading.Lock()
_pool: ThreadPoolExecutor | None = None
_pool_size = 0


def _forget_pool() -> None:
    """In a forked child: the parent's worker threads do not exist there (a pool copied
    with the process would take tasks and never run them)."""
    global _pool, _pool_size, _lock
    _pool, _pool_size, _lock = None, 0, threading.Lock()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pool)


def _executor(k: int) -> ThreadPoolExecutor:
    global _pool, _pool_size
    with _lock:
        if _pool is None or _pool_size < k:
            if _pool is not None:
                _pool.shutdown(wait=False)
            _pool = ThreadPoolExecutor(max_workers=k, thread_name_prefix="r3kin")
            _pool_size = k
        return _pool


def split(n: int, run: Callable[[int, int], None]) -> None:
    """``run(lo, hi)`` over ``[0, n)`` in contiguous parts, one per thread (the last part in
    the caller's thread); ``run`` must write only its own rows. Exceptions propagate."""
    k = max(1, min(int(getattr(numba.config, "NUMBA_NUM_THREADS", 1)), n // MIN_ROWS))
    if k == 1:
        run(0, n)
        return
    bounds = [n * i // k for i in range(k + 1)]
    pool = _executor(k - 1)
    futures = [pool.submit(run, bounds[i], bounds[i + 1]) for i in range(k - 1)]
    run(bounds[k - 1], bounds[k])
    for f in futures:
        f.result()
