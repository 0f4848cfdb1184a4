"""The cold start: the plain path draws while the kernels compile in the background.

The end-to-end test starts termshade as a new user would, with an empty cache
(``XDG_CACHE_HOME`` in a temporary folder), twice at the same time; kills the
background compiler half-way; starts again, and waits until the cache is
complete and sound (every kernel a frame needs loads without compiling).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import termshade
from termshade import kernels, warmup

pytestmark = pytest.mark.slow


def user_env(cache: Path, **extra: str) -> dict[str, str]:
    """The environment of a new user: no numba cache setting, kernels on auto."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("NUMBA_CACHE_DIR", "TERMSHADE_KERNELS", "TERMSHADE_COMPILE")
    }
    return {**env, "XDG_CACHE_HOME": str(cache), **extra}


def state_of(cache: Path) -> Path:
    found = list((cache / "termshade" / "numba").glob("*"))
    assert len(found) == 1, found
    return found[0]


def render_png(env: dict[str, str], out: Path) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "termshade", "render", "teapot", "-o", str(out)],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )


def wait_until(cond, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


def compiler_pids(state: Path) -> list[int]:
    pids = []
    for k in range(warmup.PARTS):
        try:
            text = (state / f"{warmup.LOCK}.{k}").read_text().strip()
        except OSError:
            continue
        if text and alive(int(text)):
            pids.append(int(text))
    return pids


def alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def expected_teapot() -> np.ndarray:
    with kernels.forced("numba"):
        frame = termshade.render(termshade.make_scene("teapot"))
    from termshade.output.present import rgba8 as to_rgba8

    return to_rgba8(frame.color, frame.mask)


@pytest.mark.early  # ~40 s, mostly waiting for its own background compile
def test_cold_starts_at_once_then_killed_compiler_then_complete(tmp_path):
    cache = tmp_path / "cache"
    env = user_env(cache)
    started = time.monotonic()
    runs = [render_png(env, tmp_path / f"{k}.png") for k in range(2)]
    for run in runs:
        out, err = run.communicate(timeout=120)
        assert run.returncode == 0, err
        assert err == b""  # stderr is not a terminal: nothing said
    took = time.monotonic() - started
    assert took < 60, took  # no compile in the foreground (a compile alone is ~50 s here)

    state = state_of(cache)
    wait_until(lambda: compiler_pids(state), 30, "the background compilers")
    pids = compiler_pids(state)  # at most one per part, though two commands started them
    assert len(pids) <= warmup.PARTS
    assert not (state / kernels.COMPLETE).exists()
    for pid in pids:
        os.kill(pid, signal.SIGKILL)  # interrupted half-way
    wait_until(lambda: not any(alive(pid) for pid in pids), 10, "the compilers to die")

    again = render_png(env, tmp_path / "again.png")
    _, err = again.communicate(timeout=120)
    assert again.returncode == 0, err
    wait_until(lambda: (state / kernels.COMPLETE).exists(), 900, "the compile to complete")

    # sound: a frame on numba now loads every kernel it calls from the cache
    code = (
        "import termshade\n"
        "from termshade import jit, kernels, raster, shading, geometry\n"
        "with kernels.forced('numba'):\n"
        "    termshade.render(termshade.make_scene('teapot'), 64, 48)\n"
        "ks = [raster.rasterize, shading.shade, geometry._face_kernel]\n"
        "print(sum(len(k.stats.cache_misses) for k in ks), "
        "sum(sum(k.stats.cache_hits.values()) for k in ks))\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
    )
    assert r.returncode == 0, r.stderr
    misses, hits = (int(x) for x in r.stdout.split())
    assert misses == 0 and hits == 3

    want = expected_teapot()  # what the compiled kernels draw (in this process's cache)
    for k in range(2):
        got = np.asarray(Image.open(tmp_path / f"{k}.png"))
        assert np.array_equal(got[..., 3], want[..., 3])  # coverage identical
        assert np.mean(np.abs(got.astype(int) - want.astype(int)).max(axis=2) > 2) <= 0.002


def test_a_cache_that_cannot_be_written_still_gives_pictures(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    env = user_env(tmp_path / "cache", NUMBA_CACHE_DIR=str(blocker / "numba"))
    r = subprocess.run(
        [sys.executable, "-m", "termshade", "render", "teapot", "-o", str(tmp_path / "t.png")],
        env=env,
        capture_output=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    got = np.asarray(Image.open(tmp_path / "t.png"))
    assert np.array_equal(got[..., 3], expected_teapot()[..., 3])
