"""The background compile: every numba kernel compiled once into the disk cache.

``python -m termshade.warmup`` runs the pipeline on tiny scenes in every mode,
shading model, glyph set and colour depth, and reads a one-triangle file of
each format, so that numba compiles (or loads) each kernel the program uses
and caches it. Front ends start it with :func:`start` on a cold cache and go
on with the plain numpy path meanwhile.

State lives beside the kernels in :func:`termshade.kernels.state_dir`:

- ``compile.lock``: held (``flock``) by the one process compiling, which
  writes its process id into it. A second
  start finds it held and leaves; a killed compiler releases it, and the next
  start completes the cache (numba loads what is cached already).
- ``progress``: ``DONE TOTAL`` steps, replaced atomically after each step.
- ``compiled`` (:data:`termshade.kernels.COMPLETE`): written last, when every
  step succeeded; until then front ends run the plain path.
"""

from __future__ import annotations

import fcntl
import os
import subprocess
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from termshade import kernels

LOCK = "compile.lock"
PROGRESS = "progress"


def render_steps() -> list[tuple[str, Callable[[], object]]]:
    from termshade.api import make_scene, render
    from termshade.output.ansi import encode_diff, encode_full, encode_lines
    from termshade.output.cells import cells_for
    from termshade.output.color import TRUECOLOR

    base = make_scene("cube")
    scenes = []
    for mode, shading in (("shade", "phong"), ("shade", "gouraud"), ("shade", "flat"),
                          ("fill", "phong"), ("wire", "phong"), ("cull", "phong")):
        scenes.append(replace(base, render=replace(base.render, mode=mode, shading=shading)))

    def frame_and_text(scene) -> None:
        frame = render(scene, 8, 8, pixel_aspect=2.0)
        for glyphs in ("half", "ascii", "braille"):
            cells = cells_for(glyphs, frame.color, frame.mask, True)
            for depth in (16, 256, TRUECOLOR):
                encode_diff(cells, cells, depth)
                encode_full(cells, depth)
                encode_lines(cells, depth)
            cells_for(glyphs, frame.color, frame.mask, False)

    steps: list[tuple[str, Callable[[], object]]] = []
    for scene in scenes:
        steps.append((f"{scene.render.mode} {scene.render.shading}",
                      lambda scene=scene: frame_and_text(scene)))
    return steps


def file_steps() -> list[tuple[str, Callable[[], object]]]:
    import tempfile

    from termshade.api import make_scene, render

    def read(suffix: str, text: str) -> None:
        from termshade.io import load_mesh

        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"warm{suffix}"
            path.write_text(text)
            load_mesh(str(path))

    obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 2 4 3\nf 1 2 4 3\n"
    ply = ("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
           "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    return [("obj", lambda: read(".obj", obj)), ("ply", lambda: read(".ply", ply)),
            ("crease", lambda: render(make_scene("prism", model={"crease_angle": 30.0}), 4, 4))]


def steps() -> list[tuple[str, Callable[[], object]]]:
    """The compile's steps: (name, job), each loading or compiling some kernels."""
    return file_steps() + render_steps()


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


def compile_all(state: Path) -> bool:
    """Run every step with numba, recording progress in ``state``; False if another
    process holds the lock (it is compiling)."""
    with _held(state / LOCK, mark=True) as mine:
        if not mine:
            return False
        kernels.use("numba")
        todo = steps()
        for done, (_, job) in enumerate(todo):
            _write_atomically(state / PROGRESS, f"{done} {len(todo)}\n")
            job()
        _write_atomically(state / PROGRESS, f"{len(todo)} {len(todo)}\n")
        _write_atomically(state / kernels.COMPLETE, "ok\n")
        return True


def compiling() -> bool:
    """True while some process holds the compile lock."""
    state = kernels.state_dir()
    if state is None or not (state / LOCK).exists():
        return False
    with _held(state / LOCK) as free:
        return not free


def progress() -> float | None:
    """Fraction of the compile done, while a compile runs; else None."""
    state = kernels.state_dir()
    if state is None or not compiling():
        return None
    try:
        done, total = (int(x) for x in (state / PROGRESS).read_text().split())
    except (OSError, ValueError):
        return 0.0
    return min(done / total, 1.0) if total > 0 else 0.0


def wanted(env: dict[str, str] | os._Environ[str] = os.environ) -> bool:
    """Should a front end start the background compile? Not when it is done, when
    nothing can be cached, when numba is pinned either way, or with
    ``TERMSHADE_COMPILE=0``."""
    if env.get("TERMSHADE_COMPILE", "1") == "0" or kernels.setting(env) != "auto":
        return False
    return kernels.state_dir() is not None and not kernels.ready()


def start() -> bool:
    """Start the background compile in a new process of its own unless one runs or it
    is not :func:`wanted`; True if one is running now. The process outlives the
    command that started it, so the next start is warm."""
    if not wanted():
        return False
    if compiling():
        return True
    env = {**os.environ, "TERMSHADE_KERNELS": "numba"}
    subprocess.Popen([sys.executable, "-m", "termshade.warmup"], env=env,
                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                     stderr=subprocess.DEVNULL, start_new_session=True, close_fds=True)
    return True


def main() -> int:
    """``python -m termshade.warmup``: compile everything now (0: done or running)."""
    state = kernels.state_dir()
    if state is None:
        print("termshade: warmup: no writable cache directory", file=sys.stderr)
        return 2
    os.nice(5)  # the user's own work comes first
    compile_all(state)
    return 0


if __name__ == "__main__":
    sys.exit(main())
