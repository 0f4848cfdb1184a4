"""Peak resident memory of ``termshade render FILE --cols 160 --rows 48 > /dev/null``.

Usage::

    .venv/bin/python benchmarks/bench_memory.py [--triangles 1000000 5000000] [--dir /tmp]

For each size, a bumpy grid OBJ of about that many triangles is generated
into ``--dir`` (kept and reused when it exists) and rendered to terminal text
by the ``termshade`` command in a fresh process; the peak resident set size
(``ru_maxrss`` of that child, measured by a wrapper process so that each
figure is one command's alone) is printed with the load-only peak (reading
the OBJ in Python, no rendering) for comparison. The target is at most
1 GB for 1,000,000 triangles.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
TERMSHADE = Path(sys.executable).with_name("termshade")
LIMIT_1M = 1 << 30

_PEAK = """
import resource, subprocess, sys
subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"""


def write_grid_obj(path: Path, triangles: int) -> tuple[int, int]:
    """A height-field grid of about ``triangles`` triangles, ``v x y z`` with 6 decimals."""
    side = int(np.sqrt(triangles / 2.0)) + 1
    u, v = np.meshgrid(np.linspace(-1, 1, side), np.linspace(-1, 1, side))
    h = 0.1 * np.sin(3 * u) * np.cos(2 * v)
    verts = np.column_stack([u.ravel(), h.ravel(), v.ravel()])
    i = np.arange(side - 1)
    a = (i[:, None] * side + i[None, :]).ravel()
    quads = np.column_stack([a, a + side, a + side + 1, a + 1]) + 1
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w") as f:
        f.write("# generated grid for bench_memory.py\n")
        np.savetxt(f, verts, fmt="v %.6f %.6f %.6f")
        np.savetxt(f, tris, fmt="f %d %d %d")
    tmp.rename(path)
    return len(verts), len(tris)


def peak_rss(cmd: list[str]) -> tuple[int, float]:
    """(peak RSS in bytes, seconds) of ``cmd`` run with stdout to /dev/null."""
    t = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", _PEAK, *cmd], capture_output=True, text=True, check=True
    )
    return int(out.stdout.split()[-1]) * 1024, time.perf_counter() - t


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--triangles", type=int, nargs="+", default=[1_000_000, 5_000_000])
    p.add_argument("--dir", type=Path, default=Path("/tmp"))
    args = p.parse_args()
    # warm numba's cache so that compilation does not count
    peak_rss([str(TERMSHADE), "render", "cube", "--cols", "20", "--rows", "10"])
    base, _ = peak_rss([sys.executable, "-c", "import termshade.pipeline, termshade.io"])
    print(f"baseline (python + termshade imports): {base / 2**20:.0f} MiB")
    ok = True
    for n in args.triangles:
        path = args.dir / f"termshade-bench-{n}.obj"
        if not path.exists():
            t = time.perf_counter()
            write_grid_obj(path, n)
            print(f"wrote {path} in {time.perf_counter() - t:.1f} s")
        size = path.stat().st_size
        load, t_load = peak_rss(
            [sys.executable, "-c", f"from termshade.io import read_mesh; read_mesh({str(path)!r})"]
        )
        full, t_full = peak_rss(
            [str(TERMSHADE), "render", str(path), "--cols", "160", "--rows", "48"]
        )
        print(
            f"{n:>9} triangles ({size / 2**20:.0f} MiB file): load {load / 2**20:.0f} MiB "
            f"({t_load:.1f} s), load + render to text {full / 2**20:.0f} MiB ({t_full:.1f} s)"
        )
        if n <= 1_000_000 and full > LIMIT_1M:
            print(f"  over the {LIMIT_1M >> 20} MiB target")
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
