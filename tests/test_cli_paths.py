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
from termshade.errors import MeshError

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
        (["view", "cube", "--fps", "0"], "--fps: 0 is out of range (above 0, at most 1000)"),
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
    out = capsys.readouterr().out
    assert out.startswith("usage: termshade render [-h]")  # not the top usage's words
    text = " ".join(out.split())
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


# ------------------------------------------------------- every numeric option has a range


def _shown(x: float) -> str:
    """A bound as the help writes it: 4096, 0.25, 1e300."""
    text = f"{x:g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def numeric_options():
    """(command, action) for every option of every command whose value is parsed by a
    type (a number, a vector, a size): from the parser itself, so a new one is tested."""
    import argparse

    from termshade.cli.options import build_parser

    parser = build_parser()
    subs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subs.choices.items():
        for action in sub._actions:
            if action.type is not None or (
                action.choices and all(isinstance(c, int) for c in action.choices)
            ):
                yield name, action


def outside(bounds) -> list[str]:
    """Values just outside ``(lo, hi, open_lo)``, and the non-numbers."""
    lo, hi, open_lo = bounds

    def text(v: float) -> str:
        return str(int(v)) if abs(v) < 1e15 and v == int(v) else repr(float(v))

    below = lo if open_lo else (lo - 1 if abs(lo) < 1e15 else -2 * abs(lo))
    above = hi + 1 if abs(hi) < 1e15 else 2 * hi
    return ["inf", "-inf", "nan", text(below), text(above)]


NEEDS = {"record": ["-o", "x.gif"]}


def test_every_numeric_option_has_a_documented_checked_range(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    seen = set()
    for command, action in numeric_options():
        option = action.option_strings[-1] if action.option_strings else action.dest
        bounds = getattr(action.type, "bounds", None)
        assert bounds is not None, f"{command} {option}: no range (give its type .bounds)"
        seen.add(option)
        if isinstance(bounds, str):  # checked later, against the mesh or the image
            assert bounds in ("the mesh", "the image"), (command, option)
            continue
        lo, hi, _ = bounds
        for b in (lo, hi):
            forms = {_shown(b), str(int(b)) if abs(b) < 1e16 and b == int(b) else _shown(b)}
            assert any(f in action.help for f in forms), f"{command} {option}: help lacks {b}"
        for value in outside(bounds):
            if action.type.__name__ == "triple":
                value = f"{value},0,0"
            elif action.type.__name__ == "size":
                value = f"{value}x10"
            status = main(command, "cube", *NEEDS.get(command, []), action.option_strings[0], value)
            err = capsys.readouterr().err
            assert status == 2, (command, option, value, err)
            assert err.startswith(f"termshade: error: argument {'/'.join(action.option_strings)}")
            assert err.count("\n") == 1, err
    assert {"--time", "--light", "--exponent", "--face", "--pixel", "--tolerance"} <= seen
    assert not list(tmp_path.iterdir())  # nothing written


def test_negative_numbers_are_values_of_every_numeric_option(capsys):
    from termshade.cli.options import NUMBER_OPTIONS, VECTOR_OPTIONS

    options = {o for _, a in numeric_options() for o in a.option_strings if o.startswith("--")}
    assert options <= set(NUMBER_OPTIONS + VECTOR_OPTIONS)
    assert main("render", "cube", "--time", "-1e3", "-o", os.devnull) == 0
    assert main("render", "cube", "--time", "-inf", "-o", os.devnull) == 2
    assert "argument --time: -inf is out of range (-1e300 to 1e300)" in capsys.readouterr().err


@pytest.mark.parametrize(
    "args, says",
    [
        (["--face", "12"], "face 12: the mesh has faces 0 to 11"),
        (["--face", "-1"], "face -1: the mesh has faces 0 to 11"),
        (["--pixel", "640,0"], "pixel 640,0: outside the 640x480 image"),
        (["--pixel", "3,-1", "--size", "8x8"], "pixel 3,-1: outside the 8x8 image"),
    ],
)
def test_face_and_pixel_are_checked_against_the_mesh_and_the_image(args, says, capsys):
    assert main("explain", "cube", *args) == 2
    assert capsys.readouterr().err == f"termshade: error: {says}\n"


# ------------------------------------------------------- named pipes, devices, stdin


def test_a_named_pipe_as_the_model_is_read_as_a_stream(tmp_path, capsys):
    import threading

    fifo = tmp_path / "model"  # no extension: the format from its first bytes
    os.mkfifo(fifo)

    def write(data: bytes) -> threading.Thread:
        def run():
            with open(fifo, "wb") as f:
                f.write(data)

        thread = threading.Thread(target=run)
        thread.start()
        return thread

    out = tmp_path / "x.npy"
    for data in (PLY, OBJ):
        writer = write(data)
        assert main("render", str(fifo), "-o", str(out), "--size", "16x12") == 0
        writer.join()
        assert np.load(out).shape == (12, 16, 3) and (np.load(out) > 0).any()
    writer = write(b"v 0 0 0\nf 1 2 3\n")  # its errors name the pipe and the line
    assert main("render", str(fifo), "-o", os.devnull) == 2
    writer.join()
    assert capsys.readouterr().err.startswith(f"termshade: error: {fifo}:2: f: ")


def test_a_named_pipe_without_a_writer_is_an_error_not_a_hang(tmp_path, capsys, monkeypatch):
    import time

    from termshade.io import stream

    monkeypatch.setattr(stream, "PIPE_WAIT", 0.3)
    monkeypatch.setattr(stream.read_pipe, "__defaults__", (stream.STREAM_LIMIT, 0.3, MeshError))
    fifo = tmp_path / "m.obj"
    os.mkfifo(fifo)
    start = time.perf_counter()
    assert main("render", str(fifo), "-o", os.devnull) == 2
    assert time.perf_counter() - start < 5
    assert capsys.readouterr().err == (
        f"termshade: error: {fifo}: nothing came through the named pipe in 0.3 s "
        "(is anything writing to it?)\n"
    )
    keep = os.open(fifo, os.O_RDWR | os.O_NONBLOCK)  # a writer that writes nothing
    monkeypatch.setattr(stream, "NOTE_AFTER", 0.1)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)  # a terminal: told what it waits for
    try:
        assert main("render", str(fifo), "-o", os.devnull) == 2
    finally:
        os.close(keep)
    assert capsys.readouterr().err == (
        f"termshade: waiting for something to write to {fifo}\n"
        f"termshade: error: {fifo}: nothing came through the named pipe in 0.3 s "
        "(is anything writing to it?)\n"
    )


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "/dev/null"])
def test_a_device_as_the_model_or_the_scene_is_refused_at_once(device, tmp_path, capsys):
    import time
    import tracemalloc

    link = tmp_path / "zero.obj"  # behind a name with a mesh extension too
    link.symlink_to(device)
    for args in (["render", device], ["render", str(link)], ["render", "--scene", device]):
        tracemalloc.start()
        start = time.perf_counter()
        try:
            status = main(*args, "-o", os.devnull)
        finally:
            seconds = time.perf_counter() - start
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
        err = capsys.readouterr().err
        assert status == 2 and seconds < 1.0 and peak < 8 << 20, (args, seconds, peak)
        shown = link if str(link) in args else device
        assert err == (
            f"termshade: error: {shown}: not a regular file (a character device); "
            "give a file, a named pipe or '-'\n"
        )


