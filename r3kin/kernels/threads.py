"""A batch over threads without a second compiled copy: a ``nogil`` kernel run on
contiguous pieces of the batch in Python threads (``threading`` releases nothing itself:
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
from concurrent.futures import ThreadPoolExecutor, wait

import numba

#: Fewest rows per thread and per piece: below it the batch runs in the caller's thread
#: (a thread hand-off costs ~50 us, a closed-form target ~10 us).
MIN_ROWS = 128
#: A piece is ``1 / (GUIDE k)`` of the rows left (:func:`split`, ``k`` threads; guided
#: scheduling): the numeric solve's cost per target varies 100-fold (restarts), so equal
#: parts left one thread idle while the other finished (UR5: two threads 1.17x one
#: thread's throughput).
GUIDE = 2
#: Fewest rows per piece (the last pieces: ~0.2-0.5 ms of work for the closed forms and
#: the redundant hold, against ~10 us to hand one over).
PIECE_ROWS = 16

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
    """``run(lo, hi)`` over ``[0, n)`` in contiguous pieces on the threads (the caller's
    among them); ``run`` must write only its own rows. A thread done with its piece takes
    the next one, sized ``1 / (GUIDE k)`` of the rows left (``k`` threads; at least
    :data:`PIECE_ROWS`): big pieces first, small ones at the end, so that a thread that
    met the hard targets does not hold up the others. Exceptions propagate (after every
    thread has stopped)."""
    k = max(1, min(int(getattr(numba.config, "NUMBA_NUM_THREADS", 1)), n // MIN_ROWS))
    if k == 1:
        run(0, n)
        return
    taking = threading.Lock()
    start = [0]

    def work() -> None:
        while True:
            with taking:
                lo = start[0]
                hi = min(n, lo + max(PIECE_ROWS, -(-(n - lo) // (GUIDE * k))))
                start[0] = hi
            if lo >= n:
                return
            run(lo, hi)

    pool = _executor(k - 1)
    futures = [pool.submit(work) for _ in range(k - 1)]
    try:
        work()
    finally:
        wait(futures)
    for f in futures:
        f.result()
