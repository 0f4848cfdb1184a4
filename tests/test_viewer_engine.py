"""The viewer's note on the kernels: numpy while compiling, the switch to numba."""

from __future__ import annotations

import time

import pytest

from termshade import jit, kernels, warmup
from termshade.viewer import engine


@pytest.fixture
def state(tmp_path, monkeypatch):
    monkeypatch.setattr(jit, "_CACHE_DIR", [tmp_path])
    monkeypatch.setattr(kernels, "_PREFER", [])
    monkeypatch.setattr(kernels, "_RAN", [])
    monkeypatch.setenv("TERMSHADE_KERNELS", "auto")
    monkeypatch.setenv("TERMSHADE_COMPILE", "0")  # no real compiler from this test
    return tmp_path


def test_compiling_shows_the_progress_and_since_when(state, monkeypatch):
    monkeypatch.setattr(warmup, "progress", lambda: 0.4)
    e = engine.Engine()
    assert e.note(0.0) == "numpy, compiling 40%"
    assert e.note(0.1) == "numpy, compiling 40%"  # looked again only after POLL
    assert e.note(12.4) == "numpy, compiling 40%, 12 s"  # a long first step still moves


def test_without_a_compile_running_it_says_numpy(state):
    assert engine.Engine().note(0.0) == "numpy"


def test_once_compiled_the_viewer_loads_numba_after_its_first_frames(state, monkeypatch):
    (state / kernels.COMPLETE).write_text("ok\n")
    loads = []
    monkeypatch.setattr(engine, "_load_numba", lambda: (loads.append(1), kernels.prefer_numba()))
    e = engine.Engine()
    assert e.note(0.0) == "numpy" and not loads  # the first frame: no numba import
    assert e.note(engine.SETTLE + 0.01) in ("numpy, loading numba", "")
    deadline = time.monotonic() + 10
    while e.note(engine.SETTLE + 1 + time.monotonic()) != "":
        assert time.monotonic() < deadline
        time.sleep(0.01)
    assert loads == [1] and kernels.compiled()


def test_pinned_numba_shows_nothing(state, monkeypatch):
    monkeypatch.setenv("TERMSHADE_KERNELS", "numba")
    assert engine.Engine().note(0.0) == ""
