"""Make the README's pictures with termshade itself: ``python docs/make_pictures.py``.

Writes into docs/: one picture per shading model (the teapot and the
lecture's prism), the default compare of the prism at two moments of the
light's orbit, the terms compare, a hedgehog of normals and a short GIF of
the orbit. Everything goes through the public functions the CLI uses.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

import termshade
from termshade import compare, overlays, record
from termshade.output.files import atomic_write, png_bytes
from termshade.output.present import rgba8 as to_rgba8

DOCS = Path(__file__).resolve().parent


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
    cube = termshade.make_scene(
        "cube", settings={"shading": "flat"}, model={"rotate": [20.0, 35.0, 0.0]}
    )
    frame = overlays.render_with(cube, 400, 300, ["normals", "light"])
    atomic_write(DOCS / "normals_cube.png", opaque_png(frame))
    record.record(teapot, DOCS / "orbit.gif", frames=32, size=(200, 150))
    print("\n".join(sorted(p.name for p in DOCS.glob("*.png"))) + "\norbit.gif")


if __name__ == "__main__":
    main()
