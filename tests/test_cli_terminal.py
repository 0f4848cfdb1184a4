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


@pytest.mark.terminal
def test_on_a_terminal_auto_is_colour_and_sized_to_it():
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 20, 70, 0, 0))
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "termshade", "render", "sphere"],
            stdout=slave,
            stderr=subprocess.PIPE,
            env={**BASE_ENV, "COLORTERM": "truecolor", "TERM": "xterm-256color"},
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
    data = data.replace(b"\r\n", b"\n")
    assert b"\x1b[38;2;" in data
    assert "\u2580" in data.decode()  # half blocks by default
    assert data.count(b"\n") == 19  # rows - 1 (the prompt)
    screen = replay(data, 70, 20)
    lines = ["".join(screen.buffer[y][x].data for x in range(70)).rstrip() for y in range(19)]
    assert max(len(line) for line in lines) <= 70
    covered = np.array([[screen.buffer[y][x].data != " " for x in range(70)] for y in range(19)])
    assert covered.sum() > 50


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
