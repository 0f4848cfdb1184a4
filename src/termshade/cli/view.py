"""``termshade view`` (and ``termshade`` alone): the interactive viewer."""

from __future__ import annotations

import argparse
import sys

from termshade.output.present import RAMPS
from termshade.terminal import require_tty
from termshade.viewer import DEFAULT_TOLERANCE, run_viewer

from .common import loaded_scene


def run(args: argparse.Namespace) -> int:
    require_tty(sys.stdin.fileno(), sys.stdout.fileno())
    scene = loaded_scene(args)
    tolerance = DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    return run_viewer(scene, glyphs=args.glyphs, color=args.color, depth=args.color_depth,
                      ramp=RAMPS[args.ramp], cell_aspect=args.cell_aspect, fps=args.fps,
                      tolerance=tolerance, time=args.time)
