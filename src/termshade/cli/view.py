"""``termshade view`` (and ``termshade`` alone): the interactive viewer."""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING

from termshade.output.present import RAMPS
from termshade.scene import Scene
from termshade.terminal import require_tty
from termshade.viewer import DEFAULT_TOLERANCE, run_viewer

if TYPE_CHECKING:
    from termshade.graphics import Pixels

from .asking import answer
from .common import loaded_scene


def descriptor(stream: object) -> int:
    """The file descriptor of a standard stream; -1 (not a terminal) when it has none."""
    try:
        return int(stream.fileno())  # type: ignore[attr-defined]
    except (AttributeError, OSError, ValueError):
        return -1


def run(args: argparse.Namespace) -> int:
    if args.model and args.model != "-":  # a mistyped model is the error to tell first
        from termshade.io import check_source

        check_source(args.model)
    require_tty(descriptor(sys.stdin), descriptor(sys.stdout))
    scene, found = scene_and_terminal(args)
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


def scene_and_terminal(args: argparse.Namespace) -> tuple[Scene, Pixels]:
    """The scene, and what the terminal can show (asked since the command line was
    read, :mod:`.asking`)."""
    scene = loaded_scene(args)
    return scene, answer(args)
