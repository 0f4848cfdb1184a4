"""Make the README's pictures with termshade itself: ``python docs/make_pictures.py``.

Writes into docs/: one picture per shading model (the teapot and the
lecture's prism), the default compare of the prism at two moments of the
light's orbit, the terms compare, a hedgehog of normals, a short GIF of
the orbit, and one frame in each glyph set and in pixels (the cells painted
as a terminal shows them, by ``benchmarks/screenshot.py``). Everything goes
through the public functions the CLI uses.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

import termshade
from termshade import compare, overlays, record
from termshade.output.files import atomic_write, png_bytes
from termshade.output.present import Target, present, render_for
from termshade.output.present import rgba8 as to_rgba8

DOCS = Path(__file__).resolve().parent
GLYPHS = ("ramp", "ascii", "half", "quadrant", "sextant", "mosaic", "wedge", "octant", "braille")
"""The glyph sets of the README's row, coarse to fine (with pixels last)."""


def glyph_sets(scene, cols: int = 40, rows: int = 13, cell=(8, 16)) -> np.ndarray:
    """One frame in each glyph set of :data:`GLYPHS` as a terminal paints it, and in
    real pixels at the same size, labelled: (H, W, 3) uint8, two rows of five."""
    from PIL import Image, ImageDraw

    sys.path.insert(0, str(DOCS.parent / "benchmarks"))
    import screenshot

    panels = []
    for glyphs in GLYPHS:
        target = Target(kind="lines", glyphs=glyphs, cols=cols, rows=rows)
        data = present(render_for(scene, target), target).rstrip(b"\n")  # no scroll
        panels.append((glyphs, screenshot.paint(screenshot.screen_of(data, cols, rows), cell)))
    pixels = Target(kind="png", width=cols * cell[0], height=rows * cell[1])
    frame = render_for(scene, pixels)
    rgba = to_rgba8(frame.color, frame.mask)
    bg = np.array(screenshot.DEFAULT_BG, np.float64)
    alpha = rgba[..., 3:] / 255.0
    rgb = (rgba[..., :3] * alpha + bg * (1 - alpha) + 0.5).astype(np.uint8)
    panels.append(("pixels (kitty, sixel, iTerm2)", Image.fromarray(rgb)))
    w, h = cols * cell[0], rows * cell[1]
    label, gap = 18, 6
    out = Image.new("RGB", (5 * w + 4 * gap, 2 * (h + label) + gap), (60, 60, 60))
    draw = ImageDraw.Draw(out)
    for i, (name, img) in enumerate(panels):
        x, y = (i % 5) * (w + gap), (i // 5) * (h + label + gap)
        draw.text((x + 4, y + 3), name, fill=(230, 230, 230))
        out.paste(img, (x, y + label))
    return np.asarray(out)


def opaque_png(frame) -> bytes:
    rgba = to_rgba8(frame.color, frame.mask)
    rgba[..., 3] = 255
    return png_bytes(rgba)


def main() -> None:
    teapot = termshade.make_scene("teapot")
    for shading in ("flat", "gouraud", "phong"):
        scene = replace(teapot, settings=replace(teapot.settings, shading=shading))
        frame = termshade.render(scene, 320, 240)
        atomic_write(DOCS / f"shading_{shading}.png", opaque_png(frame))
    prism = compare.teaching_defaults(termshade.make_scene("prism"))
    atomic_write(DOCS / "compare_prism.png", compare.compare_png(prism, "shading", 240, 200))
    atomic_write(
        DOCS / "compare_prism_later.png", compare.compare_png(prism, "shading", 240, 200, time=0.7)
    )
    atomic_write(DOCS / "compare_terms.png", compare.compare_png(teapot, "terms", 200, 160))
    cube = termshade.make_scene("cube", settings={"shading": "flat"})  # as the README's command
    frame = overlays.render_with(cube, 400, 300, ["normals", "light"])
    atomic_write(DOCS / "normals_cube.png", opaque_png(frame))
    record.record(teapot, DOCS / "orbit.gif", frames=32, size=(200, 150))
    rgb = glyph_sets(teapot)
    rgba = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
    atomic_write(DOCS / "glyph_sets.png", png_bytes(rgba))
    print("\n".join(sorted(p.name for p in DOCS.glob("*.png"))) + "\norbit.gif")


if __name__ == "__main__":
    main()
