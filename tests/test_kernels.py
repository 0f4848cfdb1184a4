"""The plain numpy path end to end: the commands run without numba and draw what the
kernels draw."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

RUN = (
    "import sys\n"
    "from termshade import cli\n"
    "code = cli.main(sys.argv[1:])\n"
    "sys.stderr.write('numba imported: %s\\n' % ('numba' in sys.modules))\n"
    "sys.exit(code)\n"
)


def run(args: list[str], kernels: str, cwd) -> subprocess.CompletedProcess:
    env = {**os.environ, "TERMSHADE_KERNELS": kernels, "TERMSHADE_COMPILE": "0"}
    return subprocess.run(
        [sys.executable, "-c", RUN, *args], env=env, cwd=cwd, capture_output=True, timeout=300
    )


COMMANDS = [
    ["render", "teapot", "--cols", "80", "--rows", "24", "--color", "always"],
    [
        "render",
        "tux",
        "--cols",
        "60",
        "--rows",
        "20",
        "--color",
        "always",
        "--color-depth",
        "256",
        "--shading",
        "gouraud",
    ],
    [
        "render",
        "torus",
        "--cols",
        "60",
        "--rows",
        "20",
        "--color",
        "always",
        "--glyphs",
        "braille",
        "--mode",
        "cull",
    ],
    ["render", "cube", "--cols", "40", "--rows", "12", "--color", "never", "--shading", "flat"],
    [
        "render",
        "prism",
        "--cols",
        "40",
        "--rows",
        "12",
        "--color",
        "always",
        "--color-depth",
        "16",
        "--mode",
        "wire",
    ],
    ["explain", "triangle"],
]


@pytest.mark.parametrize("args", COMMANDS, ids=lambda a: " ".join(a[:2] + a[-2:]))
def test_the_plain_path_needs_no_numba_and_writes_the_same_bytes(args, tmp_path):
    plain = run(args, "plain", tmp_path)
    assert plain.returncode == 0, plain.stderr
    assert plain.stderr.decode().strip().endswith("numba imported: False")
    compiled = run(args, "numba", tmp_path)
    assert compiled.returncode == 0, compiled.stderr
    assert compiled.stderr.decode().strip().endswith("numba imported: True")
    assert plain.stdout == compiled.stdout


def test_a_png_from_the_plain_path_equals_the_kernels(tmp_path):
    for kernels in ("plain", "numba"):
        r = run(
            ["render", "teapot", "-o", f"{kernels}.png", "--size", "320x240"], kernels, tmp_path
        )
        assert r.returncode == 0, r.stderr
    assert (tmp_path / "plain.png").read_bytes() == (tmp_path / "numba.png").read_bytes()
