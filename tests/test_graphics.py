"""Detection of the terminal's pixel protocol: answers parsed, choices, a real pty."""

from __future__ import annotations

import fcntl
import os
import struct
import termios
import threading
import time

import pytest

from termshade import graphics
from termshade.errors import UsageError
from termshade.graphics import Answers, choose, parse

KITTY_OK = b"\x1b_Gi=31;OK\x1b\\"
DA1_SIXEL = b"\x1b[?62;4;6;22c"


def test_parse_every_answer():
    data = (
        KITTY_OK
        + b"\x1b[4;768;1280t"  # window: height; width
        + b"\x1b[6;20;10t"  # cell
        + b"\x1b[?1;0;256S"  # XTSMGRAPHICS registers
        + b"\x1b[?2;0;1000;800S"  # geometry
        + b"\x1bP1+r524742=382F382F38\x1b\\"  # XTGETTCAP RGB=8/8/8
        + b"\x1b]11;rgb:ffff/8080/0000\x1b\\"  # OSC 11, 16 bits per channel
        + DA1_SIXEL
    )
    answers, typed = parse(data)
    assert typed == b""
    assert answers == Answers(
        answered=True,
        kitty=True,
        sixel=True,
        window=(1280, 768),
        cell=(10, 20),
        registers=256,
        geometry=(1000, 800),
        rgb=True,
        background=(255, 128, 0),
    )


def test_parse_keeps_the_users_typing_and_reads_refusals():
    data = b"q" + b"\x1b_Gi=31;ENOTSUPPORTED:no\x1b\\" + b"j" + b"\x1bP0+r524742\x1b\\"
    data += b"\x1b[?1;3;0S" + b"\x1b]11;rgb:1f/13/08\x07" + b"\x1b[?1;2c" + b"k"
    answers, typed = parse(data)
    assert typed == b"qjk"
    assert not answers.kitty and not answers.sixel and not answers.rgb
    assert answers.registers is None  # status 3: failure
    assert answers.background == (0x1F, 0x13, 0x08)  # 8-bit channels as they are
    assert answers.answered


def test_parse_nothing():
    assert parse(b"") == (Answers(), b"")


@pytest.mark.parametrize(
    ("answers", "env", "passthrough", "expected"),
    [
        (Answers(kitty=True, sixel=True), {}, False, ("kitty", False)),
        (Answers(sixel=True), {}, False, ("sixel", False)),
        (Answers(), {"TERM_PROGRAM": "iTerm.app"}, False, ("iterm", False)),
        (Answers(), {"LC_TERMINAL": "iTerm2"}, False, ("iterm", False)),
        (Answers(), {"TERM": "xterm-256color"}, False, ("", False)),
        (Answers(kitty=True), {"TMUX": "/tmp/t,1,0"}, False, ("", False)),
        (Answers(), {"TMUX": "/tmp/t,1,0", "KITTY_WINDOW_ID": "1"}, True, ("kitty", True)),
        (Answers(), {"TMUX": "/tmp/t,1,0", "KITTY_WINDOW_ID": "1"}, False, ("", False)),
        (Answers(sixel=True), {"TMUX": "/tmp/t,1,0"}, False, ("sixel", False)),
    ],
)
def test_choose(answers, env, passthrough, expected):
    assert choose(answers, env, passthrough) == expected


def test_requested():
    assert graphics.requested(None, {}) == "auto"
    assert graphics.requested(None, {"TERMSHADE_PIXELS": "Sixel"}) == "sixel"
    assert graphics.requested("off", {"TERMSHADE_PIXELS": "kitty"}) == "off"
    with pytest.raises(UsageError, match="TERMSHADE_PIXELS=png: expected one of auto, kitty"):
        graphics.requested(None, {"TERMSHADE_PIXELS": "png"})


class FakeTerminal:
    """A pty whose far end answers the queries as ``answer`` says (or not at all)."""

    def __init__(self, answer: bytes | None, typed: bytes = b"", pixels=(800, 480)) -> None:
        self.master, self.slave = os.openpty()
        fcntl.ioctl(
            self.slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, pixels[0], pixels[1])
        )
        self.asked = bytearray()
        self.answer, self.typed = answer, typed
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        while b"\x1b[c" not in self.asked:
            try:
                self.asked += os.read(self.master, 4096)
            except OSError:
                return
        if self.answer is not None:
            os.write(self.master, self.typed + self.answer)

    def close(self) -> None:
        os.close(self.master)
        os.close(self.slave)


