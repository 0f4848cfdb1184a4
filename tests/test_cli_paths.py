"""Paths a user types: '-o -', '-' as the model, /dev/null, odd option values, ranges
(in process, through termshade.cli.main, as a user's shell would run it)."""

from __future__ import annotations

import io
import os
import sys

import numpy as np
import pytest
from PIL import Image

from termshade import cli

OBJ = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
PLY = (
    b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    b"property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    b"end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
)


class Stdio:
    """Standard input and output as bytes, for cli.main."""

    def __init__(self, monkeypatch, data: bytes = b"", tty: bool = False):
        self.out = io.BytesIO()
        stdin = io.TextIOWrapper(io.BytesIO(data))
        stdout = io.TextIOWrapper(self.out, write_through=True)
        stdout.isatty = lambda: tty  # type: ignore[method-assign]
        monkeypatch.setattr(sys, "stdin", stdin)
        monkeypatch.setattr(sys, "stdout", stdout)


def main(*args: str) -> int:
    return cli.main(list(args))


def test_dash_output_writes_the_format_asked_for(monkeypatch):
    io_ = Stdio(monkeypatch)
    assert main("render", "cube", "-o", "-", "--format", "png", "--size", "40x30") == 0
    img = np.asarray(Image.open(io.BytesIO(io_.out.getvalue())))
    assert img.shape == (30, 40, 4)


def test_dash_output_is_text_by_default(monkeypatch):
    io_ = Stdio(monkeypatch)
    assert main("render", "cube", "-o", "-", "--cols", "20", "--rows", "5") == 0
    text = io_.out.getvalue().decode()
    assert "\x1b" not in text and len(text.splitlines()) == 5 and text.strip()


def test_dev_null_and_a_pipe_are_written(tmp_path, capsys):
    assert main("render", "cube", "-o", os.devnull, "--cols", "20", "--rows", "5") == 0
    assert main("render", "cube", "-o", os.devnull, "--format", "png") == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("data, fmt", [(OBJ, None), (PLY, None), (PLY, "ply")])
def test_dash_model_reads_standard_input(monkeypatch, data, fmt):
    io_ = Stdio(monkeypatch, data)
    extra = ["--mesh-format", fmt] if fmt else []
    assert main("render", "-", *extra, "-o", "-", "--format", "npy", "--size", "16x12") == 0
    frame = np.load(io.BytesIO(io_.out.getvalue()))
    assert frame.shape == (12, 16, 3) and (frame > 0).any()


def test_dash_model_errors_name_standard_input(monkeypatch, capsys):
    Stdio(monkeypatch, b"v 0 0 0\nf 1 2 3\n")
    assert main("render", "-", "-o", os.devnull) == 2
    err = capsys.readouterr().err
    assert err.startswith("termshade: error: -:2: ") and err.count("\n") == 1
    Stdio(monkeypatch, b"")
    assert main("render", "-") == 2
    assert "standard input is empty" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, says",
    [
        (["render", "cube", "--size", "-5x10"], "size -5x10: width and height must be 1 to 16384"),
        (["render", "cube", "--cols", "0"], "--cols: 0 is out of range (1 to 4096)"),
        (["render", "cube", "--rows", "99999"], "--rows: 99999 is out of range (1 to 4096)"),
        (["render", "cube", "--crease", "200"], "--crease: 200 is out of range (0 to 180)"),
        (["render", "cube", "--exponent", "nan"], "--exponent: nan is out of range"),
        (["render", "cube", "--cell-aspect", "0"], "--cell-aspect: 0 is out of range"),
        (["render", "prism", "--sides", "2"], "--sides: 2 is out of range (3 to 4096)"),
        (
            ["record", "cube", "-o", "x.gif", "--frames", "1000000000"],
            "--frames: 1000000000 is out of range (1 to 100000)",
        ),
        (["record", "cube", "-o", "x.gif", "--seconds", "1e9"], "--seconds: 1e9 is out of range"),
        (["view", "cube", "--fps", "1e9"], "--fps: 1e9 is out of range"),
        (["explain", "cube", "--pixel", "-1,2"], None),
    ],
)
def test_every_number_has_a_checked_range(args, says, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status = main(*args)
    err = capsys.readouterr().err
    assert status == 2 and err.startswith("termshade: error: ") and err.count("\n") == 1
    if says:
        assert says in err
    assert not list(tmp_path.iterdir())  # nothing written


def test_an_ans_file_is_truecolor_whatever_the_terminal(tmp_path, monkeypatch):
    monkeypatch.setenv("TERM", "xterm")
    monkeypatch.delenv("COLORTERM", raising=False)
    out = tmp_path / "f.ans"
    assert main("render", "cube", "-o", str(out), "--cols", "20", "--rows", "5") == 0
    assert b"\x1b[38;2;" in out.read_bytes()
    assert (
        main(
            "render", "cube", "-o", str(out), "--cols", "20", "--rows", "5", "--color-depth", "256"
        )
        == 0
    )
    data = out.read_bytes()
    assert b"\x1b[38;5;" in data and b"38;2;" not in data
    assert main("render", "cube", "-o", str(out), "--color", "never") == 0
    assert b"\x1b[3" not in out.read_bytes()


def test_every_png_has_alpha_coverage(tmp_path):
    # render, compare and record: the scene's background colour, alpha = coverage
    assert main("render", "cube", "-o", str(tmp_path / "r.png"), "--size", "60x40") == 0
    assert main("compare", "cube", "-o", str(tmp_path / "c.png"), "--size", "60x40") == 0
    assert (
        main("record", "cube", "-o", str(tmp_path / "s.png"), "--frames", "2", "--size", "60x40")
        == 0
    )
    for name in ("r.png", "c.png", "s_000.png"):
        alpha = np.asarray(Image.open(tmp_path / name))[..., 3]
        assert (alpha == 0).any() and (alpha == 255).any(), name
        assert set(np.unique(alpha)) <= {0, 255}


def test_help_shows_defaults_and_the_viewer(capsys):
    with pytest.raises(SystemExit):
        main("--help")
    top = capsys.readouterr().out
    assert "termshade MODEL" in top and "q (quit)" in top
    with pytest.raises(SystemExit):
        main("render", "--help")
    text = " ".join(capsys.readouterr().out.split())
    for default in (
        "default: the scene's, 640x480",
        "default 180",
        "default: the material's, 20",
        "default 2.0",
    ):
        assert default in text


def test_samples_supersample_text_and_have_a_range(monkeypatch, capsys):
    outs = []
    for n in ("1", "3"):
        io_ = Stdio(monkeypatch)
        assert (
            main(
                "render",
                "sphere",
                "-o",
                "-",
                "--format",
                "ans",
                "--cols",
                "30",
                "--rows",
                "10",
                "--samples",
                n,
            )
            == 0
        )
        outs.append(io_.out.getvalue())
    assert outs[0] != outs[1]  # the edges are averaged
    assert main("render", "cube", "--samples", "5") == 2
    assert "--samples: 5 is out of range (1 to 4)" in capsys.readouterr().err
