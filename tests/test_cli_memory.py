"""Every command at its largest sizes under a memory limit: it finishes or refuses in
one line; it is never killed and never prints a traceback."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import pytest

LIMIT = 2 << 30  # bytes of address space, about 2 GB


def limited() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))


@pytest.mark.slow
@pytest.mark.parametrize(
    "args",
    [
        ["render", "teapot", "-o", "{d}/a.png", "--size", "8000x8000"],
        ["render", "teapot", "-o", "{d}/a.ans", "--cols", "2048", "--rows", "2048"],
        ["compare", "teapot", "-o", "{d}/c.png", "--size", "8000x8000"],
        ["record", "cube", "-o", "{d}/r.gif", "--size", "8000x8000", "--frames", "2"],
        ["record", "cube", "-o", "{d}/r.cast", "--cols", "2048", "--rows", "2048", "--frames", "2"],
    ],
)
def test_large_jobs_finish_or_refuse_in_one_line(tmp_path, args):
    argv = [a.format(d=tmp_path) for a in args]
    r = subprocess.run(
        [sys.executable, "-m", "termshade", *argv],
        capture_output=True,
        text=True,
        timeout=600,
        preexec_fn=limited,
        env={**os.environ, "TERMSHADE_COMPILE": "0"},
    )
    assert r.returncode in (0, 2), r.stderr[-2000:]
    assert "Traceback" not in r.stderr
    if r.returncode == 2:
        assert r.stderr.startswith("termshade: error: ") and r.stderr.count("\n") == 1
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
    assert not leftovers  # no temporary file left behind