def test_probe_on_a_pty_reads_answers_and_restores_the_mode():
    term = FakeTerminal(KITTY_OK + b"\x1b[6;16;8t" + DA1_SIXEL, typed=b"x")
    try:
        before = termios.tcgetattr(term.slave)
        answers, typed = graphics.probe(term.slave, term.slave)
        assert answers.kitty and answers.sixel and answers.cell == (8, 16)
        assert typed == b"x"
        assert termios.tcgetattr(term.slave) == before
        assert bytes(term.asked) == graphics.QUERIES + graphics.DA1  # probe() alone
        assert graphics.cell_pixels(term.slave, answers) == (10, 20)  # TIOCGWINSZ first
    finally:
        term.close()


def test_probe_of_a_silent_terminal_ends_after_the_timeout():
    term = FakeTerminal(None, pixels=(0, 0))
    try:
        start = time.monotonic()
        answers, typed = graphics.probe(term.slave, term.slave, timeout=0.2)
        assert 0.15 < time.monotonic() - start < 1.0
        assert answers == Answers() and typed == b""
        assert graphics.cell_pixels(term.slave, answers) == graphics.CELL_DEFAULT
    finally:
        term.close()


def test_detect_off_and_not_a_terminal_never_ask(tmp_path):
    assert graphics.detect("off", {}) == graphics.Pixels()
    with open(tmp_path / "f", "w") as f:
        assert graphics.detect("auto", {}, f.fileno(), f.fileno()).protocol == ""
        assert graphics.detect("sixel", {}, f.fileno(), f.fileno()).protocol == "sixel"


def test_detect_on_a_pty():
    term = FakeTerminal(b"\x1b[?1;0;16S" + DA1_SIXEL)
    try:
        found = graphics.detect(None, {"TERM": "xterm"}, term.slave, term.slave)
        assert (found.protocol, found.registers, found.cell) == ("sixel", 16, (10, 20))
    finally:
        term.close()


@pytest.mark.parametrize("kitty_window", [False, True])
def test_detect_in_tmux_asks_for_passthrough_only_with_kitty_outside(monkeypatch, kitty_window):
    asked = []
    monkeypatch.setattr(graphics, "tmux_passthrough", lambda: asked.append(1) or True)
    env = {"TERM": "tmux-256color", "TMUX": "/tmp/t,1,0"}
    if kitty_window:
        env["KITTY_WINDOW_ID"] = "1"
    term = FakeTerminal(b"\x1b[?62;22c")
    try:
        found = graphics.detect(None, env, term.slave, term.slave)
    finally:
        term.close()
    assert (found.protocol, found.tmux, len(asked)) == (
        ("kitty", True, 1) if kitty_window else ("", False, 0)
    )


def test_sixel_images_fit_the_geometry_the_terminal_reports():
    sixel = graphics.Pixels(protocol="sixel", geometry=(480, 312))
    assert sixel.fit(600, 377) == (480, 312)
    assert sixel.fit(100, 50) == (100, 50)
    assert graphics.Pixels(protocol="kitty", geometry=(480, 312)).fit(600, 377) == (600, 377)
    assert graphics.Pixels(protocol="sixel").fit(600, 377) == (600, 377)


def test_shared_memory_objects_hold_the_data_and_kitty_says_if_it_read_one():
    name = graphics.write_shm(b"abc")
    try:
        assert name.startswith(f"/termshade-{os.getpid()}-")
        with open(graphics.SHM_DIR + name, "rb") as f:
            assert f.read() == b"abc"
    finally:
        os.unlink(graphics.SHM_DIR + name)
    assert parse(b"\x1b_Gi=32;OK\x1b\\" + DA1_SIXEL)[0].shm
    assert not parse(b"\x1b_Gi=32;EBADF:no\x1b\\" + DA1_SIXEL)[0].shm
    assert graphics.local({}) and not graphics.local({"SSH_CONNECTION": "1 2 3 4"})


def test_detect_asks_about_shared_memory_and_removes_the_object():
    before = set(os.listdir(graphics.SHM_DIR))
    term = FakeTerminal(KITTY_OK + b"\x1b_Gi=32;OK\x1b\\" + DA1_SIXEL)
    try:
        found = graphics.detect(None, {"TERM": "xterm-kitty"}, term.slave, term.slave)
        assert b"t=s" in bytes(term.asked)
        assert (found.protocol, found.shm, found.label()) == ("kitty", True, "kitty shm")
        assert found.writer() is graphics.write_shm
    finally:
        term.close()
    assert set(os.listdir(graphics.SHM_DIR)) == before  # the test object is gone
    remote = graphics.Pixels(protocol="kitty", tmux=True, shm=True)
    assert remote.writer() is None and remote.label() == "kitty via tmux"


