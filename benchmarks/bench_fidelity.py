"""Fidelity of terminal frames: termshade's glyph sets against chafa, and encode times.

For each scene and size, every glyph set's bytes (truecolor) are decoded with
pyte and painted at 12x24 pixels per cell, then compared with the scene
rendered at 2x2 samples per painted pixel (see ``benchmarks/fidelity.py``): RMSE
in 8-bit sRGB. chafa, when installed, gets the same reference as an opaque PNG
(over the painted terminal's background) and the same cells (``--symbols X -w 9``). ``--samples`` lists the
supersampling factors measured for termshade, each with the terminal's
background unknown (the default: edges over the default background) and known
(``Target.background``, as chafa's input implies). ``--times`` also reports the
time of :func:`~termshade.output.present.to_cells` per frame for each set at
160x48 and 320x96 cells (best of 5, frame already rendered).

Run: ``.venv/bin/python benchmarks/bench_fidelity.py [--sizes 80x24,160x48]
[--scenes teapot,stanford-bunny.obj] [--samples 1,3] [--times]`` (the times on
the last scene).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
try:
    import termshade  # noqa: F401
except ImportError:  # running from a checkout without installing
    sys.path.insert(0, str(HERE.parent / "src"))

import termshade  # noqa: E402
from fidelity import TERMINAL_BG, chafa_bytes, paint, reference, rmse, termshade_bytes  # noqa: E402
from termshade import kernels  # noqa: E402
from termshade.output.ansi import encode_full  # noqa: E402
from termshade.output.color import TRUECOLOR  # noqa: E402
from termshade.output.present import Target, render_for, to_cells  # noqa: E402

SETS = ("ramp", "half", "quadrant", "sextant", "octant", "braille")
CHAFA = {
    "ramp": "ascii",
    "half": "half",
    "quadrant": "quad",
    "sextant": "sextant",
    "octant": None,
    "braille": "braille",
}
"""chafa 1.12's symbol class of each set (it has no octants)."""


def scene_named(name: str):
    """A built-in model or a mesh file, in its default scene."""
    return termshade.make_scene(name)


def fidelity_rows(scene, cols: int, rows: int, samples: list[int]) -> list[list[str]]:
    ref = reference(scene, cols, rows)
    out = []
    for glyphs in SETS:
        row = [glyphs]
        for k in samples:
            for bg in (None, TERMINAL_BG):
                data = termshade_bytes(scene, glyphs, cols, rows, samples=k, background=bg)
                row.append(f"{rmse(paint(data, cols, rows), ref):.2f}")
        sym = CHAFA[glyphs]
        data = chafa_bytes(ref, sym, cols, rows) if sym else None
        row.append(f"{rmse(paint(data, cols, rows), ref):.2f}" if data is not None else "-")
        out.append(row)
    return out


def encode_times(scene, sizes: list[tuple[int, int]]) -> None:
    print(
        "\nto_cells + encode_full per frame (ms, best of 5; the frame rendered once, "
        "samples=1), numba / numpy twins"
    )
    print("| glyphs | " + " | ".join(f"{c}x{r}" for c, r in sizes) + " |")
    print("|---|" + "---|" * len(sizes))
    for glyphs in SETS:
        cells = []
        for cols, rows in sizes:
            target = Target(kind="screen", glyphs=glyphs, cols=cols, rows=rows, samples=1)
            frame = render_for(scene, target)
            shown = []
            for choice in ("numba", "plain"):
                with kernels.forced(choice):

                    def job():
                        encode_full(to_cells(frame, target), TRUECOLOR)

                    job()
                    shown.append(f"{min(_timed(job) for _ in range(5)) * 1000:.1f}")
            cells.append(" / ".join(shown))
        print(f"| {glyphs} | " + " | ".join(cells) + " |")


def _timed(job) -> float:
    t0 = time.perf_counter()
    job()
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sizes", default="80x24,160x48")
    p.add_argument(
        "--scenes", default="teapot", help="built-in models or mesh files, comma separated"
    )
    p.add_argument("--samples", default="1,3")
    p.add_argument("--times", action="store_true")
    args = p.parse_args(argv)
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    samples = [int(k) for k in args.samples.split(",")]
    for name in args.scenes.split(","):
        scene = scene_named(name)
        for cols, rows in sizes:
            print(f"\n{name} {cols}x{rows}, truecolor, RMSE (8-bit sRGB)")
            print(
                "| glyphs | "
                + " | ".join(f"termshade k={k}{bg}" for k in samples for bg in ("", ", bg known"))
                + " | chafa -w 9 |"
            )
            print("|---|" + "---|" * (2 * len(samples) + 1))
            for row in fidelity_rows(scene, cols, rows, samples):
                print("| " + " | ".join(row) + " |", flush=True)
    if args.times:
        encode_times(scene_named(args.scenes.split(",")[-1]), [(160, 48), (320, 96)])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
