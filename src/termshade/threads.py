"""Threads for kernels that release the GIL (``nogil=True``): the CPU count, jobs
run at once, and rehearsals (a job on a tiny input, on another thread, so that
numba loads the kernels the real input needs while this thread is busy)."""

from __future__ import annotations

import contextlib
import os
import threading
from collections.abc import Callable
from typing import TypeVar

from termshade import speedups

T = TypeVar("T")


def cpu_count() -> int:
    """The number of CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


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


def in_background(job: Callable[[], object]) -> threading.Thread:
    """Start ``job`` on a daemon thread; its exceptions are dropped (a rehearsal's
    errors are met again by the real work)."""

    def run() -> None:
        with contextlib.suppress(Exception):
            job()

    thread = threading.Thread(target=run, name="termshade-rehearsal", daemon=True)
    thread.start()
    return thread


def alongside(rehearsal: Callable[[], object], work: Callable[[], T]) -> T:
    """``work()``, with ``rehearsal()`` run on another thread meanwhile; its errors are dropped.

    The mesh readers rehearse on a one-triangle file while they read the real
    one: numba then loads the parsing kernels, and in a new process sets up
    its runtime, while the file's bytes arrive. With ``TERMSHADE_REHEARSAL=0``
    (:mod:`termshade.speedups`) only ``work()`` runs.
    """
    if not speedups.on(speedups.REHEARSAL):
        return work()
    thread = in_background(rehearsal)
    try:
        return work()
    finally:
        thread.join()
