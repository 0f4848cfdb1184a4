"""``termshade render`` to a terminal: colour, glyph sets, the colour decision, pipes, .ans."""

from __future__ import annotations

import fcntl
import os
import struct
import subprocess
import sys
import termios

import numpy as np
import pyte
import pytest

import termshade
from termshade.output.cells import cells_half

BASE_ENV = {
    k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "FORCE_COLOR", "COLORTERM", "TERM")
}
BASE_ENV["LANG"] = "C.UTF-8"


def run(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "termshade", "render", *args],
        capture_output=True,
        env={**BASE_ENV, **(env or {})},
        timeout=120,
    )


def replay(data: bytes, cols: int, rows: int) -> pyte.Screen:
    screen = pyte.Screen(cols, rows)
    pyte.ByteStream(screen).feed(data.replace(b"\n", b"\r\n"))
    return screen


def test_piped_auto_is_plain_text():
    r = run("sphere", "--cols", "40", "--rows", "12", env={"COLORTERM": "truecolor"})
    assert r.returncode == 0, r.stderr
    assert b"\x1b" not in r.stdout
    assert r.stdout.decode().count("\n") == 12
    assert set(r.stdout.decode()) <= set(" \n.,:-=+*#%@")  # the ascii ramp


@pytest.mark.parametrize(
    "env, mode, escape",
    [
        ({}, "always", b"\x1b[38;5;"),  # TERM unset: 16 colours...
        ({"TERM": "xterm-256color"}, "always", b"\x1b[38;5;"),
        ({"COLORTERM": "truecolor"}, "always", b"\x1b[38;2;"),
        ({"COLORTERM": "24bit", "NO_COLOR": "1"}, "always", b"\x1b[38;2;"),  # the flag wins
        ({"FORCE_COLOR": "1", "COLORTERM": "truecolor"}, "auto", b"\x1b[38;2;"),
        ({"FORCE_COLOR": "1", "NO_COLOR": "1"}, "auto", None),
        ({"FORCE_COLOR": "1", "TERM": "dumb"}, "auto", None),
        ({"COLORTERM": "truecolor"}, "never", None),
    ],
)
def test_colour_decision(env, mode, escape):
    r = run("sphere", "--cols", "30", "--rows", "10", "--color", mode, env=env)
    assert r.returncode == 0, r.stderr
    if escape is None:
        assert b"\x1b" not in r.stdout
    elif env.get("TERM", "").endswith("256color") or "COLORTERM" in env:
        assert escape in r.stdout
    else:
        assert b"\x1b[3" in r.stdout and b"38;" not in r.stdout  # 16 colours: 30-37/90-97


@pytest.mark.parametrize(
    "depth, part", [("16", b"\x1b[9"), ("256", b"38;5;"), ("truecolor", b"38;2;")]
)
def test_color_depth_option(depth, part):
    r = run("sphere", "--cols", "30", "--rows", "10", "--color", "always", "--color-depth", depth)
    assert part in r.stdout


