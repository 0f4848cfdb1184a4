"""The background compile: every numba kernel compiled once into the disk cache.

``python -m termshade.warmup`` runs the pipeline on tiny scenes in every mode,
shading model, glyph set and colour depth, and reads a one-triangle file of
each format, so that numba compiles (or loads) each kernel the program uses
and caches it. Front ends start it with :func:`start` on a cold cache and go
on with the plain numpy path meanwhile.

State lives beside the kernels in :func:`termshade.kernels.state_dir`:

The compile runs as :data:`PARTS` processes, each its own share of the steps.
For part K:

- ``compile.lock.K``: held (``flock``) by the one process compiling part K,
  which writes its process id into it. A second start finds it held and
  leaves it be; a killed compiler releases it, and the next start compiles
  the part again (numba loads what is cached already).
- ``progress.K``: the weight of part K's steps done, replaced atomically.
- ``done.K``: part K finished.
- ``compiled`` (:data:`termshade.kernels.COMPLETE`): written by the part that
  finds every part done; until then front ends run the plain path.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from functools import partial
from typing import TYPE_CHECKING

from termshade import kernels

if TYPE_CHECKING:
    from pathlib import Path

    from termshade.scene import Mode, ShadingModel

LOCK = "compile.lock"
PROGRESS = "progress"
DONE = "done"
FAILED = "failed"


def render_steps() -> list[tuple[str, Callable[[], object]]]:
    from termshade.api import make_scene, render
    from termshade.output.ansi import encode_diff, encode_full, encode_lines
    from termshade.output.color import TRUECOLOR
    from termshade.output.glyphs import cells_for
    from termshade.output.palette import XTERM16, XTERM256

    base = make_scene("cube")
    scenes = []
    kinds: list[tuple[Mode, ShadingModel]] = [
        ("shade", "phong"),
        ("shade", "gouraud"),
        ("shade", "flat"),
        ("fill", "phong"),
        ("wire", "phong"),
        ("cull", "phong"),
    ]
    for mode, shading in kinds:
        scenes.append(replace(base, settings=replace(base.settings, mode=mode, shading=shading)))

    def frame_and_text(scene) -> None:
        frame = render(scene, 8, 8, pixel_aspect=2.0)
        for glyphs in ("half", "ascii", "braille", "quadrant"):  # quadrant: the fit kernel
            cells = cells_for(glyphs, frame.color, frame.mask, True)
            for depth in (16, 256, TRUECOLOR):
                encode_diff(cells, cells, depth)
                encode_full(cells, depth)
                encode_lines(cells, depth)
            cells_for(glyphs, frame.color, frame.mask, False)
            for palette in (XTERM256, XTERM16):  # dithered: the palette kernels
                cells_for(glyphs, frame.color, frame.mask, True, palette=palette)

    def pixel_frames() -> None:  # the sixel bands and whatever the protocols call
        import numpy as np

        from termshade.output import sixel
        from termshade.output.pixels import PROTOCOLS
        from termshade.output.present import Target, present

        for kind in PROTOCOLS:
            target = Target(kind=kind, width=8, height=8, cols=1, rows=1)
            present(render(base, 8, 8), target)
        grey = np.arange(3 * 100, dtype=np.uint8).reshape(100, 3)  # a dense palette
        sixel.nearest(np.zeros((2, 2, 3), np.uint8), grey)

    def quantize_all() -> None:
        import numpy as np

        from termshade.output.palette import XTERM16, XTERM256, quantize

        image = np.zeros((2, 2, 3), np.uint8)
        for palette in (XTERM256, XTERM16):
            for dither in (True, False):
                quantize(image, palette, dither=dither)

    def explain_numbers() -> None:  # the viewer's p and termshade explain: light_terms
        from termshade.explain import explain_face

        explain_face(base, 0)

    steps: list[tuple[str, Callable[[], object]]] = [
        ("palette", quantize_all),
        ("explain", explain_numbers),
    ]
    for scene in scenes:
        steps.append(
            (f"{scene.settings.mode} {scene.settings.shading}", partial(frame_and_text, scene))
        )
    steps.append(("pixels", pixel_frames))
    return steps


def file_steps() -> list[tuple[str, Callable[[], object]]]:
    import tempfile
    from pathlib import Path

    from termshade.api import make_scene, render

    def read(suffix: str, text: str) -> None:
        from termshade.io import load_mesh

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"warm{suffix}"
            path.write_text(text)
            load_mesh(str(path))

    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\nf 1 2 4 3\n"
    ply = (
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
    )
    stl = "solid w\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
    stl += "endloop\nendfacet\nendsolid w\n"
    return [
        ("obj", lambda: read(".obj", obj)),
        ("ply", lambda: read(".ply", ply)),
        ("stl", lambda: read(".stl", stl)),
        ("crease", lambda: render(make_scene("prism", model={"crease_angle": 30.0}), 4, 4)),
    ]


Step = tuple[str, float, Callable[[], object]]


def steps() -> list[Step]:
    """The compile's steps: (name, weight, job), each loading or compiling some kernels.

    The weights are the steps' shares of a compile's time, measured on one
    machine (about 85 s of CPU in all on a 2 GHz core), so the progress shown
    moves evenly.
    """
    weights = {"obj": 27.0, "ply": 14.0, "crease": 34.0, "shade phong": 8.0, "wire phong": 2.0}
    weights["explain"] = 2.0  # its lighting kernel compiled in 1.8 s at the viewer's first p
    return [(name, weights.get(name, 0.5), job) for name, job in file_steps() + render_steps()]


#: Processes the compile runs in (numba compiles under one lock per process, so
#: only processes use more than one core); each takes every PARTS-th step by weight.
PARTS = 2


def part_of(k: int, parts: int = PARTS) -> list[Step]:
    """The steps of part ``k``: dealt out heaviest first to the lightest part."""
    loads = [0.0] * parts
    mine: list[Step] = []
    for step in sorted(steps(), key=lambda s: -s[1]):
        j = loads.index(min(loads))
        loads[j] += step[1]
        if j == k:
            mine.append(step)
    return mine


@contextmanager
def _held(path: Path, mark: bool = False) -> Iterator[bool]:
    """Hold the exclusive lock file ``path`` if nobody else does (yields False if taken);
    with ``mark``, write this process's id into it while holding it."""
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            yield False
            return
        if mark:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
        yield True
    finally:
        os.close(fd)


