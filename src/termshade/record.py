"""Record the light's orbit: ``termshade record [MODEL] -o FILE [--frames N] [--seconds S]``.

Frame i of N is rendered at time ``i * span / N``, where the span is the
orbit period of the scene's first orbiting light (one full orbit, which
loops without a repeated frame) or ``--seconds``. Every light orbits while
recording (a light given with ``--light`` too).

Formats, by the file's suffix:

- ``.gif``: an animated GIF (pixels, ``--size``), looping, each frame shown
  for ``span / N`` seconds;
- ``.png``: a PNG sequence: ``NAME_000.png``, ``NAME_001.png``, ... beside
  ``NAME.png`` -- or, when the name holds a ``%`` format such as
  ``orbit%03d.png``, that name formatted with the frame number;
- ``.cast``: an asciinema v2 recording of the terminal frames (``--cols`` x
  ``--rows`` cells, glyphs and colour depth as for ``render``): a JSON
  header line (``version`` 2, ``width``, ``height``), then one
  ``[time, "o", data]`` line per frame, written with the encoders of
  :mod:`termshade.output.ansi` (the first frame in full, then only the cells
  that change). ``asciinema play FILE`` replays it;
- ``.txt``: plain text frames (the luminance ramp, one character a cell),
  separated by a line holding only a form feed (``\\f``).

Frames are rendered and written one at a time (into a temporary file renamed
into place at the end), so memory does not grow with the number of frames. A
progress bar is drawn on standard error while it works, only when standard
error is a terminal; it counts frames written, so it covers the whole job.
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path
from typing import BinaryIO, TextIO

import numpy as np

from termshade.errors import UsageError
from termshade.output.ansi import CLEAR_SCREEN, CURSOR_HIDE, CURSOR_SHOW, HOME, RESET, cursor_to
from termshade.output.cells import Cells
from termshade.output.files import GifStream, atomic_file, atomic_write
from termshade.output.glyphs import default_glyphs
from termshade.output.present import Target, file_kind, present, render_for, rgba8, to_cells
from termshade.output.screen import Screen
from termshade.pipeline import Frame
from termshade.scene import Scene

SUFFIXES = (".gif", ".png", ".cast", ".txt")
FORM_FEED_LINE = "\x0c\n"


def orbiting(scene: Scene) -> Scene:
    """``scene`` with every light orbiting."""
    return replace(scene, lights=tuple(replace(light, orbit=True) for light in scene.lights))


def frame_times(scene: Scene, frames: int, seconds: float | None = None) -> np.ndarray:
    """The times of the frames: ``i * span / frames`` for i in 0 .. frames-1."""
    if frames < 1:
        raise UsageError(f"--frames: {frames} must be at least 1")
    if seconds is None:
        periods = [
            light.orbit_period for light in scene.lights if light.orbit and light.orbit_period > 0
        ]
        if not periods:
            raise UsageError("no light orbits: give --seconds")
        span = float(periods[0])
    else:
        if not seconds > 0:
            raise UsageError(f"--seconds: {seconds} must be positive")
        span = float(seconds)
    return span * np.arange(frames) / frames


class Progress:
    """``recording [#####.....] 12/48`` on ``stream``, only when it is a terminal."""

    def __init__(self, total: int, stream: TextIO | None = None, label: str = "recording"):
        self.stream = sys.stderr if stream is None else stream
        self.total = total
        self.label = label
        try:
            self.enabled = bool(self.stream.isatty())
        except (AttributeError, ValueError):
            self.enabled = False

    def update(self, done: int) -> None:
        if not self.enabled:
            return
        width = 30
        fill = int(round(width * done / max(self.total, 1)))
        self.stream.write(
            f"\r{self.label} [{'#' * fill}{'.' * (width - fill)}] {done}/{self.total}"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.stream.write("\r\x1b[2K")
            self.stream.flush()


def frames_at(
    scene: Scene, times, target: Target, progress: Progress | None = None
) -> Iterator[Frame]:
    """The frames rendered for ``target``, one per time, as they are made."""
    for i, t in enumerate(times):
        yield render_for(scene, target, float(t))
        if progress is not None:
            progress.update(i + 1)


def png_sequence_names(path: str | os.PathLike[str], n: int) -> list[Path]:
    """File names of an n-frame PNG sequence for ``path`` (see the module docstring)."""
    text = str(path)
    if re.search(r"%0?\d*d", text):
        return [Path(text % i) for i in range(n)]
    p = Path(text)
    digits = max(3, len(str(n - 1)))
    return [p.with_name(f"{p.stem}_{i:0{digits}d}{p.suffix}") for i in range(n)]


def _rgb8(frame: Frame) -> np.ndarray:
    return np.ascontiguousarray(rgba8(frame.color, frame.mask)[..., :3])


def cast_lines(
    cells: Iterable[Cells], times, depth: int, cols: int, rows: int, *, title: str = ""
) -> Iterator[str]:
    """The lines of an asciinema v2 recording of the cell frames shown at ``times``:
    the header, one ``[time, "o", data]`` event per frame (a full frame first, then
    the cells that change), and one that shows the cursor again."""
    env = {"TERM": "xterm-256color", "SHELL": "/bin/sh"}
    if depth > 256:  # direct colour, which TERM does not tell (as in a terminal)
        env["COLORTERM"] = "truecolor"
    header = {"version": 2, "width": int(cols), "height": int(rows), "env": env}
    if title:
        header["title"] = title
    yield json.dumps(header)
    screen = Screen(depth)
    for frame_cells, t in zip(cells, times, strict=True):
        first = screen.shown is None
        data = screen.frame(frame_cells)
        if first:
            data = CLEAR_SCREEN + HOME + CURSOR_HIDE + data
        if data:
            yield json.dumps([round(float(t), 6), "o", data.decode("utf-8")])
    if len(times):
        step = float(times[1] - times[0]) if len(times) > 1 else 0.1
        end = RESET + CURSOR_SHOW + cursor_to(rows - 1, 0)
        yield json.dumps([round(float(times[-1]) + step, 6), "o", end.decode()])


@contextmanager
def _output(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """Where a recording is written: standard output for ``-``, else
    :func:`~termshade.output.files.atomic_file` (a non-regular file directly)."""
    if str(path) == "-":
        sys.stdout.flush()
        yield sys.stdout.buffer
        sys.stdout.buffer.flush()
        return
    with atomic_file(path) as fh:
        yield fh


def recording_target(
    path: str | os.PathLike[str],
    *,
    size: tuple[int, int] = (320, 240),
    cols: int = 80,
    rows: int = 24,
    glyphs: str | None = None,
    depth: int = 16777216,
    ramp: str = "short",
    cell_aspect: float = 2.0,
    shows=(),
    kind: str | None = None,
) -> Target:
    """The target a recording to ``path`` draws its frames for (by ``kind``, else the
    file's suffix)."""
    kind = kind or file_kind(path, SUFFIXES)
    if kind in ("gif", "png"):
        return Target(kind="png", width=size[0], height=size[1], shows=tuple(shows))
    return Target(
        kind=kind,
        glyphs=glyphs or default_glyphs(depth, terminal=False),
        depth=depth,
        cols=cols,
        rows=rows,
        ramp=ramp,
        cell_aspect=cell_aspect,
        shows=tuple(shows),
        samples=1,
    )  # animated: one sample, as the viewer


def record(
    scene: Scene,
    path: str | os.PathLike[str],
    *,
    frames: int = 48,
    seconds: float | None = None,
    size: tuple[int, int] = (320, 240),
    cols: int = 80,
    rows: int = 24,
    glyphs: str | None = None,
    depth: int = 16777216,
    ramp: str = "short",
    cell_aspect: float = 2.0,
    shows=(),
    stream: TextIO | None = None,
    kind: str | None = None,
) -> list[Path]:
    """Render the orbit and write it to ``path``; returns the files written.

    The keywords describe the frames as for :func:`recording_target`; ``kind``
    (``gif``, ``cast``, ``txt``) is the format when the path does not say it (``-``:
    standard output, ``/dev/null``, a named pipe); a PNG sequence needs file names.
    """
    if kind == "png":
        raise UsageError("a PNG sequence needs a file name (NAME.png: NAME_000.png, ...)", path)
    target = recording_target(
        path,
        size=size,
        cols=cols,
        rows=rows,
        glyphs=glyphs,
        depth=depth,
        ramp=ramp,
        cell_aspect=cell_aspect,
        shows=shows,
        kind=kind,
    )
    suffix = f".{kind}" if kind else Path(path).suffix.lower()
    scene = orbiting(scene)
    times = frame_times(scene, frames, seconds)
    span = (
        float(seconds)
        if seconds is not None
        else float(times[-1] + (times[1] - times[0]) if len(times) > 1 else 1.0)
    )
    progress = Progress(len(times), stream)
    rendered = frames_at(scene, times, target, progress)  # one at a time, as written
    mode = scene.settings.mode
    try:
        if suffix == ".png":
            names = png_sequence_names(path, len(times))
            for name, f in zip(names, rendered, strict=True):
                atomic_write(name, present(f, target))
            return names
        with _output(path) as fh:
            if suffix == ".gif":
                gif = GifStream(fh, span / len(times))
                for f in rendered:
                    gif.add(_rgb8(f))
                gif.close()
            elif suffix == ".txt":
                for i, f in enumerate(rendered):
                    fh.write((FORM_FEED_LINE if i else "").encode() + present(f, target, mode))
            else:
                cells = (to_cells(f, target, mode) for f in rendered)
                title = f"termshade: {scene.mesh.name if scene.mesh is not None else ''}"
                for line in cast_lines(
                    cells, times, target.depth, target.cols, target.rows, title=title
                ):
                    fh.write(line.encode("utf-8") + b"\n")
        return [Path(path)]
    finally:
        progress.close()
