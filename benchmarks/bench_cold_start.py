"""The first minute of a new user: cold and warm start times, each a new process.

Usage::

    .venv/bin/python benchmarks/bench_cold_start.py [--repeat 5] [--cold-repeat 1]
        [--scan MESH.obj] [--scan-triangles 1000000] [--skip-cold]

Cold (an empty ``XDG_CACHE_HOME`` each time, as right after ``pip install``):
time to the first PNG (``termshade render teapot -o x.png``), to the first
terminal frame (``termshade render teapot`` in a 160x48 tmux pane, until the
picture is on screen), to the viewer's first frame in tmux, and until the
viewer runs on the compiled kernels (its status line loses "numpy").
Warm (after the background compile finished): the same, plus ``--version``,
``--help`` and ``python -c "import numpy, PIL.Image"`` as the yardstick, and
the first frame of a scan-like mesh: ``--scan`` (a scanned mesh such as the
Stanford bunny; default the built-in tux, which is not a scan) subdivided (each
triangle into four, new vertices after the old ones in order of first use, so the
file keeps the scan's vertex order) until it has about ``--scan-triangles`` triangles.
Files are read as a user meets them: a second open loads the mesh kept in the
cache (:mod:`termshade.io.meshcache`); the rows marked "parsed" run with
``TERMSHADE_MESH_CACHE=0``, as the first open of a file.
Prints medians; ratios from one run are what to compare on a noisy machine. The
warm runs are interleaved (each round runs every figure once), and what is typed
into tmux (the viewer, ``render`` until on screen) is compared with the yardstick
typed into a pane the same way (its ``print`` of blocks and "fps" on screen).
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

TMUX_SIZE = ("160", "48")


def termshade_command() -> list[str]:
    exe = shutil.which("termshade", path=str(Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "termshade"]


def user_env(cache: Path) -> dict[str, str]:
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("NUMBA_CACHE_DIR", "TERMSHADE_KERNELS", "TERMSHADE_COMPILE")
    }
    return {**env, "XDG_CACHE_HOME": str(cache)}


def timed(cmd: list[str], env: dict[str, str]) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
    return time.perf_counter() - t


class Pane:
    """A private tmux server with one 160x48 pane running ``sh``."""

    def __init__(self, env: dict[str, str]) -> None:
        self.tmux = ["tmux", "-L", f"bench-cold-{os.getpid()}-{time.monotonic_ns()}"]
        subprocess.run(
            self.tmux + ["new", "-d", "-x", TMUX_SIZE[0], "-y", TMUX_SIZE[1], "sh"],
            check=True,
            env=env,
        )
        time.sleep(0.3)

    def type(self, line: str) -> float:
        t = time.perf_counter()
        subprocess.run(self.tmux + ["send-keys", line, "Enter"], check=True)
        return t

    def text(self) -> str:
        return subprocess.run(
            self.tmux + ["capture-pane", "-p"], text=True, capture_output=True
        ).stdout

    def wait(self, cond, start: float, timeout: float = 600.0) -> float:
        while not cond(self.text()):
            if time.perf_counter() - start > timeout:
                raise RuntimeError("timed out:\n" + self.text())
            time.sleep(0.005)
        return time.perf_counter() - start

    def close(self) -> None:
        subprocess.run(self.tmux + ["kill-server"], stderr=subprocess.DEVNULL)


def blocks(text: str) -> int:
    return sum(text.count(ch) for ch in "\u2580\u2584\u2588")


def terminal_frame(env: dict[str, str], model: str) -> float:
    pane = Pane(env)
    try:
        cmd = " ".join(termshade_command() + ["render", model]) + "; echo DONE"
        start = pane.type(f"clear; {cmd}")
        return pane.wait(lambda s: "DONE" in s and blocks(s) > 50, start)
    finally:
        pane.close()


def viewer_first_frame(env: dict[str, str], model: str = "") -> float:
    """Time to the viewer's first shaded frame with an fps figure."""
    pane = Pane(env)
    try:
        start = pane.type(" ".join(termshade_command() + ([model] if model else [])))
        first = pane.wait(lambda s: " fps" in s and blocks(s) > 50, start)
        subprocess.run(pane.tmux + ["send-keys", "q"])
        return first
    finally:
        pane.close()


