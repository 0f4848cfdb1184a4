"""Time to the first frame: ``termshade render FILE`` to text, as a new process.

Usage::

    .venv/bin/python benchmarks/bench_first_frame.py [--repeat 5] [--triangles 870000] [FILE ...]

Without files, writes a dragon-sized grid (bench_load.py) as OBJ, ASCII PLY and
binary PLY to a temporary directory. Each run is a fresh ``termshade render
FILE --cols 160 --rows 48`` with its output to /dev/null (warm numba cache:
one run first). Prints the median wall time. The C++ peer of issue 2 shows
its first frame of the 871k-triangle Stanford dragon after 0.86 s.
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
    exe = shutil.which("termshade", path=str(Path(sys.executable).parent)) or shutil.which("termshade")
    return [exe] if exe else [sys.executable, "-m", "termshade"]


def first_frame(path: Path, repeat: int) -> float:
    cmd = termshade_command() + ["render", str(path), "--cols", "160", "--rows", "48"]
    subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True)  # warm the numba cache
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True)
        times.append(time.perf_counter() - t)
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
            files = [Path(tmp) / "grid.obj", Path(tmp) / "grid_ascii.ply",
                     Path(tmp) / "grid_binary.ply"]
            write_grid_obj(files[0], args.triangles)
            write_grid_ply(files[1], args.triangles, binary=False)
            write_grid_ply(files[2], args.triangles, binary=True)
        for path in files:
            print(f"{path.name}: first frame {first_frame(path, args.repeat):.2f} s (median)")


if __name__ == "__main__":
    main()