def test_truecolor_from_the_terminal_when_colorterm_is_silent():
    rgb = b"\x1bP1+r524742=382F382F38\x1b\\"
    term = FakeTerminal(rgb + b"\x1b[?62;22c")
    try:  # no pixel protocol, but direct colour
        found = graphics.detect("off", {"TERM": "xterm-256color"}, term.slave, term.slave, True)
        assert (found.protocol, found.rgb) == ("", True)
        assert b"\x1bP+q524742\x1b\\" in bytes(term.asked)
    finally:
        term.close()
    silent = FakeTerminal(b"\x1b[?62;22c")
    try:
        found = graphics.detect("off", {}, silent.slave, silent.slave, colour=False)
        assert found == graphics.Pixels()
        time.sleep(0.1)
        assert bytes(silent.asked) == b""  # off, and no colour question: nothing asked
    finally:
        silent.close()


def fake_tmux(folder, monkeypatch, script: str) -> None:
    """A ``tmux`` on PATH that runs the shell ``script`` (its arguments are "$@")."""
    tmux = folder / "tmux"
    tmux.write_text("#!/bin/sh\n" + script + "\n")
    tmux.chmod(0o755)
    monkeypatch.setenv("PATH", f"{folder}{os.pathsep}{os.environ.get('PATH', '')}")


def test_tmux_tells_its_clients_features(monkeypatch, tmp_path):
    said = tmp_path / "args"
    fake_tmux(tmp_path, monkeypatch, f'echo "$@" > {said}; echo "$FEATURES"; echo noise >&2')
    monkeypatch.setenv("FEATURES", "256,RGB,title")
    assert graphics.tmux_rgb()
    assert said.read_text() == "display -p #{client_termfeatures}\n"
    monkeypatch.setenv("FEATURES", "256,title")
    assert not graphics.tmux_rgb()
    assert graphics.truecolor_named({"COLORTERM": "24bit"})
    assert not graphics.truecolor_named({"COLORTERM": "yes"})


def test_told_background_is_the_answer_outside_tmux():
    from termshade.graphics import Pixels, told_background

    told = Pixels(background=(255, 51, 0))
    assert told_background(told, {}) == (1.0, 0.2, 0.0)
    assert told_background(told, {"TMUX": "/tmp/tmux-0/default,1,0"}) is None  # tmux's own
    assert told_background(Pixels(), {}) is None  # no answer


def test_the_viewer_fits_its_edges_to_a_told_background():
    # a sextant cell half covered by a grey model over a told dark blue background:
    # the cell is drawn with that blue as its second colour, not left to the default
    import numpy as np

    import termshade
    from termshade.output.present import to_cells
    from termshade.pipeline import Frame
    from termshade.viewer.frames import Display
    from termshade.viewer.state import initial_state

    scene = termshade.make_scene("cube")
    state = initial_state(scene, "sextant", ("sextant",))
    blue = (0.0, 0.0, 0.4)
    for background, want_bg in ((blue, True), (None, False)):
        target = Display(background=background).target(state, 1, 1)
        assert target.background == background
        color = np.full((3, 2, 3), 0.5, np.float32)
        mask = np.zeros((3, 2), bool)
        mask[:, 0] = True  # the left column covered
        frame = Frame(color=color, mask=mask, depth=np.zeros((3, 2)), face=np.zeros((3, 2), int))
        cells = to_cells(frame, target)
        assert bool(cells.has_bg[0, 0]) == want_bg
        if want_bg:
            assert cells.bg[0, 0].tolist() == [0, 0, 102]
    assert Display(depth=0, background=blue).target(state, 1, 1).background is None


@pytest.mark.parametrize("passes", [False, True])
def test_kitty_asked_for_in_a_tmux_pane_that_drops_it_is_glyphs_and_said(monkeypatch, passes):
    monkeypatch.setattr(graphics, "tmux_passthrough", lambda: passes)
    env = {"TERM": "tmux-256color", "TMUX": "/tmp/t,1,0"}
    term = FakeTerminal(b"\x1b[?62;22c")
    try:
        found = graphics.detect("kitty", env, term.slave, term.slave)
    finally:
        term.close()
    if passes:
        assert (found.protocol, found.tmux, found.dropped) == ("kitty", True, "")
        assert graphics.dropped_note(found) == ""
    else:
        assert (found.protocol, found.dropped) == ("", "kitty")
        assert graphics.dropped_note(found).startswith(
            "termshade: warning: --pixels kitty: this tmux pane does not let its images through"
        )


def test_a_tmux_that_is_missing_fails_or_hangs_answers_nothing(monkeypatch, tmp_path):
    fake_tmux(tmp_path, monkeypatch, "echo partial; exec sleep 30")
    start = time.monotonic()
    assert graphics._tmux("display", timeout=0.3) == ""  # killed, nothing taken
    assert time.monotonic() - start < 5
    fake_tmux(tmp_path, monkeypatch, "echo on; exit 1")
    assert graphics._tmux("show") == "on\n"  # what it printed, whatever its status
    monkeypatch.setenv("PATH", str(tmp_path / "nothing-here"))
    assert graphics._tmux("show") == "" and not graphics.tmux_passthrough()
