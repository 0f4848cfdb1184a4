"""Frame time of ``termshade.render`` with the mesh already loaded.

Usage: python benchmarks/bench_render.py [MESH ...] [--size WxH] [--repeat N]

Each MESH is a mesh file, a built-in model name, or ``sphereN``: a generated
UV sphere of about N triangles. The default is the built-in ``tux`` (7998
triangles), ``sphere70000`` (the size of the Stanford bunny) and
``sphere1000000``. Prints the median and the best of N warm renders per
shading mode (and the fill and wire modes), on one core. Targets (issue 2):
the Stanford bunny (69,451 triangles; pass its file) at 320x192 at most 3 ms
per frame in each shading mode; a 1,000,000-triangle mesh at most 35 ms.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import replace

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import termshade  # noqa: E402
from termshade.mesh import triangle_mesh  # noqa: E402

DEFAULT_MESHES = ["tux", "sphere70000", "sphere1000000"]


def grid_sphere(n_triangles: int):
    """A UV sphere with about ``n_triangles`` triangles (no file needed)."""
    seg = int(np.sqrt(n_triangles / 2))
    rings = max(seg // 2, 2)
    seg = n_triangles // (2 * rings)
    th = np.linspace(0, np.pi, rings + 1)
    ph = np.linspace(0, 2 * np.pi, seg, endpoint=False)
    t, p = np.meshgrid(th, ph, indexing="ij")
    v = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    idx = np.arange((rings + 1) * seg).reshape(rings + 1, seg)
    a, b = idx[:-1], np.roll(idx[:-1], -1, axis=1)
    c, d = idx[1:], np.roll(idx[1:], -1, axis=1)
    faces = np.concatenate(
        [np.stack([a, c, d], -1).reshape(-1, 3), np.stack([a, d, b], -1).reshape(-1, 3)]
    )
    return triangle_mesh(v, faces, name=f"sphere{len(faces)}")


def bench(scene, width, height, repeat):
    termshade.render(scene, width, height)  # compile / warm caches
    times = []
    for i in range(repeat):
        t0 = time.perf_counter()
        termshade.render(scene, width, height, time=i * 0.05)
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3, min(times) * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "meshes",
        nargs="*",
        default=DEFAULT_MESHES,
        metavar="MESH",
        help="mesh file, built-in name or sphereN (default: %(default)s)",
    )
    ap.add_argument("--size", default="320x192")
    ap.add_argument("--repeat", type=int, default=50)
    args = ap.parse_args()
    width, height = (int(x) for x in args.size.split("x"))
    for source in args.meshes:
        if source.startswith("sphere") and source[6:].isdigit():
            mesh = grid_sphere(int(source[6:]))
        else:
            t0 = time.perf_counter()
            mesh = termshade.make_scene(source).mesh
            print(f"load {os.path.basename(source)}: {(time.perf_counter() - t0) * 1e3:.0f} ms")
        base = termshade.make_scene("triangle")
        base = replace(base, mesh=mesh)
        print(f"{mesh.name}: {mesh.n_triangles} triangles at {width}x{height}")
        for mode, shading in (
            ("shade", "flat"),
            ("shade", "gouraud"),
            ("shade", "phong"),
            ("fill", "phong"),
            ("wire", "phong"),
        ):
            scene = replace(base, settings=replace(base.settings, mode=mode, shading=shading))
            med, best = bench(scene, width, height, args.repeat)
            print(f"  {mode:5} {shading:8} median {med:7.2f} ms   best {best:7.2f} ms")


if __name__ == "__main__":
    main()
