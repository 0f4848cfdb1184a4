"""record: frame counts, a moving light, asciinema v2 that replays to the same screens."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pyte
import pytest
from PIL import Image

import termshade
from termshade import cli, record
from termshade.output.glyphs import cells_for, pixel_grid
from termshade.overlays import light_points


@pytest.fixture(scope="module")
def scene():
    return termshade.make_scene("prism", model={"sides": 8})


def test_frame_times_cover_one_orbit_or_the_seconds(scene):
    t = record.frame_times(scene, 8)
    assert len(t) == 8 and t[0] == 0 and np.allclose(np.diff(t), 1.0)  # period 8 s
    assert np.allclose(record.frame_times(scene, 4, seconds=2.0), [0, 0.5, 1.0, 1.5])
    pts = [light_points(scene, x)[0][1] for x in t]
    assert all(np.linalg.norm(pts[i] - pts[j]) > 0.5 for i in range(8) for j in range(i))


def _gif_frames(path):
    frames, durations = [], []
    with Image.open(path) as img:
        for i in range(img.n_frames):
            img.seek(i)
            frames.append(np.asarray(img.convert("RGB")).astype(int))
            durations.append(img.info["duration"])
    return frames, durations


def test_gif_has_the_frames_and_the_light_moves(tmp_path, scene):
    out = tmp_path / "o.gif"
    assert (
        cli.main(
            [
                "record",
                "prism",
                "--sides",
                "8",
                "-o",
                str(out),
                "--frames",
                "6",
                "--seconds",
                "2",
                "--size",
                "48x36",
            ]
        )
        == 0
    )
    frames, durations = _gif_frames(out)
    assert len(frames) == 6
    assert all((frames[i] != frames[i - 1]).any() for i in range(1, 6))
    assert all(abs(d - 333) <= 10 for d in durations)  # GIF stores centiseconds


def test_gif_full_orbit_keeps_its_timing(tmp_path, scene):
    """Frames that come out identical (the light behind the model) are stored once by
    the GIF writer with their durations added: the orbit still takes 8 s."""
    out = tmp_path / "o.gif"
    record.record(scene, out, frames=8, size=(40, 30))
    frames, durations = _gif_frames(out)
    assert 1 < len(frames) <= 8 and sum(durations) == 8000


def test_png_sequence_and_txt(tmp_path, scene):
    names = record.record(scene, tmp_path / "seq.png", frames=5, size=(32, 24))
    assert [n.name for n in names] == [f"seq_{i:03d}.png" for i in range(5)]
    arrays = [np.asarray(Image.open(n)) for n in names]
    assert all(a.shape == (24, 32, 4) for a in arrays)
    assert len({a.tobytes() for a in arrays}) == 5  # the light is elsewhere in each
    record.record(scene, tmp_path / "o.txt", frames=3, cols=30, rows=10)
    frames = (tmp_path / "o.txt").read_text().split(record.FORM_FEED_LINE)
    assert len(frames) == 3 and all(len(f.splitlines()) == 10 for f in frames)
    assert len(set(frames)) == 3


def _replay(path):
    lines = path.read_text().splitlines()
    header = json.loads(lines[0])
    screen = pyte.Screen(header["width"], header["height"])
    stream = pyte.Stream(screen)
    screens = []
    last = -1.0
    for line in lines[1:]:
        t, kind, data = json.loads(line)
        assert isinstance(t, float) and t >= last and kind == "o" and isinstance(data, str)
        last = t
        stream.feed(data)
        screens.append(
            (
                list(screen.display),
                {(y, x): (c.fg, c.bg) for y, row in screen.buffer.items() for x, c in row.items()},
            )
        )
    return header, screens


@pytest.mark.parametrize("glyphs", ["half", "ascii"])
def test_cast_is_asciinema_v2_and_replays_to_the_frames(tmp_path, scene, glyphs):
    cols, rows, n = 36, 12, 4
    out = tmp_path / "o.cast"
    record.record(scene, out, frames=n, cols=cols, rows=rows, glyphs=glyphs)
    header, screens = _replay(out)
    assert header["version"] == 2 and header["width"] == cols and header["height"] == rows
    assert header["env"]["COLORTERM"] == "truecolor"  # the frames' escapes are direct colour
    assert len(screens) == n + 1  # n frames, then the cursor shown again
    w, h, aspect = pixel_grid(glyphs, cols, rows, 2.0)
    times = record.frame_times(record.orbiting(scene), n)
    for (text, colours), t in zip(screens[:n], times, strict=True):
        frame = termshade.render(record.orbiting(scene), w, h, time=float(t), pixel_aspect=aspect)
        cells = cells_for(glyphs, frame.color, frame.mask, True, ".,:-=+*#%@")
        assert text == cells.text()
        ys, xs = np.nonzero(cells.has_fg)
        for y, x in list(zip(ys, xs, strict=True))[::7]:
            assert colours[(y, x)][0] == "".join(f"{int(c):02x}" for c in cells.fg[y, x])
    assert screens[0] != screens[1]  # the light moved


def test_progress_bar_only_on_a_terminal(tmp_path, scene):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    plain, tty = io.StringIO(), Tty()
    record.record(scene, tmp_path / "a.txt", frames=3, cols=20, rows=6, stream=plain)
    record.record(scene, tmp_path / "b.txt", frames=3, cols=20, rows=6, stream=tty)
    assert plain.getvalue() == ""
    assert "3/3" in tty.getvalue() and "#" in tty.getvalue()
    assert (tmp_path / "a.txt").read_bytes() == (tmp_path / "b.txt").read_bytes()


def test_unknown_format_is_a_usage_error(tmp_path, capsys):
    assert cli.main(["record", "cube", "-o", str(tmp_path / "x.mp4")]) == 2
    assert "unknown output format" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["o.gif", "o.cast", "o.txt", "o.png"])
def test_memory_does_not_grow_with_the_frames(tmp_path, scene, name):
    # frames are streamed to the file: the peak of 110 frames is that of 10
    import tracemalloc

    def peak(frames: int) -> int:
        tracemalloc.start()
        try:
            record.record(scene, tmp_path / name, frames=frames, size=(160, 120), cols=80, rows=24)
            return tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()

    peak(2)  # caches (the render mesh, palettes) filled outside the measurement
    small, large = peak(10), peak(110)
    assert large < small + 1_000_000, (small, large)


def test_a_failed_recording_leaves_no_file(tmp_path, scene, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("disk on fire")
        yield

    monkeypatch.setattr(record, "frames_at", broken)
    with pytest.raises(RuntimeError):
        record.record(scene, tmp_path / "o.gif", frames=3)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
@pytest.mark.parametrize("name", ["r.gif", "r.cast"])
def test_a_recording_ended_by_a_signal_leaves_no_file(tmp_path, sig, name):
    size = ["--size", "48x32"] if name.endswith(".gif") else ["--cols", "30", "--rows", "8"]
    p = subprocess.Popen(
        [sys.executable, "-m", "termshade", "record", "cube", "--frames", "100000", *size]
        + ["-o", name],
        cwd=tmp_path,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        env={**os.environ, "TERMSHADE_COMPILE": "0"},
    )
    try:
        deadline = time.monotonic() + 60
        while not list(tmp_path.glob(".*.tmp")) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert list(tmp_path.glob(".*.tmp")), "the recording never started"
        p.send_signal(sig)
        assert p.wait(timeout=60) == 128 + sig
    finally:
        p.kill()
        p.wait()
    assert list(tmp_path.iterdir()) == []


def test_a_cast_in_256_colours_does_not_claim_direct_colour():
    lines = list(record.cast_lines([], [], 256, 10, 4))
    assert json.loads(lines[0])["env"] == {"TERM": "xterm-256color", "SHELL": "/bin/sh"}
