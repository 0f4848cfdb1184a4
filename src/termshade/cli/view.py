"""``termshade view`` (and ``termshade`` alone): the interactive viewer."""

from __future__ import annotations

import argparse
import sys

from termshade.output.present import RAMPS
from termshade.terminal import require_tty
from termshade.viewer import DEFAULT_TOLERANCE, run_viewer

from .asking import answer
from .common import loaded_scene


def descriptor(stream: object) -> int:
    """The file descriptor of a standard stream; -1 (not a terminal) when it has none."""
    try:
        return int(stream.fileno())  # type: ignore[attr-defined]
    except (AttributeError, OSError, ValueError):
        return -1


def run(args: argparse.Namespace) -> int:
    # a mistyped model was told before the terminal was asked (asking.view_question)
    require_tty(descriptor(sys.stdin), descriptor(sys.stdout))
    scene = loaded_scene(args)
    found = answer(args)  # asked since the command line was read (.asking)
    if found.dropped:  # on the screen the viewer leaves, read when it ends
        from termshade.graphics import dropped_note

        print(dropped_note(found), file=sys.stderr)
    tolerance = DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    return run_viewer(
        scene,
        glyphs=args.glyphs,
        color=args.color,
        depth=args.color_depth,
        ramp=RAMPS[args.ramp],
        cell_aspect=args.cell_aspect,
        fps=args.fps,
        tolerance=tolerance,
        time=args.time,
        pixels=args.pixels,
        found=found,
    )