def _write_atomically(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def _name(stem: str, k: int) -> str:
    return f"{stem}.{k}"


def compile_part(state: Path, k: int, parts: int = PARTS) -> bool:
    """Run part ``k``'s steps with numba, recording progress in ``state``; False if
    another process holds that part's lock (it is compiling). A step that fails
    writes ``failed.K`` with its error, and no later start tries again for this
    version. The process that finds every part done writes the marker."""
    for _ in range(5):  # another process may be probing the lock just now
        with _held(state / _name(LOCK, k), mark=True) as mine:
            if mine:
                if not (state / _name(DONE, k)).exists():
                    _run_part(state, k, parts)
                break
        time.sleep(0.1)
    else:
        return False
    _mark_if_complete(state, parts)
    return True


def _run_part(state: Path, k: int, parts: int) -> None:
    kernels.use("numba")
    done = 0.0
    try:
        for _, weight, job in part_of(k, parts):
            _write_atomically(state / _name(PROGRESS, k), f"{done}\n")
            job()
            done += weight
    except Exception:
        import traceback

        _write_atomically(state / _name(FAILED, k), traceback.format_exc())
        raise
    _write_atomically(state / _name(PROGRESS, k), f"{done}\n")
    _write_atomically(state / _name(DONE, k), "ok\n")


def _mark_if_complete(state: Path, parts: int = PARTS) -> None:
    if all((state / _name(DONE, j)).exists() for j in range(parts)):
        _write_atomically(state / kernels.COMPLETE, "ok\n")


def compile_all(state: Path) -> bool:
    """Every part in this process, one after the other (False if one is being compiled)."""
    done = [compile_part(state, k) for k in range(PARTS)]  # each part, also after a False
    return all(done)


def _holders(state: Path) -> list[int]:
    """The parts whose lock some process holds now."""
    held = []
    for k in range(PARTS):
        path = state / _name(LOCK, k)
        if path.exists():
            with _held(path) as free:
                if not free:
                    held.append(k)
    return held


def compiling() -> bool:
    """True while some process compiles a part."""
    state = kernels.state_dir()
    return state is not None and bool(_holders(state))


def progress() -> float | None:
    """Fraction of the compile done (by weight), while a compile runs; else None."""
    state = kernels.state_dir()
    if state is None or not _holders(state):
        return None
    total = sum(w for _, w, _ in steps())
    done = 0.0
    for k in range(PARTS):
        if (state / _name(DONE, k)).exists():
            done += sum(w for _, w, _ in part_of(k))
            continue
        with contextlib.suppress(OSError, ValueError):
            done += float((state / _name(PROGRESS, k)).read_text())
    return min(done / total, 1.0)


def wanted(env: dict[str, str] | os._Environ[str] = os.environ) -> bool:
    """Should a front end start the background compile? Not when it is done, when
    nothing can be cached, when numba is pinned either way, or with
    ``TERMSHADE_COMPILE=0``."""
    if env.get("TERMSHADE_COMPILE", "1") == "0" or kernels.setting(env) != "auto":
        return False
    if env.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):  # nothing would be compiled
        return False
    if kernels.ready():  # the warm start's answer, before the state folder's Path
        return False
    state = kernels.state_dir()
    if state is None:
        return False
    if any((state / _name(FAILED, k)).exists() for k in range(PARTS)):
        return False  # it failed for this version: the plain path it is
    _mark_if_complete(state)  # every part done, but the last was stopped before the marker
    return not kernels.ready()


def start() -> bool:
    """Start the background compile, one new process per part not done and not being
    compiled, unless it is not :func:`wanted`; True if a compile runs now. The
    processes outlive the command that started them, so the next start is warm."""
    if not wanted():
        return False
    import subprocess  # only on a cold cache: a warm start does not import it

    state = kernels.state_dir()
    assert state is not None
    busy = _holders(state)
    env = {**os.environ, "TERMSHADE_KERNELS": "numba"}
    for k in range(PARTS):
        if k in busy or (state / _name(DONE, k)).exists():
            continue
        subprocess.Popen(
            [sys.executable, "-m", "termshade.warmup", str(k)],
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
            close_fds=True,
        )
    return True


def main(argv: list[str]) -> int:
    """``python -m termshade.warmup [PART]``: compile one part, or all of them, now."""
    state = kernels.state_dir()
    if state is None:
        print("termshade: warmup: no writable cache directory", file=sys.stderr)
        return 2
    if argv and not (argv[0].isdigit() and int(argv[0]) < PARTS):
        print(f"termshade: warmup: PART must be 0 to {PARTS - 1}", file=sys.stderr)
        return 2
    if os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"):
        print("termshade: warmup: NUMBA_DISABLE_JIT is set: nothing to compile", file=sys.stderr)
        return 2
    os.nice(5)  # the user's own work comes first
    if argv:
        compile_part(state, int(argv[0]))
    else:
        compile_all(state)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
