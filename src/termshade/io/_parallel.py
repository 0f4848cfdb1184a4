"""Reading a large text file on several cores: its parts, and threads for them.

The parsing kernels release the GIL (``nogil=True``), so plain threads run
them in parallel. A part always ends just after a line feed, so no statement
is split between two parts.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

#: Smallest part worth a thread of its own (bytes): below it, one thread.
MIN_PART = 4 << 20
MAX_PARTS = 8


def cpu_count() -> int:
    """The number of CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def part_bounds(data: bytes, parts: int | None = None) -> list[int]:
    """Offsets splitting ``data`` into about equal parts at line feeds.

    Parameters
    ----------
    data : bytes
    parts : int, optional
        How many parts to aim for; by default one per CPU, at most
        :data:`MAX_PARTS`, each at least :data:`MIN_PART` bytes.

    Returns
    -------
    list of int
        ``[0, b1, ..., len(data)]``, strictly increasing; each inner bound is
        just after a line feed.
    """
    n = len(data)
    if parts is None:
        parts = max(1, min(cpu_count(), MAX_PARTS, n // MIN_PART))
    bounds = [0]
    for j in range(1, parts):
        cut = data.find(b"\n", max(bounds[-1], j * n // parts))
        if cut < 0 or cut + 1 >= n:
            break
        if cut + 1 > bounds[-1]:
            bounds.append(cut + 1)
    bounds.append(n)
    return bounds


def run_all(jobs: list[Callable[[], T]]) -> list[T]:
    """Run the jobs, each on its own thread but the first, and return their results in order.

    An exception in a job is raised here, after every job has ended.
    """
    results: list[T | None] = [None] * len(jobs)
    errors: list[BaseException] = []

    def run(k: int) -> None:
        try:
            results[k] = jobs[k]()
        except BaseException as exc:  # re-raised in the calling thread
            errors.append(exc)

    threads = [threading.Thread(target=run, args=(k,), daemon=True) for k in range(1, len(jobs))]
    for thread in threads:
        thread.start()
    if jobs:
        run(0)
    for thread in threads:
        thread.join()
    if errors:
        raise errors[0]
    return results  # type: ignore[return-value]


def alongside(rehearsal: Callable[[], object], work: Callable[[], T]) -> T:
    """``work()``, with ``rehearsal()`` run on another thread meanwhile; its errors are dropped.

    The readers rehearse on a one-triangle file while they read the real one:
    numba then loads the parsing kernels, and in a new process sets up its
    runtime (0.05-0.08 s), while the file's bytes arrive.
    """
    def run() -> None:
        try:
            rehearsal()
        except Exception:  # the real file meets any such error again
            pass

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    try:
        return work()
    finally:
        thread.join()
