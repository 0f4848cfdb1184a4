"""Before/after pictures of the line modes on dense meshes (issue 10, part 3).

    python benchmarks/wire_pictures.py OUT.png [--before SRC_DIR] [--scale S] [MODEL ...]

Renders each model with ``termshade render --mode wire`` and ``--mode cull`` at
160x48 cells (through :mod:`screenshot`), with this checkout and, when
``--before`` names the ``src`` directory of an older checkout, with that one too,
crops the middle of each screen and puts them in a grid: one row per model and
mode, columns before | after. ``--scale`` renders the model that much larger
(a scene file with ``[model] scale``).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

from PIL import Image

sys.path.insert(0, os.path.dirname(__file__))
from screenshot import paint, screen_of  # noqa: E402

COLS, ROWS = 160, 48


def shot(model: str, mode: str, src: str | None, scale: float, tmp: str) -> Image.Image:
    argv = [
        sys.executable,
        "-m",
        "termshade",
        "render",
        model,
        "--mode",
        mode,
        "--cols",
        str(COLS),
        "--rows",
        str(ROWS - 1),
        "--color",
        "always",
    ]
    if scale != 1.0:
        path = os.path.join(tmp, "scene.toml")
        with open(path, "w") as f:
            f.write(f"[model]\nscale = {scale}\n")
        argv += ["--scene", path]
    env = dict(os.environ)
    if src:
        env["PYTHONPATH"] = src
        if "NUMBA_CACHE_DIR" in env:  # keep the two checkouts' kernels apart
            env["NUMBA_CACHE_DIR"] += "-before"
    data = subprocess.run(argv, env=env, stdout=subprocess.PIPE, check=True).stdout
    return paint(screen_of(data, COLS, ROWS))


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("output")
    p.add_argument("models", nargs="*", default=["teapot"])
    p.add_argument("--before", help="src directory of the checkout to compare with")
    p.add_argument("--scale", type=float, default=1.0)
    p.add_argument(
        "--crop",
        default="0.0,0.0,1.0,1.0",
        help="part of the screen kept: x0,y0,x1,y1 as fractions",
    )
    args = p.parse_args()
    x0, y0, x1, y1 = (float(v) for v in args.crop.split(","))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for model in args.models:
            for mode in ("wire", "cull"):
                row = [shot(model, mode, args.before, args.scale, tmp)] if args.before else []
                row.append(shot(model, mode, None, args.scale, tmp))
                rows.append(row)
    w, h = rows[0][0].size
    box = (int(x0 * w), int(y0 * h), int(x1 * w), int(y1 * h))
    cw, ch = box[2] - box[0], box[3] - box[1]
    out = Image.new(
        "RGB", (cw * len(rows[0]) + 8 * (len(rows[0]) - 1), ch * len(rows)), (60, 60, 60)
    )
    for r, row in enumerate(rows):
        for c, img in enumerate(row):
            out.paste(img.crop(box), (c * (cw + 8), r * ch))
    out = out.resize((out.width // 2, out.height // 2), Image.LANCZOS)
    out.save(args.output, optimize=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
