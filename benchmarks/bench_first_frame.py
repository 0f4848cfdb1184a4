"""Time to the first frame: ``termshade render FILE`` to text, as a new process.

Usage::

    .venv/bin/python benchmarks/bench_first_frame.py [--repeat 5] [--triangles 870000] [FILE ...]

Without files, writes a dragon-sized grid (bench_load.py) as OBJ, ASCII PLY,
binary PLY, and OBJ with a normal per vertex, to a temporary directory. Each
run is a fresh ``termshade render FILE --cols 160 --rows 48`` with its output
to /dev/null (warm numba cache and byte code: one run first). Prints the
median wall time; then, with tmux, the time from typing ``termshade FILE``
(the viewer) to its status line on screen, for the first file. The C++ peer
of issue 2 shows its first frame of the 871k-triangle Stanford dragon after
0.86 s.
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

sys.path.insert(0, str(Path(__file__).parent))
from bench_load import write_grid_obj, write_grid_ply  # noqa: E402


def termshade_command() -> list[str]:
    exe = shutil.which("termshade", path=str(Path(sys.executable).parent)) or shutil.which(
        "termshade"
    )
    return [exe] if exe else [sys.executable, "-m", "termshade"]


def first_frame(path: Path, repeat: int) -> float:
    cmd = termshade_command() + ["render", str(path), "--cols", "160", "--rows", "48"]
    # warm the numba cache, and write byte code as a regular (pip) install has it,
    # also for an editable install where PYTHONDONTWRITEBYTECODE is set
    warm_env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True, env=warm_env)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def viewer_first_frame(path: Path, repeat: int) -> float | None:
    """Median time from typing ``termshade FILE`` in a 160x48 tmux pane to the
    viewer's status line on screen (None without tmux)."""
    if shutil.which("tmux") is None:
        return None
    command = " ".join(termshade_command() + [str(path)])
    times = []
    for k in range(repeat + 1):  # the first run warms the viewer's kernels
        tmux = ["tmux", "-L", f"bench-first-frame-{os.getpid()}-{k}"]
        try:
            subprocess.run(tmux + ["new", "-d", "-x", "160", "-y", "48", "sh"], check=True)
            time.sleep(0.5)
            t = time.perf_counter()
            subprocess.run(tmux + ["send-keys", command, "Enter"], check=True)
            while (
                " tris "
                not in subprocess.run(
                    tmux + ["capture-pane", "-p"], text=True, capture_output=True
                ).stdout
            ):
                if time.perf_counter() - t > 300:
                    raise RuntimeError("the viewer showed no status line")
                time.sleep(0.005)
            if k:
                times.append(time.perf_counter() - t)
            subprocess.run(tmux + ["send-keys", "q"])
            time.sleep(0.3)
        finally:
            subprocess.run(tmux + ["kill-server"], stderr=subprocess.DEVNULL)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="*", type=Path)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--triangles", type=int, default=870_000)
    args = parser.parse_args()
    env_note = os.environ.get("NUMBA_NUM_THREADS", "default")
    print(f"NUMBA_NUM_THREADS={env_note}")
    with tempfile.TemporaryDirectory() as tmp:
        files = args.files
        if not files:
            files = [
                Path(tmp) / "grid.obj",
                Path(tmp) / "grid_ascii.ply",
                Path(tmp) / "grid_binary.ply",
                Path(tmp) / "grid_normals.obj",
            ]
            write_grid_obj(files[0], args.triangles)
            write_grid_ply(files[1], args.triangles, binary=False)
            write_grid_ply(files[2], args.triangles, binary=True)
            write_grid_obj(files[3], args.triangles, normals=True)
        for path in files:
            print(f"{path.name}: first frame {first_frame(path, args.repeat):.2f} s (median)")
        viewer = viewer_first_frame(files[0], args.repeat)
        if viewer is not None:
            print(f"{files[0].name}: viewer status line after {viewer:.2f} s (median, tmux)")


if __name__ == "__main__":
    main()
