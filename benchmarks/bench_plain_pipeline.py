"""The numpy twins (termshade.plain) next to the numba kernels, warm.

Usage: python benchmarks/bench_plain_pipeline.py [--repeat N] [MESH ...]

Prints, per case, the median and best wall time and the median CPU time of
N warm calls, for the twin and for the kernel; the two are called in turn,
so a busy machine slows both alike. Targets (issue 10): prepare teapot
<= 20 ms, bunny <= 80 ms; shade Phong on the teapot at 640x480 <= 30 ms,
at 160x96 <= 3 ms (median wall).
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
from termshade import geometry  # noqa: E402
from termshade.io import load_mesh  # noqa: E402
from termshade.plain import geometry as plain_geometry  # noqa: E402
from termshade.plain import shading as plain_shading  # noqa: E402
from termshade.pipeline import material_tables, object_lights, visibility  # noqa: E402
from termshade.shading import SHADING_CODES, MaterialTables, ShadedMesh, shade  # noqa: E402

from pathlib import Path  # noqa: E402


def shade_args(scene, width, height):
    """The kernel's arguments for one frame of ``scene`` (rasterised by numba)."""
    vis = visibility(scene, width, height)
    rm = vis.rm
    lights = object_lights(scene, vis.place, 0.0)
    materials = MaterialTables(*material_tables(scene.material, rm.materials))
    return (
        vis.face,
        vis.bary,
        SHADING_CODES[scene.settings.shading],
        ShadedMesh.of(rm),
        materials,
        lights.table,
        lights.viewer,
        lights.switches,
        np.asarray(scene.settings.background, np.float64),
        np.empty((height, width, 3), np.float32),
    )


def compare(label, twin, kernel, repeat):
    calls = {"numpy": twin, "kernel": kernel}
    times = {k: ([], []) for k in calls}
    for f in calls.values():
        f()
    for _ in range(repeat):
        for k, f in calls.items():
            w, c = time.perf_counter(), time.process_time()
            f()
            times[k][1].append(time.process_time() - c)
            times[k][0].append(time.perf_counter() - w)
    line = [f"{label:34s}"]
    for k, (wall, cpu) in times.items():
        line.append(
            f"{k} {statistics.median(wall) * 1e3:7.2f} ms (best {min(wall) * 1e3:6.2f}, "
            f"cpu {statistics.median(cpu) * 1e3:6.2f})"
        )
    print("   ".join(line), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=30)
    ap.add_argument(
        "meshes", nargs="*", type=Path, help="more mesh files (e.g. the Stanford bunny)"
    )
    args = ap.parse_args()
    meshes = {"teapot": termshade.make_scene("teapot").mesh}
    for path in args.meshes:
        meshes[path.stem] = load_mesh(str(path))
    for name, mesh in meshes.items():
        for crease in (180.0, 30.0):
            compare(
                f"prepare {name} crease {crease:g}",
                lambda: plain_geometry.build_render_mesh(mesh, crease),
                lambda: geometry.build_render_mesh(mesh, crease),
                args.repeat,
            )
    teapot = termshade.make_scene("teapot")
    for shading in ("phong", "gouraud", "flat"):
        scene = replace(teapot, settings=replace(teapot.settings, shading=shading))
        for width, height in ((640, 480), (160, 96)):
            a = shade_args(scene, width, height)
            compare(
                f"shade {shading} teapot {width}x{height}",
                lambda: plain_shading.shade(*a),
                lambda: shade(*a),
                args.repeat,
            )


if __name__ == "__main__":
    main()
