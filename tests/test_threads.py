"""``r3kin.kernels.threads.split``: every row once, in contiguous pieces, on every thread."""

from __future__ import annotations

import itertools
import threading

import numba
import pytest

from r3kin.kernels import threads


def test_split_covers_every_row_once_in_pieces(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(threads, "MIN_ROWS", 8)
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 3)
    seen: list[tuple[int, int]] = []
    lock = threading.Lock()

    def run(lo: int, hi: int) -> None:
        with lock:
            seen.append((lo, hi))

    threads.split(203, run)
    pieces = sorted(seen)
    assert pieces[0][0] == 0 and pieces[-1][1] == 203
    assert all(a[1] == b[0] for a, b in itertools.pairwise(pieces))  # contiguous, no overlap
    sizes = [hi - lo for lo, hi in pieces]
    # guided: the first piece 1 / (GUIDE k) of the rows, then smaller, never below PIECE_ROWS
    assert sizes[0] == -(-203 // (threads.GUIDE * 3))
    assert sizes == sorted(sizes, reverse=True)
    assert all(s >= threads.PIECE_ROWS for s in sizes[:-1])


def test_split_below_min_rows_runs_in_the_callers_thread(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 4)
    seen: list[tuple[int, int, str]] = []
    threads.split(threads.MIN_ROWS - 1, lambda lo, hi: seen.append(
        (lo, hi, threading.current_thread().name)))
    assert seen == [(0, threads.MIN_ROWS - 1, threading.current_thread().name)]


def test_split_raises_after_every_thread_stopped(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(threads, "MIN_ROWS", 4)
    monkeypatch.setattr(threads, "PIECE_ROWS", 4)
    monkeypatch.setattr(threads, "GUIDE", 10**6)  # pieces of PIECE_ROWS rows
    monkeypatch.setattr(numba.config, "NUMBA_NUM_THREADS", 2)
    done: list[int] = []

    def run(lo: int, hi: int) -> None:
        if lo == 0:
            raise RuntimeError("piece 0 failed")
        done.append(lo)

    with pytest.raises(RuntimeError, match="piece 0 failed"):
        threads.split(64, run)
    # the other thread took every other piece (16 pieces of 4 rows), and all had finished
    # when split raised: nothing writes into the caller's arrays afterwards
    assert sorted(done) == list(range(4, 64, 4))
