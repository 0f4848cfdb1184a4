"""Kernels against their numpy twins (termshade.plain): encoding and mesh reading.

Output: a 160x48-cell frame of the teapot (half blocks, shaded, warm), full
encodes and diffs with about 10 % of the cells changed, at every depth.
Reading: the OBJ (and, made from it, ASCII and binary PLY) files given.
Medians of warm runs, milliseconds.

Run: ``.venv/bin/python benchmarks/bench_plain_io.py [mesh files ...]``.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

import termshade
from termshade.io import _triangulate, obj, ply
from termshade.output import ansi, cells, color
from termshade.output.glyphs import cells_for, pixel_grid
from termshade.plain import ansi as pansi
from termshade.plain import cells as pcells
from termshade.plain import color as pcolor
from termshade.plain import objparse as pobj
from termshade.plain import plyparse as pply
from termshade.plain import triangulate as ptri

OUTPUT_TWINS = [
    (cells, "_rgb8_kernel", pcells.rgb8_kernel),
    (cells, "_half_kernel", pcells.half_kernel),
    (color, "_to_256_kernel", pcolor.to_256_kernel),
    (color, "_to_16_kernel", pcolor.to_16_kernel),
    (ansi, "_pack_kernel", pansi.pack_kernel),
    (ansi, "_encode_kernel", pansi.encode_kernel),
]
MESH_TWINS = [(obj, "K", pobj), (ply, "K", pply), (_triangulate, "triangulate", ptri.triangulate)]


@contextmanager
def swapped(twins):
    saved = [getattr(m, name) for m, name, _ in twins]
    for m, name, twin in twins:
        setattr(m, name, twin)
    try:
        yield
    finally:
        for (m, name, _), old in zip(twins, saved):
            setattr(m, name, old)


def median_ms(fn, repeat: int = 30, clock=time.perf_counter) -> float:
    """Median milliseconds of warm calls (``clock``: wall, or time.process_time for CPU)."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = clock()
        fn()
        times.append(clock() - t0)
    return 1e3 * statistics.median(times)


def frames(cols: int = 160, rows: int = 48):
    scene = termshade.make_scene("teapot", settings={"mode": "shade"})
    w, h, aspect = pixel_grid("half", cols, rows)
    f = termshade.render(scene, w, h, pixel_aspect=aspect)
    new = cells_for("half", f.color, f.mask)
    rng = np.random.default_rng(0)
    pick = rng.random(new.shape) < 0.10
    px = f.color.copy()
    px[np.repeat(pick, 2, axis=0)] *= 0.5  # ~10 % of the cells change
    old = cells_for("half", px, f.mask | np.repeat(pick, 2, axis=0))
    return f, old, new


def bench_output() -> None:
    f, old, new = frames()
    changed = 0
    print("output, 160x48 half-block teapot frame (ms, median):")
    print(f"{'':22}{'kernel':>9}{'plain':>9}")
    rows = [("cells_half", lambda: cells_for("half", f.color, f.mask))]
    for depth in (0, 16, 256, "truecolor"):
        rows.append((f"encode_full {depth}", lambda d=depth: ansi.encode_full(new, d)))
        rows.append((f"encode_diff {depth}", lambda d=depth: ansi.encode_diff(old, new, d)))
    for name, fn in rows:
        k = median_ms(fn)
        with swapped(OUTPUT_TWINS):
            p = median_ms(fn)
        print(f"{name:22}{k:9.2f}{p:9.2f}")
    fgc = ansi.style_codes(new.fg, new.has_fg, 3)
    changed = (new.chars != old.chars) | (fgc != ansi.style_codes(old.fg, old.has_fg, 3))
    print(f"(diff: {changed.mean():.1%} of the cells changed)")


def bench_mesh(paths: list[Path]) -> None:
    print("mesh reading, load_mesh (ms, median of 5; wall and CPU):")
    print(f"{'':30}{'kernel':>9}{'plain':>9}{'kernel cpu':>12}{'plain cpu':>11}")
    for path in paths:
        load = lambda: termshade.io.load_mesh(str(path))  # noqa: E731
        k = median_ms(load, 5)
        kc = median_ms(load, 5, time.process_time)
        with swapped(MESH_TWINS):
            p = median_ms(load, 5)
            pc = median_ms(load, 5, time.process_time)
        print(f"{path.name:30}{k:9.1f}{p:9.1f}{kc:12.1f}{pc:11.1f}")


def ply_copies(path: Path, folder: Path) -> list[Path]:
    """ASCII and binary PLY files of the mesh of ``path``."""
    mesh = termshade.io.load_mesh(str(path))
    v, fc = mesh.vertices, mesh.faces
    head = (
        f"ply\nformat {{}} 1.0\nelement vertex {len(v)}\nproperty float x\n"
        f"property float y\nproperty float z\nelement face {len(fc)}\n"
        f"property list uchar int vertex_indices\nend_header\n"
    )
    a = folder / (path.stem + "-ascii.ply")
    lines = [" ".join(f"{x:.6g}" for x in row) for row in v]
    lines += [f"3 {i} {j} {k}" for i, j, k in fc]
    a.write_text(head.format("ascii") + "\n".join(lines) + "\n")
    b = folder / (path.stem + "-binary.ply")
    rec = np.zeros(len(fc), [("n", "u1"), ("i", "<i4", (3,))])
    rec["n"], rec["i"] = 3, fc
    b.write_bytes(
        head.format("binary_little_endian").encode() + v.astype("<f4").tobytes() + rec.tobytes()
    )
    return [a, b]


if __name__ == "__main__":
    bench_output()
    meshes = [Path(p) for p in sys.argv[1:]]
    with tempfile.TemporaryDirectory() as tmp:
        extra = [q for p in meshes if p.suffix == ".obj" for q in ply_copies(p, Path(tmp))]
        if meshes:
            bench_mesh(meshes + extra)
