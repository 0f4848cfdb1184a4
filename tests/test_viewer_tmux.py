"""The viewer end to end in a real terminal: tmux.

Each test starts ``termshade view`` from a shell in a detached tmux session
on a private server (``tmux -L <unique socket>``), types keys with
``send-keys`` and reads the screen with ``capture-pane``. Everything waits by
polling with a deadline; nothing sleeps blindly.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
import uuid
from collections.abc import Callable

import pytest

pytestmark = [
    pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed"),
    pytest.mark.terminal,
    pytest.mark.slow,
]

PROMPT = "PROMPT$ "
COLS, ROWS = 160, 48
ENV = {"LANG": "C.UTF-8", "COLORTERM": "truecolor", "NO_COLOR": "", "FORCE_COLOR": ""}
WARM = """
import termshade
from dataclasses import replace
from termshade.viewer import Display, initial_state, compose, Screen, handle_key
scene = termshade.make_scene("teapot")
state = initial_state(scene, "half", ("half", "ascii", "braille"))
screen = Screen(16777216, 1)
for key in ["w", "c", "f", "s", "1", "2", "3", "g", "g", "g"]:
    state = handle_key(state, key)
    screen.frame(compose(scene, state, 60, 20, Display(tolerance=1)))
"""


class Tmux:
    """A private tmux server with one session running a shell."""

    def __init__(self) -> None:
        self.socket = f"termshade-test-{os.getpid()}-{uuid.uuid4().hex[:8]}"

    def cmd(self, *args: str) -> str:
        r = subprocess.run(
            ["tmux", "-L", self.socket, *args], capture_output=True, text=True, timeout=10
        )
        if r.returncode != 0:
            raise RuntimeError(f"tmux {' '.join(args)}: {r.stderr.strip()}")
        return r.stdout

    def start(self) -> None:
        env = [f"{k}={v}" for k, v in ENV.items()]
        args = ["new-session", "-d", "-s", "t", "-x", str(COLS), "-y", str(ROWS)]
        for e in env:
            args += ["-e", e]
        self.cmd(*args, "bash --norc --noprofile")
        self.cmd("set-option", "-t", "t", "status", "off")
        self.line(f"PS1='{PROMPT}'; clear")
        self.wait(lambda: self.text().strip() == PROMPT.strip(), "the shell prompt")

    def kill(self) -> None:
        subprocess.run(["tmux", "-L", self.socket, "kill-server"], capture_output=True)

    def keys(self, *keys: str) -> None:
        self.cmd("send-keys", "-t", "t", *keys)

    def line(self, text: str) -> None:
        self.cmd("send-keys", "-t", "t", "-l", text)
        self.cmd("send-keys", "-t", "t", "Enter")

    def text(self) -> str:
        return self.cmd("capture-pane", "-p", "-t", "t")

    def escapes(self) -> str:
        return self.cmd("capture-pane", "-p", "-e", "-t", "t")

    def flag(self, name: str) -> str:
        return self.cmd("display-message", "-p", "-t", "t", "#{" + name + "}").strip()

    def wait(self, cond: Callable[[], object], what: str, timeout: float = 15.0):
        end = time.monotonic() + timeout
        while True:
            got = cond()
            if got:
                return got
            if time.monotonic() > end:
                raise AssertionError(f"timed out waiting for {what}; screen:\n{self.text()}")
            time.sleep(0.03)


def status(t: Tmux) -> str:
    lines = t.text().rstrip("\n").split("\n")
    return lines[-1] if lines else ""


def picture(t: Tmux) -> list[str]:
    """The rows above the status line, with their colour escapes."""
    return t.escapes().rstrip("\n").split("\n")[:-1]


def block_count(t: Tmux) -> int:
    return sum(t.text().count(ch) for ch in "\u2580\u2584")


@pytest.fixture(scope="module", autouse=True)
def warm_cache():
    """Compile (or load) every numba kernel the viewer uses, once, outside the timings."""
    subprocess.run([sys.executable, "-c", WARM], check=True, timeout=600)


STARTUP = 60.0
"""Seconds a viewer may take to start: normally about 1, but a kernel edited
since the cache was warmed is compiled again."""


def start_viewer(args: str, env: str = "") -> Tmux:
    t = Tmux()
    t.start()
    t.line(f"{env}{sys.executable} -m termshade {args}")
    return t


@pytest.fixture
def viewer():
    t = start_viewer("view teapot")
    try:
        # "-- fps" until the meter has frames to measure: wait for a number
        t.wait(
            lambda: re.search(r"\d\.\d fps", status(t)) and block_count(t) > 200,
            "the model",
            STARTUP,
        )
        yield t
    finally:
        t.kill()


def exit_status(t: Tmux) -> int:
    t.line("echo status=$?")
    found = t.wait(lambda: re.search(r"^status=(\d+)", t.text(), re.M), "the exit status")
    return int(found[1])


def test_model_appears_full_screen_with_the_cursor_hidden(viewer):
    assert viewer.flag("alternate_on") == "1"
    assert viewer.flag("cursor_flag") == "0"
    s = status(viewer)
    assert s.startswith("shade phong | spec phong | light (")
    assert re.search(r"\| \d+ tris \| \d+\.\d fps \|", s)
    assert "\x1b[38;2;" in viewer.escapes()  # truecolor from COLORTERM


@pytest.mark.parametrize("key, word", [("w", "wire"), ("s", None), ("1", "flat"), ("3", None)])
def test_keys_change_the_screen(viewer, key, word):
    viewer.keys("Space")  # still light: only keys change it
    viewer.wait(lambda: "paused" in status(viewer), "pause")
    if key in ("s", "3"):  # from another mode first
        viewer.keys("w" if key == "s" else "1")
        viewer.wait(lambda: ("wire" if key == "s" else "flat") in status(viewer), "setup")
    before = picture(viewer)
    viewer.keys(key)
    viewer.wait(lambda: picture(viewer) != before, f"the picture to change on {key!r}")
    expect = word or {"s": "shade", "3": "phong"}[key]
    viewer.wait(lambda: expect in status(viewer), expect)


def test_the_light_moves_between_two_captures(viewer):
    first_status, first = status(viewer), picture(viewer)
    light = re.search(r"light \(([^)]*)\)", first_status)[1]
    viewer.wait(lambda: picture(viewer) != first, "the shading to change")
    viewer.wait(
        lambda: re.search(r"light \(([^)]*)\)", status(viewer))[1] != light,
        "the light position to change",
    )


def test_resizing_relays_the_picture(viewer):
    viewer.cmd("resize-window", "-t", "t", "-x", "100", "-y", "30")

    def relaid():
        lines = viewer.text().rstrip("\n").split("\n")
        if len(lines) != 30 or "fps" not in lines[-1] or any(len(x) > 100 for x in lines):
            return False
        cols = [i for line in lines[:-1] for i, ch in enumerate(line) if ch in "\u2580\u2584"]
        rows = [i for i, line in enumerate(lines[:-1]) if "\u2580" in line or "\u2584" in line]
        # centred in the new size (the old frame, clipped, is centred at column 80)
        return (
            cols
            and abs((min(cols) + max(cols)) / 2 - 50) < 8
            and abs((min(rows) + max(rows)) / 2 - 14.5) < 5
        )

    viewer.wait(relaid, "the picture re-laid at 100x30")
    viewer.cmd("resize-window", "-t", "t", "-x", "12", "-y", "3")
    viewer.wait(lambda: "terminal too" in viewer.text(), "the too-small message")
    viewer.cmd("resize-window", "-t", "t", "-x", str(COLS), "-y", str(ROWS))
    viewer.wait(lambda: block_count(viewer) > 200 and "fps" in status(viewer), "the model again")


@pytest.mark.parametrize("keys, code", [(("q",), 0), (("C-c",), 130), (("Escape",), 0)])
def test_quit_restores_the_main_screen(viewer, keys, code):
    viewer.keys(*keys)
    viewer.wait(lambda: viewer.flag("alternate_on") == "0", "the main screen")
    viewer.wait(lambda: viewer.text().rstrip().endswith(PROMPT.strip()), "the prompt")
    assert viewer.flag("cursor_flag") == "1"
    assert "\x1b[38;2" not in viewer.escapes()
    assert exit_status(viewer) == code


def test_no_arguments_open_the_viewer_on_the_teapot():
    t = start_viewer("")
    try:
        t.wait(lambda: "fps" in status(t) and block_count(t) > 200, "the model", STARTUP)
        assert "shade phong" in status(t) and t.flag("alternate_on") == "1"
        t.keys("q")
        t.wait(lambda: t.flag("alternate_on") == "0", "the main screen")
    finally:
        t.kill()


def test_a_c_locale_gets_ascii_glyphs():
    t = start_viewer("view sphere", env="env -u LC_ALL -u LC_CTYPE LANG=C ")
    try:
        t.wait(lambda: "fps" in status(t), "the status line", STARTUP)
        assert "| glyphs ascii |" in status(t)
        assert block_count(t) == 0
        t.keys("g", "w")  # the ramp, the only other set without UTF-8
        t.wait(lambda: "wire" in status(t) and "| glyphs ramp |" in status(t), "wire, ramp")
        assert block_count(t) == 0
        assert sum(t.text().count(ch) for ch in "%@#*+=") > 50
        t.keys("g")  # and back
        t.wait(lambda: "| glyphs ascii |" in status(t), "ascii again")
    finally:
        t.kill()


def test_ctrl_z_suspends_and_fg_resumes(viewer):
    viewer.keys("C-z")
    viewer.wait(lambda: viewer.flag("alternate_on") == "0", "the main screen")
    viewer.wait(lambda: "Stopped" in viewer.text(), "the job to stop")
    assert viewer.flag("cursor_flag") == "1"
    viewer.line("fg")
    viewer.wait(lambda: viewer.flag("alternate_on") == "1", "the alternate screen again")
    viewer.wait(lambda: block_count(viewer) > 200 and "fps" in status(viewer), "the model again")
    assert viewer.flag("cursor_flag") == "0"
    viewer.keys("q")
    viewer.wait(lambda: viewer.flag("alternate_on") == "0", "the main screen")


def test_compare_is_the_viewer_in_compare_mode():
    # `termshade compare` on a terminal: the panels with the viewer's status line and
    # keys; v goes on to the next comparison, q restores the main screen
    t = start_viewer("compare prism --what specular")
    try:
        t.wait(
            lambda: "compare specular" in status(t) and "fps" in status(t), "the panels", STARTUP
        )
        assert t.flag("alternate_on") == "1"
        assert "Phong r.v" in t.text() and "Blinn n.h" in t.text()
        t.keys("v")
        t.wait(lambda: "compare terms" in status(t), "the next comparison")
        assert "ambient" in t.text() and "diffuse" in t.text()
        t.keys("q")
        t.wait(lambda: t.flag("alternate_on") == "0", "the main screen")
        assert exit_status(t) == 0
    finally:
        t.kill()
