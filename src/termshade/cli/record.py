"""``termshade record``: the light's orbit to a GIF, a PNG sequence, a .cast or .txt."""

from __future__ import annotations

import argparse

from termshade.output.color import normalize_depth
from termshade.output.files import is_regular
from termshade.output.present import file_kind
from termshade.record import SUFFIXES, record

from .common import loaded_scene


def recording_kind(args: argparse.Namespace) -> str | None:
    """``--format``; else for ``-`` (standard output) and a name that is not a regular
    file and has no known suffix (``/dev/null``, a pipe) a GIF; else None (the suffix)."""
    if args.format:
        return str(args.format)
    path = args.output
    if path == "-" or (not is_regular(path) and not path.lower().endswith(SUFFIXES)):
        return "gif"
    file_kind(path, SUFFIXES)  # an unknown suffix is an error before anything is rendered
    return None


def run(args: argparse.Namespace) -> int:
    kind = recording_kind(args)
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
        kind=kind,
    )
    return 0