def test_half_block_colour_frame_replays_to_the_render():
    cols, rows = 48, 14
    r = run(
        "sphere",
        "--cols",
        str(cols),
        "--rows",
        str(rows),
        "--color",
        "always",
        "--color-depth",
        "truecolor",
        "--glyphs",
        "half",
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(b"\x1b[0m") and r.stdout.endswith(b"\n")
    assert r.stdout.count(b"\n") == rows
    assert b"\x1b[2J" not in r.stdout and b"H" not in r.stdout.replace(b"\xe2\x96\x80", b"")
    scene = termshade.make_scene("sphere")
    from termshade.output.present import Target, render_for

    # the still frame is supersampled (Target.samples), then drawn in half blocks
    frame = render_for(scene, Target(kind="lines", glyphs="half", cols=cols, rows=rows))
    cells = cells_half(frame.color, frame.mask)
    screen = replay(r.stdout, cols, rows + 1)
    for y in range(rows):
        for x in range(cols):
            ch = screen.buffer[y][x]
            assert ord(ch.data) == cells.chars[y, x]
            if cells.has_fg[y, x]:
                assert ch.fg == "".join(f"{int(c):02x}" for c in cells.fg[y, x])
            else:
                assert ch.fg == "default"
            if cells.has_bg[y, x]:
                assert ch.bg == "".join(f"{int(c):02x}" for c in cells.bg[y, x])
            else:
                assert ch.bg == "default"


def test_every_row_ends_in_the_default_style():
    r = run("teapot", "--cols", "60", "--rows", "20", "--color", "always", "--color-depth", "256")
    for line in r.stdout.split(b"\n")[:-1]:
        if b"\x1b[38" in line or b"\x1b[48" in line:
            assert line.endswith(b"\x1b[0m")


def test_braille_glyphs():
    r = run("sphere", "--cols", "30", "--rows", "10", "--mode", "wire", "--glyphs", "braille")
    text = r.stdout.decode()
    assert any(0x2800 < ord(ch) <= 0x28FF for ch in text)
    assert "\x1b" not in text


def test_long_ramp_uses_more_characters():
    short = set(run("sphere", "--cols", "80", "--rows", "30").stdout.decode())
    long = set(run("sphere", "--cols", "80", "--rows", "30", "--ramp", "long").stdout.decode())
    assert len(long) > len(short)


def test_ans_file_holds_the_terminal_bytes(tmp_path):
    env = {"COLORTERM": "truecolor"}
    out = tmp_path / "t.ans"
    r = run("teapot", "--cols", "50", "--rows", "16", "-o", str(out), env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout == b""
    shown = run("teapot", "--cols", "50", "--rows", "16", "--color", "always", env=env)
    assert out.read_bytes() == shown.stdout
    assert b"\x1b[38;2;" in out.read_bytes()


def test_closed_pipe_ends_quietly():
    cmd = (
        f"{sys.executable} -m termshade render teapot --cols 400 --rows 300 "
        f"--color always | head -1 > /dev/null; echo ${{PIPESTATUS[0]}}"
    )
    r = subprocess.run(
        ["bash", "-c", cmd], capture_output=True, text=True, env=BASE_ENV, timeout=120
    )
    assert r.stdout.strip() == "0"
    assert r.stderr == ""


def on_a_pty(args: list[str], env: dict[str, str], cols: int = 70, rows: int = 20) -> bytes:
    """What ``termshade render ARGS`` writes to a pty of ``cols`` x ``rows``."""
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "termshade", "render", *args],
            stdout=slave,
            stderr=subprocess.PIPE,
            env={**BASE_ENV, **env},
        )
        os.close(slave)
        slave = -1
        data = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            data += chunk
        _, err = proc.communicate(timeout=120)  # (closes the pipe)
        assert proc.returncode == 0, err
    finally:
        os.close(master)
        if slave >= 0:
            os.close(slave)
    return data.replace(b"\r\n", b"\n")


@pytest.mark.terminal
def test_on_a_terminal_auto_is_colour_and_sized_to_it():
    data = on_a_pty(["sphere"], {"COLORTERM": "truecolor", "TERM": "xterm-256color"})
    assert b"\x1b[38;2;" in data
    assert "\u2580" in data.decode()  # half blocks by default
    assert data.count(b"\n") == 19  # rows - 1 (the prompt)
    screen = replay(data, 70, 20)
    lines = ["".join(screen.buffer[y][x].data for x in range(70)).rstrip() for y in range(19)]
    assert max(len(line) for line in lines) <= 70
    covered = np.array([[screen.buffer[y][x].data != " " for x in range(70)] for y in range(19)])
    assert covered.sum() > 50


@pytest.mark.terminal
def test_a_still_on_a_sextant_terminal_is_drawn_in_mosaics():
    # foot draws sextants and block elements itself: render's default there is mosaic,
    # sextants with eighths, halves and quadrants; the viewer keeps sextants (live)
    data = on_a_pty(["teapot"], {"COLORTERM": "truecolor", "TERM": "foot"}).decode()
    codes = {ord(ch) for ch in data}
    assert any(0x1FB00 <= c <= 0x1FB3B for c in codes)  # sextants
    eighths = {0x2581, 0x2582, 0x2583, 0x2585, 0x2586, 0x2587, 0x2589, 0x258A, 0x258B}
    assert codes & (eighths | {0x258D, 0x258E, 0x258F, 0x2594, 0x2595})  # blocks too


@pytest.mark.parametrize("args", [["view"], [], ["view", "sphere", "--fps", "30"]])
def test_viewer_needs_a_terminal(args):
    r = subprocess.run(
        [sys.executable, "-m", "termshade", *args],
        capture_output=True,
        text=True,
        stdin=subprocess.DEVNULL,
        env=BASE_ENV,
        timeout=120,
    )
    assert r.returncode == 2
    assert r.stderr == (
        "termshade: error: the viewer needs a terminal (standard input is not a tty)\n"
    )
    assert r.stdout == ""


