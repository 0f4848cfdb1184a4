"""Time termshade's OBJ reader against ``trimesh.load(..., process=False)``.

Usage::

    .venv/bin/python benchmarks/bench_load.py [--repeat 5] [--triangles 870000]

Measures the Stanford bunny from ``/work/shared/models`` (when present) and a
generated grid OBJ of about ``--triangles`` triangles (the size of the
Stanford dragon: 871k triangles, ~435k vertices, ~1.3M lines), written to a
temporary file with dragon-like number formatting. Prints the median of
``--repeat`` runs after one warm-up run (which also loads numba's cache).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

BUNNY = Path(__file__).resolve().parents[2] / "shared" / "models" / "stanford-bunny.obj"


def write_grid_obj(path: Path, triangles: int, seed: int = 0) -> tuple[int, int]:
    """Write a bumpy height-field grid with about ``triangles`` triangles.

    Returns
    -------
    (int, int)
        Numbers of vertices and triangles written.
    """
    side = int(np.sqrt(triangles / 2.0)) + 1
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.linspace(-1, 1, side), np.linspace(-1, 1, side))
    h = 0.1 * np.sin(3 * u) * np.cos(2 * v) + 1e-4 * rng.standard_normal(u.shape)
    verts = np.column_stack([u.ravel(), h.ravel(), v.ravel()])
    i = np.arange(side - 1)
    a = (i[:, None] * side + i[None, :]).ravel()
    quads = np.column_stack([a, a + side, a + side + 1, a + 1]) + 1
    tris = np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])
    with open(path, "w") as f:
        f.write("# generated grid for bench_load.py\n")
        np.savetxt(f, verts, fmt="v %.6f %.6f %.6f")
        np.savetxt(f, tris, fmt="f %d %d %d")
    return len(verts), len(tris)


def median_time(fn, repeat: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def bench(path: Path, repeat: int) -> None:
    import trimesh

    from termshade.io.obj import read_obj

    mesh = read_obj(path)
    size = path.stat().st_size / 1e6
    ours = median_time(lambda: read_obj(path), repeat)
    theirs = median_time(lambda: trimesh.load(path, process=False, force="mesh"), repeat)
    print(f"{path.name}: {len(mesh.vertices)} vertices, {mesh.n_triangles} triangles, {size:.1f} MB")
    print(f"  termshade read_obj        {ours * 1000:8.1f} ms")
    print(f"  trimesh process=False     {theirs * 1000:8.1f} ms   ({theirs / ours:.1f}x slower)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--triangles", type=int, default=870_000)
    args = parser.parse_args()
    if BUNNY.exists():
        bench(BUNNY, args.repeat)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "grid.obj"
        write_grid_obj(path, args.triangles)
        bench(path, args.repeat)


if __name__ == "__main__":
    main()