def viewer_frames(env: dict[str, str], model: str = "") -> tuple[float, float]:
    """(first shaded frame with an fps figure, first frame on the compiled kernels)."""
    pane = Pane(env)
    try:
        start = pane.type(" ".join(termshade_command() + ([model] if model else [])))
        first = pane.wait(lambda s: " fps" in s and blocks(s) > 50, start)
        compiled = pane.wait(lambda s: " fps" in s and "numpy" not in s, start, timeout=900)
        subprocess.run(pane.tmux + ["send-keys", "q"])
        return first, compiled
    finally:
        pane.close()


def pane_yardstick(env: dict[str, str]) -> float:
    """The yardstick measured as the viewer is: ``import numpy, PIL.Image`` typed into a
    pane, until what it then prints (blocks and "fps") is on the screen."""
    pane = Pane(env)
    try:
        code = "import numpy, PIL.Image; print(chr(0x2588) * 60, 'fps')"
        start = pane.type(f'{sys.executable} -c "{code}"')
        return pane.wait(lambda s: " fps" in s and blocks(s) > 50, start)
    finally:
        pane.close()


def wait_compiled(cache: Path, timeout: float = 900.0) -> float:
    t = time.perf_counter()
    while not list((cache / "termshade" / "numba").glob("*/compiled")):
        if time.perf_counter() - t > timeout:
            raise RuntimeError("the background compile did not finish")
        time.sleep(0.2)
    return time.perf_counter() - t


