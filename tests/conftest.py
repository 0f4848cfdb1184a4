"""Shared test helpers: tiny scenes where every pixel is known."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np
import pytest

# The suite tests the compiled kernels (in this process and in the commands it
# starts); the plain numpy twins are tested against them explicitly
# (tests/test_plain_*.py, tests/test_kernels.py), and the cold start with its
# background compile in tests/test_warmup.py, which set these themselves.
os.environ.setdefault("TERMSHADE_KERNELS", "numba")  # TERMSHADE_KERNELS=plain pytest: the twins
os.environ.setdefault("TERMSHADE_COMPILE", "0")
# Every read parses (the readers are what the suite tests); tests/test_io_meshcache.py
# turns the kept copies of parsed meshes on for itself. Likewise a palette's pairs.
os.environ.setdefault("TERMSHADE_MESH_CACHE", "0")
os.environ.setdefault("TERMSHADE_TABLE_CACHE", "0")  # on in tests/test_io_tables.py

from termshade.mesh import Material, triangle_mesh
from termshade.scene import Camera, Light, ModelSpec, RenderSettings, Scene

# With PYTHONDONTWRITEBYTECODE set (it is on this project's machines and CI), each of
# the few hundred Python processes a run starts (the commands tested, the warm-up, the
# workers of -n 2) compiled termshade's modules from source again, 0.1 s of CPU each.
# They write their bytecode into a directory of this run (PYTHONPYCACHEPREFIX) instead:
# not into the sources, and removed at the end. The code run is the same.
_PYCACHE: list[str] = []
if os.environ.get("PYTHONDONTWRITEBYTECODE") and not os.environ.get("PYTHONPYCACHEPREFIX"):
    _PYCACHE.append(tempfile.mkdtemp(prefix="termshade-test-pycache-"))
    del os.environ["PYTHONDONTWRITEBYTECODE"]
    os.environ["PYTHONPYCACHEPREFIX"] = _PYCACHE[0]

# -- the numba cache, warmed once per run ---------------------------------------------
#
# On a cold cache (a fresh clone, CI, any edit under src/) the first test that calls a
# kernel would compile it in the pytest process, one kernel after another on one core,
# and every test's subprocess would find whatever was not compiled yet missing too. The
# run instead does the program's own background compile (termshade.warmup: each part K
# in a process of its own, in parallel, one per core) when the session starts, and waits
# for it before the first test: collection overlaps it, and the tests (and the commands
# they start) load the kernels from the cache. On a warm cache each part finds itself
# done and exits at once. The tests of the cold start itself use caches of their own
# (tests/test_warmup.py). TERMSHADE_TEST_WARMUP=0 leaves it out (a kernel is then
# compiled by the first test that calls it, as before).

WARMUP_TIMEOUT = 900.0  # seconds; a compile is ~85 s of CPU on a 2 GHz core

#: ``python -m termshade.warmup K`` without its ``os.nice(5)``: here the compile is not
#: in the background of the user's work, it is what the run waits for.
WARM_PART = (
    "import sys\n"
    "from termshade import kernels, warmup\n"
    "state = kernels.state_dir()\n"
    "if state is None:\n"
    "    sys.exit('no writable cache directory: nothing to warm')\n"
    "warmup.compile_part(state, int(sys.argv[1]))  # False: another process compiles it\n"
)

#: Then every file of tests/data read once on numba (most are refused): the readers'
#: error paths (the binary PLY kernel, the error codes) are kernels the warm-up does not
#: compile. Without this the first test to reach one compiles it, on -n 2 possibly
#: inside a test_fuzz example, whose deadline (10 s) is meant for hangs, not compiles.
WARM_DATA = (
    "import sys\n"
    "from pathlib import Path\n"
    "from termshade import kernels\n"
    "from termshade.errors import MeshError\n"
    "from termshade.io import load_mesh\n"
    "kernels.use('numba')\n"
    "for path in sorted(p for p in Path(sys.argv[1]).rglob('*') if p.is_file()):\n"
    "    if path.parent.name != 'crash' and path.suffix != '.mtl':\n"
    "        try:\n"
    "            load_mesh(str(path))\n"
    "        except MeshError:\n"
    "            pass\n"
)
DATA = os.path.join(os.path.dirname(__file__), "data")
READERS = "data"  # the name _WARMING gives the WARM_DATA process

_WARMING: list[tuple[int | str, subprocess.Popen[bytes]]] = []
_WARM_STARTED: list[float] = []


def _warmup_wanted(config: pytest.Config) -> bool:
    if hasattr(config, "workerinput"):  # a pytest-xdist worker: its controller warms
        return False
    if config.option.collectonly or os.environ.get("TERMSHADE_TEST_WARMUP", "1") == "0":
        return False
    if os.environ.get("TERMSHADE_KERNELS") != "numba":  # the plain twins need no compile
        return False
    return os.environ.get("NUMBA_DISABLE_JIT", "0") in ("", "0")


@pytest.hookimpl(tryfirst=True)
def pytest_sessionstart(session: pytest.Session) -> None:
    if not _warmup_wanted(session.config):
        return
    from termshade import warmup

    _WARM_STARTED.append(time.monotonic())
    for k in range(warmup.PARTS):
        _WARMING.append((k, _popen(WARM_PART, str(k))))


def _popen(code: str, arg: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-c", code, arg],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def _start_readers_when_compiled() -> None:
    """Start WARM_DATA once the parts that compile the OBJ and PLY readers are done (it
    then loads those and compiles only the rest), while the other parts still run."""
    from termshade import warmup

    readers = {
        k
        for k in range(warmup.PARTS)
        if any(name in ("obj", "ply") for name, _, _ in warmup.part_of(k))
    }
    while any(k in readers and proc.poll() is None for k, proc in _WARMING):
        time.sleep(0.05)
    _WARMING.append((READERS, _popen(WARM_DATA, DATA)))


def _finish_warmup(config: pytest.Config) -> None:
    """Wait for the warm-up processes; say so when they compiled or failed."""
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    waiting = time.monotonic()
    _start_readers_when_compiled()
    for k, proc in _WARMING:
        try:
            _, err = proc.communicate(timeout=WARMUP_TIMEOUT)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
        if proc.returncode != 0 and reporter is not None:
            # not an error of the run: the tests that need a kernel compile it themselves
            # and fail there, with their own message, if it cannot be compiled
            tail = err.decode(errors="replace").strip().splitlines()[-1:] or [""]
            reporter.write_line(
                f"conftest: the numba warm-up's part {k} exited {proc.returncode}: "
                f"{tail[0]} (the tests compile the kernels themselves)"
            )
    now = time.monotonic()
    if now - waiting > 1.0 and reporter is not None:  # it compiled: say what it cost
        reporter.write_line(
            f"conftest: numba warm-up done {now - _WARM_STARTED[0]:.0f} s after the start "
            f"(the tests waited {now - waiting:.0f} s for it after collecting)"
        )
    _WARMING.clear()


@pytest.hookimpl(tryfirst=True)
def pytest_runtestloop(session: pytest.Session) -> None:
    # runs after this process's collection and, under pytest-xdist, in the controller
    # while its workers collect; the tests start only once this returns
    if _WARMING:
        _finish_warmup(session.config)


# -- pytest-xdist workers ----------------------------------------------------------------
#
# A worker (-n 2) starts with COLUMNS=80 and LINES=24 in its os.environ: GNU readline,
# which pytest imports early, puts them into the controller's C-level environment (not
# its os.environ), and the worker processes inherit that. Every command a test starts
# from os.environ would then have them, and `termshade render` on a pseudo-terminal would
# take 80 x 24 from them instead of the terminal's size; so a worker takes its
# controller's os.environ values back.

CONTROLLER_ENV = ("COLUMNS", "LINES")


@pytest.hookimpl(optionalhook=True)
def pytest_configure_node(node) -> None:  # the controller, for each worker it starts
    node.workerinput["termshade_env"] = {k: os.environ.get(k) for k in CONTROLLER_ENV}


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config: pytest.Config) -> None:
    env = getattr(config, "workerinput", {}).get("termshade_env", {})
    for key, value in env.items():
        if value is None:
            os.environ.pop(key, None)
        else:
            os.environ[key] = value


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    # the long tests marked early go first (a stable sort: the rest keep their order),
    # so that with -n 2 the other worker runs the rest of the suite meanwhile
    items.sort(key=lambda item: item.get_closest_marker("early") is None)


def pytest_unconfigure(config: pytest.Config) -> None:
    for _, proc in _WARMING:  # the run stopped before its tests (collection errors, ^C)
        proc.kill()
        proc.communicate()
    _WARMING.clear()
    for path in _PYCACHE:  # only the process that made it (a worker inherits it)
        shutil.rmtree(path, ignore_errors=True)


def pixel_scene(vertices, faces, width: int, height: int, **render) -> Scene:
    """An orthographic scene where world (x, y) maps to pixel (x + W/2, H/2 - y).

    The mesh is not normalised, so a vertex at pixel (X, Y) is given as
    world (X - W/2, H/2 - Y).
    """
    mesh = triangle_mesh(vertices, faces)
    return Scene(
        model=ModelSpec(source="test", normalize=False, rotate=(0.0, 0.0, 0.0)),
        camera=Camera(
            projection="orthographic",
            position=(0.0, 0.0, 10.0),
            height=float(height),
            near=0.1,
            far=100.0,
        ),
        lights=(Light(type="directional", direction=(0.0, 0.0, -1.0), orbit=False),),
        material=Material(color=(1.0, 1.0, 1.0), specular_coefficient=0.0),
        settings=RenderSettings(mode="fill", **render),
        ambient=(0.0, 0.0, 0.0),
        width=width,
        height=height,
        mesh=mesh,
    )


def pixels_to_world(points, width: int, height: int, z: float = 0.0) -> np.ndarray:
    """Pixel coordinates (X, Y) to the world coordinates of :func:`pixel_scene`."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    return np.column_stack([p[:, 0] - width / 2, height / 2 - p[:, 1], np.full(len(p), z)])


