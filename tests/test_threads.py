"""Threads for GIL-free kernels: jobs at once, rehearsals."""

from __future__ import annotations

import threading

import pytest

from termshade.threads import alongside, cpu_count, in_background, run_all


def test_cpu_count_is_positive():
    assert cpu_count() >= 1


def test_in_background_runs_on_a_daemon_thread_and_drops_errors():
    seen = []

    def job():
        seen.append(threading.current_thread() is not threading.main_thread())
        raise RuntimeError("dropped")

    thread = in_background(job)
    thread.join(5)
    assert thread.daemon and seen == [True]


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
        assert started.wait(5)  # the rehearsal runs at the same time, on another thread
        return "read"

    assert alongside(rehearsal, work) == "read"
    assert seen == [True]
