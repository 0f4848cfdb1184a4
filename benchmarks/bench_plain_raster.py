"""Benchmark of the numpy rasteriser (termshade.plain.raster) against the numba kernels.

Cases: the teapot framed as ``make_scene("teapot")`` frames it at 640x480 and
160x96, and any mesh files given (e.g. the Stanford bunny) at 320x192;
triangles with the scene's culling (on) and off, and the wire and
cull line modes. Each call gets fresh buffers, as render.visibility makes them.
Times are warm (the kernels compiled, numpy's code paths used once), the
median of ``--repeat`` runs, wall clock and process CPU time (on a shared
machine CPU time is the steadier of the two).

Run: ``.venv/bin/python benchmarks/bench_plain_raster.py [--repeat 15]``.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np

try:
    import termshade  # noqa: F401
except ImportError:  # running from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from termshade import camera
from termshade import raster as kernel
from termshade.api import make_scene
from termshade.plain import raster as plain

render = importlib.import_module("termshade.pipeline")  # the module, not the function


def call(module, scene, width, height, what):
    """One rasterisation of ``scene`` by ``module`` into fresh buffers."""
    scene = render.framed(scene, width, height, 1.0)  # the default camera for the size
    rm = render.cached_render_mesh(scene.mesh, scene.model.crease_angle)
    mv = render.placement(scene, rm).mv
    p = camera.projection(scene.camera, width, height, 1.0)
    face = np.full((height, width), -1, np.int32)
    depth = np.full((height, width), np.inf, np.float32)
    if what in ("wire", "cull"):
        edges = render.wire_edges(rm, what == "cull")
        return lambda: module.draw_edges(
            rm.positions,
            rm.triangles,
            edges,
            mv,
            p.perspective,
            p.sx,
            p.sy,
            p.near,
            p.far,
            what == "cull",
            face.copy(),
            depth.copy(),
        )
    bary = np.empty((height, width, 3), np.float32)
    none = np.zeros((0, 0), np.int32)
    return lambda: module.rasterize(
        rm.positions,
        rm.triangles,
        rm.valid,
        mv,
        p.perspective,
        p.sx,
        p.sy,
        p.near,
        p.far,
        what == "cull on",
        face.copy(),
        bary.copy(),
        depth.copy(),
        none,
    )


def median_ms(fn, repeat):
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return 1e3 * statistics.median(wall), 1e3 * statistics.median(cpu)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument(
        "meshes", nargs="*", help="more meshes, drawn at 320x192 (e.g. the Stanford bunny)"
    )
    args = parser.parse_args()
    cases = [("teapot", 640, 480), ("teapot", 160, 96)]
    cases += [(mesh, 320, 192) for mesh in args.meshes]
    print(
        f"{'model':10} {'size':>8} {'what':8} {'numba wall/cpu ms':>18} {'numpy wall/cpu ms':>18}"
    )
    for source, width, height in cases:
        scene = make_scene(source)
        for what in ("cull on", "cull off", "wire", "cull"):
            times = []
            for module in (kernel, plain):
                fn = call(module, scene, width, height, what)
                fn()  # warm
                times.append(median_ms(fn, args.repeat))
            (kw, kc), (pw, pc) = times
            print(
                f"{Path(source).stem[:10]:10} {width:>4}x{height:<4}{what:8} "
                f"{kw:9.2f}/{kc:<8.2f} {pw:9.2f}/{pc:<8.2f}"
            )


if __name__ == "__main__":
    main()
