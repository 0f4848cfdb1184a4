"""Fuzzing the command line: hypothesis over termshade's argument lists, in process.

Every run exits 0 or 2; exit 2 prints exactly one line, ``termshade: error: ...``;
nothing prints a traceback; no temporary (half-written) file is left behind.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from termshade import cli

BAD = sorted(str(p) for p in (Path(__file__).parent / "data" / "bad").iterdir())[:12]

MODELS = ["cube", "triangle", "prism", "sphere", "nosuchmodel", "-", "x.obj", ".", *BAD]
VALUES = {
    "--size": ["1x1", "40x30", "0x5", "-5x10", "abc", "3x99999", "16384x16384", "7x"],
    "--cols": ["1", "20", "0", "-3", "5000", "nan", "2.5"],
    "--rows": ["1", "8", "0", "-1", "99999"],
    "--mode": ["wire", "cull", "fill", "shade", "solid"],
    "--shading": ["flat", "gouraud", "phong", "toon"],
    "--specular": ["phong", "blinn", "none", "x"],
    "--light": ["1,2,3", "-5,3,-1", "0,0", "nan,1,1", "1e400,0,0"],
    "--light-dir": ["0,0,-1", "0,0,0", "1,,2"],
    "--exponent": ["0", "20", "-1", "1e7", "inf", "nan"],
    "--crease": ["0", "45", "181", "-1"],
    "--sides": ["3", "8", "2", "5000", "x"],
    "--time": ["0", "2.5", "-1", "inf", "nan"],
    "--glyphs": ["ascii", "half", "braille", "sixel"],
    "--color": ["auto", "always", "never", "sometimes"],
    "--color-depth": ["16", "256", "truecolor", "8"],
    "--ramp": ["short", "long", "medium"],
    "--show": ["normals", "light", "depth", "normal-colors", "x"],
    "--cell-aspect": ["2", "0.1", "0", "9"],
    "--format": ["png", "npy", "txt", "ans", "gif"],
    "--what": ["shading", "specular", "terms", "x"],
    "--frames": ["1", "2", "0", "1000000000", "x"],
    "--seconds": ["0.5", "0", "-1", "1e9"],
    "--face": ["0", "1", "-1", "99999"],
    "--pixel": ["0,0", "5,5", "-1,2", "1e3,1", "x"],
    "--fps": ["30", "0", "1e9"],
}
OUTPUTS = [
    "out.png",
    "out.npy",
    "out.txt",
    "out.ans",
    "out.gif",
    "out.cast",
    "out.mp4",
    "out",
    "-",
    os.devnull,
    "missing/dir/out.png",
    ".",
]
COMMANDS = ["render", "compare", "explain", "record", "view", "bogus", "--version"]

option = st.sampled_from(sorted(VALUES)).flatmap(
    lambda name: st.tuples(st.just(name), st.sampled_from(VALUES[name]))
)


@st.composite
def argv(draw) -> list[str]:
    words = [draw(st.sampled_from(COMMANDS))]
    if draw(st.booleans()):
        words.append(draw(st.sampled_from(MODELS)))
    for name, value in draw(st.lists(option, max_size=4)):
        words += [name, value] if draw(st.booleans()) else [f"{name}={value}"]
    if draw(st.booleans()):
        words += ["-o", draw(st.sampled_from(OUTPUTS))]
    if draw(st.booleans()):
        words.append(draw(st.sampled_from(["--no-cull", "--help", "--bogus", "extra"])))
    return words


@settings(
    max_examples=60,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)
@given(words=argv())
def test_any_argument_list_exits_0_or_2_in_one_line(words, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TERMSHADE_COMPILE", "0")
    with open(os.devnull) as null:
        monkeypatch.setattr(sys, "stdin", null)
        try:
            status = cli.main(words)
        except SystemExit as exc:  # --help, --version
            status = exc.code if isinstance(exc.code, int) else 0
    out, err = capsys.readouterr()
    assert status in (0, 2), (words, err)
    assert "Traceback" not in err and "Traceback" not in out, words
    if status == 2:
        assert err.startswith("termshade: error: ") and err.count("\n") == 1, (words, err)
    left = [p.name for p in tmp_path.rglob(".*.tmp")]
    assert not left, (words, left)
