"""The terminal session on a pseudo-terminal: modes, sequences, signals, restore."""

from __future__ import annotations

import contextlib
import fcntl
import os
import signal
import struct
import termios
import threading
import time

import pytest

import termshade
from termshade.errors import UsageError
from termshade.terminal import ENTER_SEQUENCE, LEAVE_SEQUENCE, Terminal, cbreak_attrs, require_tty
from termshade.viewer import Display, Viewer, initial_state, run


class Pty:
    """A pseudo-terminal whose output is collected by a thread."""

    def __init__(self, cols: int = 40, rows: int = 12) -> None:
        self.master, self.slave = os.openpty()
        self.resize(cols, rows)
        self.output = bytearray()
        self._lock = threading.Lock()
        self._thread = threading.Thread(target=self._drain, daemon=True)
        self._thread.start()

    def resize(self, cols: int, rows: int) -> None:
        fcntl.ioctl(self.slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))

    def _drain(self) -> None:
        while True:
            try:
                data = os.read(self.master, 65536)
            except OSError:
                return
            if not data:
                return
            with self._lock:
                self.output += data

    def text(self) -> bytes:
        with self._lock:
            return bytes(self.output)

    def wait_for(self, needle: bytes, timeout: float = 5.0, count: int = 1) -> bool:
        """True once ``needle`` has arrived ``count`` times (the reader thread is
        asynchronous: a part of the output may still be on its way)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.text().count(needle) >= count:
                return True
            time.sleep(0.01)
        return False

    def close(self) -> None:
        """Close the slave, let the reader see the end, then close the master (so
        no reader thread outlives its descriptor, whose number may be reused)."""
        for fd in (self.slave,):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._thread.join(timeout=5)
        with contextlib.suppress(OSError):
            os.close(self.master)


@pytest.fixture
def pty():
    p = Pty()
    yield p
    p.close()


def test_require_tty_names_the_stream():
    r, w = os.pipe()
    try:
        with pytest.raises(UsageError, match=r"standard input is not a tty"):
            require_tty(r, w)
    finally:
        os.close(r)
        os.close(w)


@pytest.mark.terminal
def test_cbreak_attrs_keep_signals_and_do_not_touch_the_original(pty):
    attrs = termios.tcgetattr(pty.slave)
    before = [list(a) if isinstance(a, list) else a for a in attrs]
    new = cbreak_attrs(attrs)
    assert attrs == before
    assert not new[3] & termios.ECHO and not new[3] & termios.ICANON
    assert new[3] & termios.ISIG
    assert new[6][termios.VMIN] == 1


@pytest.mark.terminal
def test_enter_and_leave_restore_the_terminal(pty):
    saved = termios.tcgetattr(pty.slave)
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM, signal.SIGWINCH)}
    with Terminal(pty.slave, pty.slave) as term:
        mode = termios.tcgetattr(pty.slave)
        assert not mode[3] & termios.ECHO
        assert signal.getsignal(signal.SIGTERM) != handlers[signal.SIGTERM]
        assert term.size() == (40, 12)
    assert termios.tcgetattr(pty.slave) == saved
    assert {s: signal.getsignal(s) for s in handlers} == handlers
    assert pty.wait_for(LEAVE_SEQUENCE)
    out = pty.text()
    assert out.index(ENTER_SEQUENCE) < out.index(LEAVE_SEQUENCE)


@pytest.mark.terminal
def test_an_exception_restores_the_terminal(pty):
    saved = termios.tcgetattr(pty.slave)
    with pytest.raises(RuntimeError), Terminal(pty.slave, pty.slave):
        raise RuntimeError("boom")
    assert termios.tcgetattr(pty.slave) == saved
    assert pty.wait_for(LEAVE_SEQUENCE)


@pytest.mark.terminal
def test_input_is_read(pty):
    with Terminal(pty.slave, pty.slave) as term:
        os.write(pty.master, b"w\x1b[A")
        got = b""
        end = time.monotonic() + 2
        while len(got) < 4 and time.monotonic() < end:
            got += term.read(0.5)
        assert got == b"w\x1b[A"
        t0 = time.monotonic()
        assert term.read(0.05) == b""
        assert time.monotonic() - t0 >= 0.04


@pytest.mark.terminal
def test_signals_become_flags_and_wake_the_reader(pty):
    with Terminal(pty.slave, pty.slave) as term:
        threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGWINCH)).start()
        t0 = time.monotonic()
        term.read(5.0)
        assert time.monotonic() - t0 < 2.0
        assert term.signals() == [signal.SIGWINCH]
        assert term.signals() == []


@pytest.mark.terminal
def test_suspend_leaves_and_reenters(pty):
    with Terminal(pty.slave, pty.slave) as term:
        states = []

        def stop():
            states.append((termios.tcgetattr(pty.slave)[3] & termios.ECHO, term.active))

        term.suspend(stop)
        assert states == [(termios.ECHO, False)]  # normal mode while stopped
        assert term.active and not termios.tcgetattr(pty.slave)[3] & termios.ECHO
    out = pty.text() if pty.wait_for(LEAVE_SEQUENCE, count=2) else b""
    assert out.count(ENTER_SEQUENCE) == 2 and out.count(LEAVE_SEQUENCE) == 2


@pytest.mark.terminal
def test_hangup_of_the_terminal_ends_reading():
    master, slave = os.openpty()  # no reader: the little output fits the buffer
    try:
        with Terminal(slave, slave) as term:
            os.close(master)
            term.read(1.0)
            assert term.eof
    finally:
        os.close(slave)


@pytest.fixture(scope="module")
def small_viewer_parts():
    scene = termshade.make_scene("cube")
    return scene, initial_state(scene, "half", ("half", "ascii", "braille"))


@pytest.mark.terminal
def test_run_quits_on_q(pty, small_viewer_parts):
    scene, state = small_viewer_parts
    saved = termios.tcgetattr(pty.slave)
    os.write(pty.master, b"q")
    with Terminal(pty.slave, pty.slave) as term:
        status = run(Viewer(scene, state, Display()), term)
    assert status == 0
    assert termios.tcgetattr(pty.slave) == saved
    assert pty.wait_for(LEAVE_SEQUENCE)
    assert b"\x1b[?2026h" in pty.text()  # a frame was drawn


@pytest.mark.terminal
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_run_ends_on_signals_and_restores(pty, small_viewer_parts, sig):
    scene, state = small_viewer_parts
    saved = termios.tcgetattr(pty.slave)
    threading.Timer(0.3, os.kill, (os.getpid(), sig)).start()
    with Terminal(pty.slave, pty.slave) as term:
        status = run(Viewer(scene, state, Display()), term)
    assert status == 128 + sig
    assert termios.tcgetattr(pty.slave) == saved
    assert pty.wait_for(LEAVE_SEQUENCE)
