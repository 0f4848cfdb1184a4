"""The terminal asked as soon as the command line is read (termshade.cli.asking)."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest

from termshade import graphics
from termshade.cli import asking
from termshade.cli.options import build_parser
from termshade.errors import UsageError
from termshade.graphics import Pixels


def parsed(*argv: str):
    return build_parser(argv[0]).parse_args(list(argv))


def test_the_viewer_and_render_to_the_terminal_ask_a_file_does_not():
    assert asking.QUESTIONS["view"](parsed("view")) is not None
    assert asking.QUESTIONS["render"](parsed("render", "teapot")) is not None
    assert asking.QUESTIONS["render"](parsed("render", "teapot", "-o", "-")) is not None
    assert asking.QUESTIONS["render"](parsed("render", "teapot", "-o", "x.png")) is None
    assert asking.QUESTIONS["render"](parsed("render", "teapot", "--format", "ans")) is None
    assert "explain" not in asking.QUESTIONS


def test_the_answer_comes_from_the_thread_started_before(monkeypatch):
    asked_on: list[int] = []

    def detect(*args, **kwargs):
        asked_on.append(threading.get_ident())
        return Pixels(protocol="sixel")

    monkeypatch.setattr(graphics, "detect", detect)
    args = parsed("view")
    with asking.started(args):
        assert asking.answer(args) == Pixels(protocol="sixel")
    assert asked_on and asked_on[0] != threading.get_ident()


def test_without_a_start_the_answer_is_asked_then(monkeypatch):
    asked_on: list[int] = []
    monkeypatch.setattr(
        graphics, "detect", lambda *a, **k: asked_on.append(threading.get_ident()) or Pixels()
    )
    assert asking.answer(parsed("view")) == Pixels()
    assert asked_on == [threading.get_ident()]
    with pytest.raises(ValueError, match="asks the terminal nothing"):
        asking.answer(parsed("render", "teapot", "-o", "x.png"))


def test_a_command_that_asks_nothing_starts_no_thread(monkeypatch):
    monkeypatch.setattr(graphics, "detect", lambda *a, **k: pytest.fail("asked"))
    before = threading.active_count()
    with asking.started(parsed("render", "teapot", "-o", "x.png")):
        assert threading.active_count() == before
    with asking.started(parsed("explain", "triangle")):
        assert threading.active_count() == before


def test_the_askings_error_is_raised_where_the_answer_is_taken(monkeypatch):
    def detect(*args, **kwargs):
        raise UsageError("TERMSHADE_PIXELS=foo: expected one of ...")

    monkeypatch.setattr(graphics, "detect", detect)
    args = parsed("view")
    with asking.started(args):
        time.sleep(0.05)  # the error has happened on the thread; nothing raised yet
        with pytest.raises(UsageError, match="TERMSHADE_PIXELS"):
            asking.answer(args)


def test_the_block_ends_after_the_asking_even_when_the_command_fails(monkeypatch):
    ended: list[bool] = []

    def detect(*args, **kwargs):
        time.sleep(0.2)  # a terminal slow to answer: its mode is restored when this returns
        ended.append(True)
        return Pixels()

    monkeypatch.setattr(graphics, "detect", detect)
    with pytest.raises(RuntimeError), asking.started(parsed("view")):
        raise RuntimeError("the command failed before it took the answer")
    assert ended == [True]


def test_asking_needs_no_numpy():
    """The question is asked before numpy is imported, so that it overlaps the import."""
    code = (
        "import sys\n"
        "from termshade.cli import asking\n"
        "from termshade.cli.options import build_parser\n"
        "asking.QUESTIONS['view'](build_parser('view').parse_args(['view']))\n"
        "import termshade.graphics\n"
        "print('numpy' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_missing_model_is_told_before_the_viewer_asks(monkeypatch, tmp_path):
    from termshade.errors import MeshError

    monkeypatch.setattr(graphics, "detect", lambda *a, **k: pytest.fail("asked"))
    with (
        pytest.raises(MeshError, match="no such file"),
        asking.started(parsed("view", str(tmp_path / "none.obj"))),
    ):
        pytest.fail("the command ran")
