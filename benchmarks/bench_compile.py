"""Cold compile time of the lighting and shading kernels (empty numba cache).

Usage: python benchmarks/bench_compile.py [--repeat N] [--src DIR ...]

Each run is a new process whose ``NUMBA_CACHE_DIR`` holds every kernel but
those of ``lighting.py`` and ``shading.py`` (copied from a first, untimed run
that compiles all). It first loads what a frame needs before shading
(``pipeline.visibility``), then
times the first ``render`` minus a second one (the shading kernels compile:
``shading.shade`` and the helpers it calls, every model), and the first
``lighting.illuminate`` call (``light_terms``). With ``--src``, the runs
alternate between the source trees given (each a ``src`` directory holding
``termshade``), so two versions are measured in one run. Prints medians of
the CPU and wall time (CPU time is steadier on a shared machine).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHILD = "--child"


def child() -> None:
    os.environ["TERMSHADE_KERNELS"] = "numba"
    import numpy as np

    import termshade
    from termshade import lighting, pipeline

    scene = termshade.make_scene("teapot")
    pipeline.visibility(scene, 64, 48)  # raster and geometry kernels: not timed
    shade = _timed(lambda: termshade.render(scene, 64, 48))
    again = _timed(lambda: termshade.render(scene, 64, 48))
    a = lighting.LightArrays(
        np.array([1]),
        np.array([[0.0, 0.0, 1.0]]),
        np.ones((1, 3)),
        np.zeros(3),
        False,
        np.zeros(3),
        np.array([0.0, 0.0, 1.0]),
        True,
        lighting.SPEC_PHONG,
    )
    illuminate = _timed(lambda: lighting.illuminate([0, 0, 0], [0, 0, 1], [1, 1, 1], 0.5, 10.0, a))
    print(json.dumps({"shade": [x - y for x, y in zip(shade, again)], "illuminate": illuminate}))


def _timed(job) -> tuple[float, float]:
    """Wall and CPU seconds of ``job()`` (the compiler runs on this thread: CPU time is
    the steadier figure on a shared machine)."""
    w, c = time.perf_counter(), time.process_time()
    job()
    return time.perf_counter() - w, time.process_time() - c


COLD = ("lighting.", "shading.")  # cache files of the kernels measured


def run_once(src: str | None, template: Path) -> dict[str, float]:
    """One measured process; ``template`` is the cache of a full compile (made at once
    when empty)."""
    if not any(template.iterdir()):
        _child(src, template)
    with tempfile.TemporaryDirectory(prefix="termshade-compile-") as cache:
        shutil.copytree(
            template,
            cache,
            dirs_exist_ok=True,
            ignore=lambda _, names: [n for n in names if n.startswith(COLD)],
        )
        return _child(src, Path(cache))


def _child(src: str | None, cache: Path) -> dict[str, float]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "TERMSHADE_COMPILE": "0"}
    if src:
        env["PYTHONPATH"] = src
    r = subprocess.run(
        [sys.executable, __file__, CHILD],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
        check=True,
    )
    return json.loads(r.stdout.strip().splitlines()[-1])


def main() -> None:
    if CHILD in sys.argv:
        child()
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument(
        "--src",
        action="append",
        default=[],
        help="a src directory to measure (repeatable; default: the installed one)",
    )
    args = ap.parse_args()
    sources = args.src or [None]
    runs: dict[str | None, list[dict[str, float]]] = {s: [] for s in sources}
    with tempfile.TemporaryDirectory(prefix="termshade-compile-all-") as root:
        templates = {s: Path(root) / str(k) for k, s in enumerate(sources)}
        for path in templates.values():
            path.mkdir()
        for _ in range(args.repeat):
            for src in sources:  # alternating: the versions share the machine's state
                runs[src].append(run_once(src, templates[src]))
    for src in sources:
        line = [f"{src or 'installed'}:"]
        for name, label in (("shade", "shade"), ("illuminate", "light_terms")):
            wall = statistics.median(r[name][0] for r in runs[src])
            cpu = [r[name][1] for r in runs[src]]
            line.append(
                f"{label} cpu {statistics.median(cpu):6.2f} s "
                f"({', '.join(f'{c:.2f}' for c in cpu)}), wall {wall:6.2f} s"
            )
        print("   ".join(line) + f"   (medians of {args.repeat})")


if __name__ == "__main__":
    main()
