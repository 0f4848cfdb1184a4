"""The background compile's state files: the lock, the progress, the marker."""

from __future__ import annotations

import subprocess
import sys

import pytest

from termshade import jit, kernels, warmup


@pytest.fixture
def state(tmp_path, monkeypatch):
    monkeypatch.setattr(jit, "_CACHE_DIR", [tmp_path])
    monkeypatch.setenv("TERMSHADE_KERNELS", "auto")
    monkeypatch.setenv("TERMSHADE_COMPILE", "1")
    return tmp_path


HOLD = (
    "import fcntl, os, sys, time\n"
    "fd = os.open(sys.argv[1], os.O_RDWR | os.O_CREAT)\n"
    "fcntl.flock(fd, fcntl.LOCK_EX)\n"
    "print('held', flush=True)\n"
    "time.sleep(60)\n"
)


def test_progress_is_read_while_another_process_holds_the_lock(state):
    total = sum(w for _, w, _ in warmup.steps())
    part1 = sum(w for _, w, _ in warmup.part_of(1))
    (state / f"{warmup.PROGRESS}.0").write_text(f"{total / 4}\n")
    (state / f"{warmup.DONE}.1").write_text("ok\n")
    assert warmup.progress() is None and not warmup.compiling()  # nobody compiles
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(state / f"{warmup.LOCK}.0")],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        assert warmup.compiling()
        assert warmup.progress() == pytest.approx((total / 4 + part1) / total)
        assert warmup.start()  # part 0 runs, part 1 is done: nothing new
        assert not warmup.compile_part(state, 0)  # the lock is taken
    finally:
        holder.kill()
        holder.communicate()  # waits, and closes the pipe
    assert not warmup.compiling()


def test_the_parts_share_the_steps_and_balance_their_weight():
    parts = [warmup.part_of(k) for k in range(warmup.PARTS)]
    names = sorted(name for part in parts for name, _, _ in part)
    assert names == sorted(name for name, _, _ in warmup.steps())
    loads = [sum(w for _, w, _ in part) for part in parts]
    assert max(loads) <= 0.65 * sum(loads)


def test_wanted_only_on_auto_with_a_cache_that_is_not_complete(state, monkeypatch):
    assert warmup.wanted()
    (state / kernels.COMPLETE).write_text("ok\n")
    assert not warmup.wanted() and kernels.ready()
    (state / kernels.COMPLETE).unlink()
    monkeypatch.setenv("TERMSHADE_COMPILE", "0")
    assert not warmup.wanted()
    monkeypatch.setenv("TERMSHADE_COMPILE", "1")
    monkeypatch.setenv("TERMSHADE_KERNELS", "plain")
    assert not warmup.wanted()


def test_no_writable_cache_means_no_compile(monkeypatch):
    monkeypatch.setattr(jit, "_CACHE_DIR", [None])
    monkeypatch.setenv("TERMSHADE_KERNELS", "auto")
    assert not warmup.wanted() and not kernels.ready() and not kernels.compiled(10**9)


def test_auto_choice(state, monkeypatch):
    monkeypatch.setattr(kernels, "_PREFER", [])
    monkeypatch.setattr(kernels, "_RAN", [])
    assert not kernels.compiled(10**9)  # not compiled yet: plain
    (state / kernels.COMPLETE).write_text("ok\n")
    assert kernels.compiled(kernels.PLAIN_MAX_TRIANGLES + 1)
    assert not kernels.compiled(6320)  # small: no numba import
    # drawing: the plain path up to its own limit (a kept mesh needs no parsing)
    render = kernels.PLAIN_MAX_RENDER
    assert not kernels.compiled(kernels.PLAIN_MAX_TRIANGLES + 1, render)
    assert kernels.compiled(render + 1, render)
    with kernels.forced("numba"):  # a forced choice (the viewer's loader) does not count
        kernels.module(kernels, 1)
    assert not kernels.compiled(6320, render)
    assert kernels.module(kernels, render + 1, render) is kernels  # a large file's reader
    assert kernels.compiled(6320, render)  # then every stage: numba's import is paid
    monkeypatch.setattr(kernels, "_RAN", [])
    kernels.prefer_numba()
    assert kernels.compiled(6320)
    with kernels.forced("plain"):
        assert not kernels.compiled(10**9)
    monkeypatch.setenv("TERMSHADE_KERNELS", "plain")
    assert not kernels.compiled(10**9)


def test_the_steps_cover_every_mode_and_both_readers():
    names = [name for name, _, _ in warmup.steps()]
    for want in (
        "obj",
        "ply",
        "shade phong",
        "shade gouraud",
        "shade flat",
        "fill phong",
        "wire phong",
        "cull phong",
    ):
        assert want in names


def test_a_failed_part_is_not_tried_again_for_this_version(state):
    (state / f"{warmup.FAILED}.0").write_text("Traceback ...\n")
    assert not warmup.wanted() and not warmup.start()


def test_every_part_done_but_no_marker_is_completed_by_the_next_start(state):
    for k in range(warmup.PARTS):
        (state / f"{warmup.DONE}.{k}").write_text("ok\n")
    assert not kernels.ready()
    assert not warmup.wanted() and kernels.ready()


def test_a_part_already_done_is_not_compiled_again(state, monkeypatch):
    (state / f"{warmup.DONE}.0").write_text("ok\n")
    monkeypatch.setattr(warmup, "_run_part", lambda *a: pytest.fail("compiled again"))
    assert warmup.compile_part(state, 0)


def test_a_failing_step_leaves_its_error_and_no_marker(state, monkeypatch):
    def boom():
        raise RuntimeError("typing failed")

    monkeypatch.setattr(warmup, "part_of", lambda k, parts=warmup.PARTS: [("x", 1.0, boom)])
    monkeypatch.setattr(kernels, "_PINNED", [])
    with pytest.raises(RuntimeError):
        warmup.compile_part(state, 0)
    assert "typing failed" in (state / f"{warmup.FAILED}.0").read_text()
    assert not (state / f"{warmup.DONE}.0").exists() and not kernels.ready()


def test_numba_disabled_compiles_nothing(state, monkeypatch):
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")
    assert not warmup.wanted()


def test_the_cache_key_covers_the_compiler(monkeypatch):
    before = jit.source_key()
    monkeypatch.setattr(jit, "_compiler_identity", lambda: b"another numba")
    assert jit.source_key() != before
