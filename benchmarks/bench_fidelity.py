"""Fidelity of terminal frames: termshade's glyph sets against chafa, and encode times.

For each scene and size, every glyph set's bytes (truecolor) are decoded with
pyte and painted at 12x24 pixels per cell, then compared with the scene
rendered at 2x2 samples per painted pixel (see ``benchmarks/fidelity.py``): RMSE
in 8-bit sRGB. chafa, when installed, gets the same reference as an opaque PNG
(over the painted terminal's background) and the same cells (``--symbols X -w 9``). ``--samples`` lists the
supersampling factors measured for termshade, each with the terminal's
background unknown (the default: edges over the default background) and known
(``Target.background``, as chafa's input implies). Each table's heading gives the
floor of any two-colour glyph set (:func:`fidelity.two_colour_floor`). ``--times`` also reports the
time of :func:`~termshade.output.present.to_cells` per frame for each set at
160x48 and 320x96 cells (best of 5, frame already rendered).

``--palette`` measures 256 and 16 colours instead: at several moments of the
light's orbit (``--moments``, seconds of animation time; the orbit takes 8 s),
each of ``--palette-sets`` against chafa ``--colors 256|16`` with the same
symbol class and each of ``--dither none|ordered|diffusion``, in RMSE and in
the mean OKLab distance (x 100) of each cell's mean colour
(:func:`fidelity.cell_delta_e`); chafa's best dither mode is taken for each
measure separately (at 16 colours also with and without its ``--preprocess``,
on there by default).

Run: ``.venv/bin/python benchmarks/bench_fidelity.py [--sizes 80x24,160x48]
[--scenes teapot,stanford-bunny.obj] [--samples 1,3] [--times]`` (the times on
the last scene), or ``... --palette [--moments 0,2,4,6] [--palette-sets
half,sextant]``.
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
from fidelity import (  # noqa: E402
    TERMINAL_BG,
    cell_delta_e,
    chafa_bytes,
    paint,
    reference,
    rmse,
    termshade_bytes,
    two_colour_floor,
)
from termshade import kernels  # noqa: E402
from termshade.output.ansi import encode_full  # noqa: E402
from termshade.output.color import TRUECOLOR  # noqa: E402
from termshade.output.present import Target, render_for, to_cells  # noqa: E402

SETS = ("ramp", "ascii", "half", "quadrant", "sextant", "mosaic", "wedge", "octant", "braille")
CHAFA = {
    "ramp": None,
    "ascii": "ascii",
    "half": "hhalf",
    "quadrant": "quad",
    "sextant": "sextant",
    "mosaic": "block+sextant",
    "wedge": "block+sextant+wedge",
    "octant": None,
    "braille": "braille",
}
"""chafa 1.12's symbol class of each set (it has no octants; ``ramp``, luminance
alone without colour fitting, is the lecture's exercise and has no counterpart)."""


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


DITHERS = ("none", "ordered", "diffusion")


def palette_rows(
    scene, cols: int, rows: int, depth: int, moments: list[float], sets: list[str], k: int
) -> list[list[str]]:
    """One row per moment: for each set, termshade's RMSE / dE and chafa's best of its
    dither modes (RMSE and dE each at its own best), and whether termshade is at or
    below both."""
    out = []
    for t in moments:
        ref = reference(scene, cols, rows, time=t)
        row = [f"{t:g}"]
        for glyphs in sets:
            mine = paint(
                termshade_bytes(scene, glyphs, cols, rows, t, depth, samples=k), cols, rows
            )
            e, d = rmse(mine, ref), cell_delta_e(mine, ref, cols, rows)
            sym = CHAFA[glyphs]
            theirs = []
            # chafa preprocesses (stretches contrast and saturation) at 16 colours unless
            # told not to: both are tried there
            pre = ("on", "off") if depth <= 16 else ("off",)
            for dither in DITHERS if sym else ():
                for p in pre:
                    opts = ("--dither", dither, "--preprocess", p)
                    data = chafa_bytes(ref, sym, cols, rows, opts, colors=str(depth))
                    if data is not None:
                        pic = paint(data, cols, rows)
                        how = dither + (", preprocess" if p == "on" else "")
                        theirs.append((rmse(pic, ref), cell_delta_e(pic, ref, cols, rows), how))
            if theirs:
                ce = min(theirs)
                cd = min(theirs, key=lambda x: x[1])
                verdict = ("RMSE ok" if e <= ce[0] else "RMSE no") + (
                    ", dE ok" if d <= cd[1] else ", dE no"
                )
                row += [
                    f"{e:.2f} / {d:.2f}",
                    f"{ce[0]:.2f} ({ce[2]}) / {cd[1]:.2f} ({cd[2]})",
                    verdict,
                ]
            else:
                row += [f"{e:.2f} / {d:.2f}", "-", "-"]
        out.append(row)
    return out


def palette_tables(args) -> None:
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    moments = [float(t) for t in args.moments.split(",")]
    sets = args.palette_sets.split(",")
    k = int(args.samples.split(",")[0])
    for name in args.scenes.split(","):
        scene = scene_named(name)
        for cols, rows in sizes:
            for depth in (256, 16):
                print(
                    f"\n{Path(name).stem} {cols}x{rows}, {depth} colours, samples {k}: "
                    "RMSE (8-bit sRGB) / mean OKLab dE x 100 of the cells"
                )
                print(
                    "| time | "
                    + " | ".join(f"termshade {g} | chafa {CHAFA[g]} best | verdict" for g in sets)
                    + " |"
                )
                print("|---|" + "---|---|---|" * len(sets))
                for row in palette_rows(scene, cols, rows, depth, moments, sets, k):
                    print("| " + " | ".join(row) + " |", flush=True)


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
    p.add_argument("--palette", action="store_true", help="256 and 16 colours against chafa")
    p.add_argument("--moments", default="0,2,4,6", help="animation times (s) for --palette")
    p.add_argument("--palette-sets", default="half,sextant")
    args = p.parse_args(argv)
    if args.palette:
        palette_tables(args)
        return 0
    sizes = [tuple(int(v) for v in s.split("x")) for s in args.sizes.split(",")]
    samples = [int(k) for k in args.samples.split(",")]
    for name in args.scenes.split(","):
        scene = scene_named(name)
        for cols, rows in sizes:
            floor = two_colour_floor(reference(scene, cols, rows), cols, rows)
            print(
                f"\n{name} {cols}x{rows}, truecolor, RMSE (8-bit sRGB); any two colours a "
                f"cell, shapes free (fidelity.two_colour_floor): {floor:.2f}"
            )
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