def test_a_named_pipe_as_the_scene_file(tmp_path):
    import threading

    fifo = tmp_path / "scene"
    os.mkfifo(fifo)
    out = tmp_path / "x.npy"

    def run():
        with open(fifo, "wb") as f:
            f.write(b'[model]\nsource = "cube"\n[image]\nwidth = 8\nheight = 6\n')

    writer = threading.Thread(target=run)
    writer.start()
    assert main("render", "--scene", str(fifo), "-o", str(out)) == 0
    writer.join()
    assert np.load(out).shape == (6, 8, 3)


def test_a_terminal_as_standard_input_is_refused(monkeypatch, capsys):
    Stdio(monkeypatch, OBJ)
    monkeypatch.setattr(sys.stdin, "isatty", lambda: True)
    assert main("render", "-", "-o", os.devnull) == 2
    assert capsys.readouterr().err == (
        "termshade: error: -: standard input is a terminal (give a mesh, e.g. < model.obj)\n"
    )


@pytest.mark.parametrize("mark, codec", [(b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be")])
def test_a_utf16_mesh_on_standard_input_is_sniffed_and_read(monkeypatch, mark, codec):
    io_ = Stdio(monkeypatch, mark + PLY.decode().encode(codec))
    assert main("render", "-", "-o", "-", "--format", "npy", "--size", "16x12") == 0
    assert (np.load(io.BytesIO(io_.out.getvalue())) > 0).any()


# ------------------------------------------------------- compare and record to streams


def test_compare_writes_a_png_to_standard_output_dev_null_and_a_pipe(monkeypatch, capsys):
    io_ = Stdio(monkeypatch)
    assert main("compare", "cube", "-o", "-", "--size", "20x16") == 0
    img = Image.open(io.BytesIO(io_.out.getvalue()))
    assert img.format == "PNG" and img.height > 16
    assert main("compare", "cube", "-o", os.devnull, "--size", "20x16") == 0
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize(
    "extra, starts",
    [([], b"GIF89a"), (["--format", "cast"], b'{"version": 2'), (["--format", "txt"], None)],
)
def test_record_writes_a_stream_in_the_format_asked_for(monkeypatch, capsys, extra, starts):
    io_ = Stdio(monkeypatch)
    args = ["--frames", "2", "--size", "16x12", "--cols", "12", "--rows", "4", *extra]
    assert main("record", "cube", "-o", "-", *args) == 0
    data = io_.out.getvalue()
    if starts is None:  # two text frames, a form feed line between them
        assert data.count(b"\f\n") == 1 and data.count(b"\n") == 9  # 4 + 1 + 4 lines
    else:
        assert data.startswith(starts)
    assert main("record", "cube", "-o", os.devnull, *args) == 0
    assert capsys.readouterr().err == ""


def test_a_png_sequence_needs_file_names(tmp_path, capsys):
    from termshade.api import make_scene
    from termshade.errors import UsageError
    from termshade.record import record

    with pytest.raises(UsageError, match="a PNG sequence needs a file name"):
        record(make_scene("cube"), "-", frames=2, kind="png")
    assert main("record", "cube", "-o", "-", "--format", "png") == 2
    assert "invalid choice: 'png'" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["x.png", "./x.png", "x.png/", "x.png/.", "d/../x.png"])
def test_output_names_are_read_as_pathlib_reads_them(name, tmp_path, monkeypatch):
    """The PNG's temporary file and its suffix come from the name as pathlib would read
    it (termshade no longer imports pathlib for them)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "d").mkdir()
    assert main("render", "cube", "--size", "8x6", "-o", name) == 0
    assert (tmp_path / "x.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "x.png"]  # no temporary left
