"""`termshade render` on a terminal that tells its background colour: edges fitted
against it, supersampled within a budget (cli/render.over_background)."""

import pytest

from termshade.cli.render import over_background
from termshade.graphics import Pixels
from termshade.output.present import SAMPLE_BUDGET, Target, still_samples


def lines(glyphs="sextant", cols=80, rows=24, depth=16777216):
    return Target(kind="lines", glyphs=glyphs, depth=depth, cols=cols, rows=rows)


@pytest.mark.parametrize(
    "glyphs, cols, rows, samples",
    [
        # 80x24 sextants: 160 x 72 = 11,520 pixels; 9x is 103,680 <= 120,000: 3
        ("sextant", 80, 24, 3),
        # 160x48 sextants: 46,080; 4x is 184,320 > 120,000: 1
        ("sextant", 160, 48, 1),
        # 160x48 half blocks: 15,360; 9x 138,240 > 120,000, 4x 61,440: 2
        ("half", 160, 48, 2),
    ],
)
def test_still_samples_within_the_budget(glyphs, cols, rows, samples):
    assert SAMPLE_BUDGET == 120_000
    assert still_samples(lines(glyphs, cols, rows)) == samples


def test_a_told_background_is_used_and_supersampled(monkeypatch):
    monkeypatch.delenv("TMUX", raising=False)
    monkeypatch.setenv("TERM", "xterm-kitty")
    told = Pixels(background=(18, 18, 18))
    target = over_background(lines(), told, None, "shade")
    assert target.background == pytest.approx((18 / 255,) * 3)
    assert target.samples == 3
    assert over_background(lines(), told, 2, "shade").samples == 2  # --samples 2
    assert over_background(lines(), Pixels(), None, "shade") == lines()  # not told
    assert over_background(lines(depth=0), told, None, "shade") == lines(depth=0)


def test_inside_tmux_the_answer_is_not_the_outer_terminals(monkeypatch):
    monkeypatch.setenv("TMUX", "/tmp/tmux-0/default,1,0")
    told = Pixels(background=(18, 18, 18))
    assert over_background(lines(), told, None, "shade") == lines()


def run_on_pty(answer: bytes) -> bytes:
    """``termshade render teapot`` on a pty whose far end answers the probe with
    ``answer`` (then DA1); everything it wrote."""
    import os
    import select
    import subprocess
    import sys

    master, slave = os.openpty()
    env = {k: v for k, v in os.environ.items() if k not in ("TMUX", "COLORTERM", "NO_COLOR")}
    env.update(TERM="xterm-256color", TERMSHADE_PIXELS="auto")
    argv = [sys.executable, "-m", "termshade", "render", "teapot", "--cols", "40"]
    argv += ["--rows", "12", "--glyphs", "sextant", "--color-depth", "truecolor"]
    proc = subprocess.Popen(argv, stdin=slave, stdout=slave, stderr=subprocess.PIPE, env=env)
    os.close(slave)
    out, answered = bytearray(), False
    try:
        while True:
            ready, _, _ = select.select([master], [], [], 30)
            if not ready:
                break
            try:
                chunk = os.read(master, 65536)
            except OSError:  # the far end closed: the process is gone
                break
            if not chunk:
                break
            out += chunk
            if not answered and b"\x1b[c" in out:
                os.write(master, answer + b"\x1b[?62;22c")
                answered = True
    finally:
        proc.wait(timeout=60)
        os.close(master)
        err = proc.stderr.read() if proc.stderr else b""
        if proc.stderr:
            proc.stderr.close()
    assert proc.returncode == 0, err
    return bytes(out)


def test_render_on_a_terminal_that_tells_its_background():
    told = run_on_pty(b"\x1b]11;rgb:1212/1212/1212\x1b\\")
    silent = run_on_pty(b"")
    picture = told[told.index(b"\x1b[?62;22c") :] if b"\x1b[?62;22c" in told else told
    # edge cells now draw the told background explicitly where the model leaves them
    assert b"48;2;18;18;18" in picture or b";18;18;18m" in picture
    assert b";18;18;18m" not in silent
    assert told != silent