def subdivide(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each triangle into four; midpoints numbered after the old vertices by first use."""
    a, b, c = faces[:, 0], faces[:, 1], faces[:, 2]
    edges = np.stack([np.stack([a, b], 1), np.stack([b, c], 1), np.stack([c, a], 1)], 1)
    keys = np.sort(edges, axis=2).reshape(-1, 2)
    _, first, inverse = np.unique(
        keys[:, 0] * len(vertices) + keys[:, 1], return_index=True, return_inverse=True
    )
    order = np.argsort(np.argsort(first))  # unique edges by first use
    mid = len(vertices) + order[inverse].reshape(-1, 3)
    new = np.empty((len(first), 3))
    new[order] = (vertices[keys[first, 0]] + vertices[keys[first, 1]]) / 2
    ab, bc, ca = mid[:, 0], mid[:, 1], mid[:, 2]
    out = np.stack(
        [
            np.stack([a, ab, ca], 1),
            np.stack([ab, b, bc], 1),
            np.stack([ca, bc, c], 1),
            np.stack([ab, bc, ca], 1),
        ],
        1,
    ).reshape(-1, 3)
    return np.concatenate([vertices, new]), out


def scan_like(source: Path, triangles: int, out: Path) -> int:
    import trimesh

    mesh = trimesh.load(source, force="mesh", process=False)
    v, f = np.asarray(mesh.vertices, float), np.asarray(mesh.faces, np.int64)
    while len(f) * 4 <= triangles * 1.2:
        v, f = subdivide(v, f)
    with open(out, "w") as fh:
        np.savetxt(fh, v, fmt="v %.6f %.6f %.6f")
        np.savetxt(fh, f + 1, fmt="f %d %d %d")
    return len(f)


def default_scan() -> Path:
    import termshade

    return Path(termshade.__file__).parent / "data" / "tux.obj"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="warm runs per figure")
    parser.add_argument(
        "--cold-repeat",
        type=int,
        default=1,
        help="cold runs per figure (each waits for a whole compile)",
    )
    parser.add_argument("--scan", type=Path, default=None, help="a scanned mesh (OBJ/PLY)")
    parser.add_argument("--scan-triangles", type=int, default=1_000_000)
    parser.add_argument("--skip-cold", action="store_true")
    args = parser.parse_args()
    ts = termshade_command()
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        png = str(tmp_path / "x.png")
        if not args.skip_cold:
            cold = {"png": [], "terminal": [], "viewer": [], "viewer on numba": [], "compile": []}
            for k in range(args.cold_repeat):
                env = user_env(tmp_path / f"cold-png-{k}")
                cold["png"].append(timed(ts + ["render", "teapot", "-o", png], env))
                cold["compile"].append(wait_compiled(tmp_path / f"cold-png-{k}"))
                cold["terminal"].append(
                    terminal_frame(user_env(tmp_path / f"cold-t-{k}"), "teapot")
                )
                wait_compiled(tmp_path / f"cold-t-{k}")
                first, compiled = viewer_frames(user_env(tmp_path / f"cold-v-{k}"))
                cold["viewer"].append(first)
                cold["viewer on numba"].append(compiled)
            for name, values in cold.items():
                extra = " (after the first PNG)" if name == "compile" else ""
                print(f"cold  {name:18s} {statistics.median(values):6.2f} s{extra}")
        warm_cache = tmp_path / "warm"
        env = user_env(warm_cache)
        timed(ts + ["render", "teapot", "-o", png], env)
        wait_compiled(warm_cache)
        source = args.scan or default_scan()
        scan = tmp_path / "scan.obj"
        n = scan_like(source, args.scan_triangles, scan)
        base = {k: v for k, v in env.items() if k != "PYTHONDONTWRITEBYTECODE"}
        for cmd in (
            ts + ["render", str(scan), "--cols", "160", "--rows", "48"],
            ts + ["render", str(source), "--cols", "160", "--rows", "48"],
        ):
            timed(cmd, base)  # byte code and kernels in place
        jobs = {
            "import numpy, PIL": [sys.executable, "-c", "import numpy, PIL.Image"],
            "--version": ts + ["--version"],
            "--help": ts + ["--help"],
            "teapot png": ts + ["render", "teapot", "-o", png],
            "teapot 160x48 text": ts + ["render", "teapot", "--cols", "160", "--rows", "48"],
            f"{source.name} 160x48": ts + ["render", str(source), "--cols", "160", "--rows", "48"],
            f"scan-like {n} tris": ts + ["render", str(scan), "--cols", "160", "--rows", "48"],
        }
        parsed = {**env, "TERMSHADE_MESH_CACHE": "0"}  # every read parses: a file's first open
        runs: dict[str, list[float]] = {name: [] for name in jobs}
        runs.update({f"{name}, parsed": [] for name in list(jobs)[-2:]})
        panes: dict[str, list[float]] = {}
        for _ in range(args.repeat):  # interleaved: a busy moment of the machine hits all
            for name, cmd in jobs.items():
                runs[name].append(timed(cmd, env))
            for name in list(jobs)[-2:]:
                runs[f"{name}, parsed"].append(timed(jobs[name], parsed))
            if shutil.which("tmux"):
                panes.setdefault("yardstick in a pane", []).append(pane_yardstick(env))
                for model in ("", str(source)):
                    shown = model and Path(model).name or "teapot"
                    panes.setdefault(f"viewer {shown}", []).append(viewer_first_frame(env, model))
                shown_render = panes.setdefault("render teapot in a pane", [])
                shown_render.append(terminal_frame(env, "teapot"))
        yard = statistics.median(runs["import numpy, PIL"])
        for name, values in runs.items():
            value = statistics.median(values)
            print(f"warm  {name:30s} {value:6.2f} s  ({value / yard:.2f}x import numpy, PIL)")
        if panes:  # typed into tmux, until on screen: against the yardstick typed the same way
            pane_yard = statistics.median(panes["yardstick in a pane"])
            for name, values in panes.items():
                value = statistics.median(values)
                ratio = value / pane_yard
                print(f"pane  {name:30s} {value:6.2f} s  ({ratio:.2f}x the pane's yardstick)")


if __name__ == "__main__":
    main()