def frame_from_pixels(h: int, w: int, pixels: dict[tuple[int, int], tuple[float, float, float]]):
    """Colour (h, w, 3) float32 and mask (h, w) bool with the given covered pixels."""
    color = np.zeros((h, w, 3), np.float32)
    mask = np.zeros((h, w), bool)
    for (y, x), rgb in pixels.items():
        color[y, x] = rgb
        mask[y, x] = True
    return color, mask


@pytest.fixture
def make_pixel_scene():
    return pixel_scene


@pytest.fixture(autouse=True)
def _each_test_chooses_its_kernels_afresh(monkeypatch):
    """A test that read a large file on numba (termshade.kernels._RAN) leaves no choice
    behind for the tests after it on the same worker."""
    from termshade import kernels

    monkeypatch.setattr(kernels, "_RAN", [])


__all__ = ["frame_from_pixels", "pixel_scene", "pixels_to_world", "raster_calls", "replace"]


@pytest.fixture
def raster_calls(monkeypatch):
    """A list that gets "rasterize" or "draw_edges" each time the pipeline runs one of
    the rasteriser's kernels (of either backend)."""
    from termshade import pipeline

    calls: list[str] = []
    real = pipeline._raster

    class Counting:
        def __init__(self, impl):
            self.impl = impl

        def rasterize(self, *args):
            calls.append("rasterize")
            return self.impl.rasterize(*args)

        def draw_edges(self, *args):
            calls.append("draw_edges")
            return self.impl.draw_edges(*args)

    monkeypatch.setattr(pipeline, "_raster", lambda rm: Counting(real(rm)))
    return calls
