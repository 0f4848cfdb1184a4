"""``termshade record``: the light's orbit to a GIF, a PNG sequence, a .cast or .txt."""

from __future__ import annotations

import argparse

from termshade.output.color import normalize_depth
from termshade.record import record

from .common import loaded_scene


def run(args: argparse.Namespace) -> int:
    scene = loaded_scene(args)
    depth = 0 if args.color == "never" else normalize_depth(args.color_depth)
    record(
        scene,
        args.output,
        frames=args.frames,
        seconds=args.seconds,
        size=args.size or (320, 240),
        cols=args.cols,
        rows=args.rows,
        glyphs=args.glyphs,
        depth=depth,
        ramp=args.ramp,
        cell_aspect=args.cell_aspect,
        shows=args.show or (),
    )
    return 0
