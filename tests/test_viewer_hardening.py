"""The viewer under hostile terminal conditions (issue 5): a 1x1 terminal, rapid
resizing, its output pipe closed, background/foreground, no tty, LANG=C.

Uses the tmux harness of ``test_viewer_tmux``; after each ordeal the shell
prompt is back on the main screen with the cursor visible.
"""

from __future__ import annotations

import random
import re
import subprocess
import sys
import time

from test_viewer_tmux import (  # noqa: F401
    STARTUP,
    Tmux,
    block_count,
    exit_status,
    pytestmark,
    start_viewer,
    status,
    viewer,
    warm_cache,
)


def running(t: Tmux) -> Tmux:
    t.wait(lambda: "fps" in status(t) and block_count(t) > 100, "the model", STARTUP)
    return t


def restored(t: Tmux) -> None:
    assert t.flag("alternate_on") == "0"
    assert t.flag("cursor_flag") == "1"


def quit_cleanly(t: Tmux) -> None:
    t.keys("q")
    t.wait(lambda: t.flag("alternate_on") == "0", "the main screen")
    assert exit_status(t) == 0
    restored(t)


def test_a_one_by_one_terminal_and_back():
    t = start_viewer("view teapot")
    try:
        running(t)
        t.cmd("resize-window", "-t", "t", "-x", "1", "-y", "1")
        time.sleep(0.5)  # let it draw a few frames at 1x1
        assert t.flag("alternate_on") == "1"  # still running, not crashed
        t.cmd("resize-window", "-t", "t", "-x", "100", "-y", "30")
        t.wait(lambda: "fps" in status(t) and block_count(t) > 50, "the picture again")
        quit_cleanly(t)
    finally:
        t.kill()


def test_rapid_resizing_in_a_loop():
    t = start_viewer("view teapot")
    try:
        running(t)
        rng = random.Random(5)
        for _ in range(40):
            t.cmd(
                "resize-window",
                "-t",
                "t",
                "-x",
                str(rng.randint(1, 200)),
                "-y",
                str(rng.randint(1, 60)),
            )
        t.cmd("resize-window", "-t", "t", "-x", "120", "-y", "40")
        t.wait(
            lambda: "fps" in status(t) and len(t.text().split("\n")[0]) <= 120,
            "a picture laid out for 120x40",
        )
        quit_cleanly(t)
    finally:
        t.kill()


def test_output_pipe_closed_under_it():
    # standard output is a pipe that is closed after the first bytes: the viewer
    # says it needs a terminal, or stops quietly; the terminal is left as it was
    t = Tmux()
    t.start()
    try:
        t.line(
            f"{sys.executable} -m termshade view teapot | head -c 10 >/dev/null; "
            "echo status=${PIPESTATUS[0]}"
        )
        found = t.wait(
            lambda: re.search(r"^status=(\d+)", t.text(), re.M), "the exit status", STARTUP
        )
        assert int(found[1]) in (0, 2)
        assert "Traceback" not in t.text()
        restored(t)
    finally:
        t.kill()


def test_background_and_foreground_twice(viewer):
    for _ in range(2):
        viewer.keys("C-z")
        viewer.wait(lambda: viewer.flag("alternate_on") == "0", "the main screen")
        restored(viewer)
        viewer.line("fg")
        viewer.wait(
            lambda: viewer.flag("alternate_on") == "1" and "fps" in status(viewer),
            "the viewer again",
        )
    quit_cleanly(viewer)


def test_standard_input_not_a_terminal():
    r = subprocess.run(
        [sys.executable, "-m", "termshade", "view", "teapot"],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2
    assert r.stderr.startswith("termshade: error: ") and r.stderr.count("\n") == 1
    assert "terminal" in r.stderr


def test_lang_c_means_ascii_only_and_a_clean_exit():
    t = start_viewer("view teapot", env="LANG=C LC_ALL=C ")
    try:
        t.wait(lambda: "fps" in status(t), "the viewer", STARTUP)
        text = t.text()
        assert all(ord(ch) < 128 for ch in text), "non-ASCII glyph under LANG=C"
        quit_cleanly(t)
    finally:
        t.kill()
