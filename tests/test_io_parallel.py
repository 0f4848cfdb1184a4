"""Reading on several threads: where a file is cut, and the threads."""

from __future__ import annotations

import threading

import pytest

from termshade.io._parallel import alongside, part_bounds, run_all


def test_part_bounds_split_after_line_feeds_only():
    data = b"v 1 2 3\n" * 1000
    bounds = part_bounds(data, 7)
    assert bounds[0] == 0 and bounds[-1] == len(data) and len(bounds) == 8
    assert all(data[b - 1:b] == b"\n" for b in bounds[1:-1])
    assert part_bounds(b"no line feed at all", 4) == [0, 19]
    assert part_bounds(b"", 3) == [0, 0]


def test_run_all_keeps_the_order_and_raises_a_jobs_error():
    assert run_all([lambda k=k: k * k for k in range(5)]) == [0, 1, 4, 9, 16]
    assert run_all([]) == []

    def fails():
        raise ValueError("in a thread")

    with pytest.raises(ValueError, match="in a thread"):
        run_all([lambda: 1, fails])


def test_alongside_runs_both_and_drops_the_rehearsals_error():
    started = threading.Event()
    seen = []

    def rehearsal():
        seen.append(threading.current_thread() is not threading.main_thread())
        started.set()
        raise RuntimeError("dropped")

    def work():
        assert started.wait(5)   # the rehearsal runs at the same time, on another thread
        return "read"

    assert alongside(rehearsal, work) == "read"
    assert seen == [True]