def test_terminal_size_follows_shutil(monkeypatch):
    """COLUMNS and LINES first, then the terminal, else 80 x 25, as
    shutil.get_terminal_size (which the CLI no longer imports)."""
    import io
    import shutil

    from termshade.cli.common import terminal_size

    master, slave = os.openpty()
    try:
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 33, 111, 0, 0))
        with os.fdopen(os.dup(slave), "w") as tty:
            cases = [({}, (111, 33)), ({"COLUMNS": "70"}, (70, 33)), ({"LINES": "9"}, (111, 9))]
            cases += [({"COLUMNS": "x", "LINES": "-4"}, (111, 33))]
            cases += [({"COLUMNS": "70", "LINES": "9"}, (70, 9))]
            for env, want in cases:
                monkeypatch.delenv("COLUMNS", raising=False)
                monkeypatch.delenv("LINES", raising=False)
                for k, v in env.items():
                    monkeypatch.setenv(k, v)
                assert terminal_size(tty) == want
                monkeypatch.setattr(sys, "__stdout__", tty)
                assert tuple(shutil.get_terminal_size((80, 25))) == want
    finally:
        os.close(master)
        os.close(slave)
    monkeypatch.delenv("COLUMNS", raising=False)
    monkeypatch.delenv("LINES", raising=False)
    assert terminal_size(io.StringIO()) == (80, 25)  # no terminal: the fallback


@pytest.mark.terminal
def test_a_terminal_without_utf8_gets_ascii_by_default():
    # LANG=C (Python coerces LC_CTYPE to C.UTF-8 for itself; that is not the
    # terminal's locale): coloured ASCII, as the viewer does; a file stays UTF-8
    env = {"COLORTERM": "truecolor", "TERM": "xterm-256color", "LANG": "C"}
    data = on_a_pty(["teapot"], {**env, "LC_ALL": "", "LC_CTYPE": ""})
    assert b"\x1b[38;2;" in data and max(data) < 0x80
    assert sum(ch not in b" \n" for ch in data) > 200  # a picture, not blanks


def test_help_wraps_at_the_width_shutil_gives(monkeypatch):
    """argparse's width (shutil's columns less 2), from COLUMNS, the terminal or 80,
    without importing shutil (help_width)."""
    import shutil

    from termshade.cli.options import help_width

    master, slave = os.openpty()
    try:
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 33, 111, 0, 0))
        with os.fdopen(os.dup(slave), "w") as tty:
            monkeypatch.setattr(sys, "__stdout__", tty)
            for env in ({}, {"COLUMNS": "70"}, {"COLUMNS": "x"}, {"COLUMNS": "-3"}):
                monkeypatch.delenv("COLUMNS", raising=False)
                for k, v in env.items():
                    monkeypatch.setenv(k, v)
                assert help_width() == shutil.get_terminal_size().columns - 2, env
        monkeypatch.delenv("COLUMNS", raising=False)
        with open(os.devnull, "w") as null:  # not a terminal: 80
            monkeypatch.setattr(sys, "__stdout__", null)
            assert help_width() == shutil.get_terminal_size().columns - 2 == 78
    finally:
        os.close(master)
        os.close(slave)


def test_a_command_does_not_import_shutil(tmp_path):
    code = (
        "import sys; from termshade.cli import main; "
        f"main(['render', 'cube', '--size', '32x24', '-o', {str(tmp_path / 'x.png')!r}]); "
        "print('shutil' in sys.modules, 'bz2' in sys.modules)"
    )
    # a warm start's path (a cold one starts the background compile, with subprocess;
    # numba, which the suite's processes are pinned to, imports shutil itself)
    env = {k: v for k, v in BASE_ENV.items() if k != "TERMSHADE_KERNELS"}
    env["TERMSHADE_COMPILE"] = "0"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    assert out.stdout.split() == ["False", "False"]


def test_a_warm_start_does_not_import_pathlib(tmp_path):
    """pathlib (with urllib.parse and ipaddress) is 6-8 ms of a start: the paths of the
    caches, the kept teapot and the PNG written are strings."""
    code = (
        "import sys; from termshade.cli import main; "
        f"main(['render', 'teapot', '--size', '32x24', '-o', {str(tmp_path / 'x.png')!r}]); "
        "print('pathlib' in sys.modules)"
    )
    env = {k: v for k, v in BASE_ENV.items() if k != "TERMSHADE_KERNELS"}
    env |= {"TERMSHADE_COMPILE": "0", "XDG_CACHE_HOME": str(tmp_path / "cache")}
    env |= {"TERMSHADE_MESH_CACHE": "1", "TERMSHADE_TABLE_CACHE": "1"}  # as a user has them
    runs = [
        subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
        ).stdout.split()
        for _ in range(2)
    ]
    # the first start parses the teapot's OBJ file (the parsers take Paths) and keeps it
    assert runs == [["True"], ["False"]]
    assert (tmp_path / "x.png").stat().st_size > 100
