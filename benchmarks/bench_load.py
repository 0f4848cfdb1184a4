"""Time termshade's OBJ and PLY readers against ``trimesh.load(..., process=False)``.

Usage::

    .venv/bin/python benchmarks/bench_load.py [--repeat 5] [--triangles 870000] [MESH ...]

Measures the mesh files given (default: the package's ``tux.obj``, the
built-in Tux; pass e.g. the Stanford bunny's OBJ for the README's figure) and
a generated grid OBJ of about ``--triangles`` triangles (the size of the
Stanford dragon: 871k triangles, ~435k vertices, ~1.3M lines), written to a
temporary file with dragon-like number formatting, and the same grid as ASCII
and binary PLY (the Stanford dragon is distributed as ``dragon_vrip.ply``, an
ASCII PLY). Prints the median of ``--repeat`` runs after one warm-up run
(which also loads numba's cache).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

SHIPPED = Path(__file__).resolve().parents[1] / "src" / "termshade" / "data" / "tux.obj"


def grid(triangles: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """A bumpy height-field grid with about ``triangles`` triangles: (V, 3) and (F, 3) 0-based."""
    side = int(np.sqrt(triangles / 2.0)) + 1
    rng = np.random.default_rng(seed)
    u, v = np.meshgrid(np.linspace(-1, 1, side), np.linspace(-1, 1, side))
    h = 0.1 * np.sin(3 * u) * np.cos(2 * v) + 1e-4 * rng.standard_normal(u.shape)
    verts = np.column_stack([u.ravel(), h.ravel(), v.ravel()])
    i = np.arange(side - 1)
    a = (i[:, None] * side + i[None, :]).ravel()
    quads = np.column_stack([a, a + side, a + side + 1, a + 1])
    return verts, np.concatenate([quads[:, [0, 1, 2]], quads[:, [0, 2, 3]]])


def write_grid_obj(
    path: Path, triangles: int, seed: int = 0, normals: bool = False
) -> tuple[int, int]:
    """Write :func:`grid` as OBJ, with a ``vn`` per vertex and ``f a//a ...`` faces when
    ``normals``; returns the numbers of vertices and triangles written."""
    verts, tris = grid(triangles, seed)
    with open(path, "w") as f:
        f.write("# generated grid for bench_load.py\n")
        np.savetxt(f, verts, fmt="v %.6f %.6f %.6f")
        if normals:
            up = np.zeros_like(verts)
            up[:, 1] = 1.0
            np.savetxt(f, up, fmt="vn %.6f %.6f %.6f")
            np.savetxt(f, np.repeat(tris + 1, 2, axis=1), fmt="f %d//%d %d//%d %d//%d")
        else:
            np.savetxt(f, tris + 1, fmt="f %d %d %d")
    return len(verts), len(tris)


def write_grid_ply(path: Path, triangles: int, binary: bool = False, seed: int = 0) -> None:
    """Write :func:`grid` as PLY laid out like ``dragon_vrip.ply`` (float x y z, uchar/int lists)."""
    verts, tris = grid(triangles, seed)
    head = (
        "ply\nformat " + ("binary_little_endian" if binary else "ascii") + " 1.0\n"
        f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    with open(path, "wb") as f:
        f.write(head.encode())
        if binary:
            f.write(verts.astype("<f4").tobytes())
            rec = np.zeros(len(tris), dtype=[("n", "u1"), ("v", "<i4", 3)])
            rec["n"], rec["v"] = 3, tris
            f.write(rec.tobytes())
        else:
            np.savetxt(f, verts, fmt="%.6f %.6f %.6f")
            np.savetxt(f, tris, fmt="3 %d %d %d")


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

    from termshade.io import read_mesh

    mesh = read_mesh(path)
    size = path.stat().st_size / 1e6
    ours = median_time(lambda: read_mesh(path), repeat)
    theirs = median_time(lambda: trimesh.load(path, process=False, force="mesh"), repeat)
    print(
        f"{path.name}: {len(mesh.vertices)} vertices, {mesh.n_triangles} triangles, {size:.1f} MB"
    )
    print(f"  termshade read_mesh       {ours * 1000:8.1f} ms")
    print(f"  trimesh process=False     {theirs * 1000:8.1f} ms   ({theirs / ours:.1f}x slower)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "meshes",
        nargs="*",
        type=Path,
        default=[SHIPPED],
        metavar="MESH",
        help="mesh files to read (default: %(default)s)",
    )
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--triangles", type=int, default=870_000, help="triangles of the generated grid (0: none)"
    )
    args = parser.parse_args()
    for path in args.meshes:
        bench(path, args.repeat)
    if not args.triangles:
        return
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "grid.obj"
        write_grid_obj(path, args.triangles)
        bench(path, args.repeat)
        for binary in (False, True):
            path = Path(tmp) / ("grid_binary.ply" if binary else "grid_ascii.ply")
            write_grid_ply(path, args.triangles, binary)
            bench(path, args.repeat if binary else 1)  # trimesh's ASCII PLY takes seconds


if __name__ == "__main__":
    main()
