"""The teaching subcommands: ``compare``, ``explain`` and ``record``.

:func:`add_commands` adds them to the ``termshade`` parser (with the shared
scene options of :mod:`termshade.cli`); each sets ``args.run``.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

from termshade.errors import UsageError


def _pixel(text: str) -> tuple[int, int]:
    try:
        x, y = (int(p) for p in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y (two whole numbers), got '{text}'") \
            from None
    return x, y


def add_commands(sub, cli) -> None:
    """Add compare, explain and record to the subparsers ``sub``."""
    p = sub.add_parser("compare", help="shading models side by side, the light orbiting")
    cli._add_scene_options(p)
    p.add_argument("--what", choices=("shading", "specular", "terms"), default="shading",
                   help="shading: flat | Gouraud | Phong (default); specular: Phong r.v | "
                   "Blinn n.h; terms: ambient | diffuse | specular | sum")
    p.add_argument("-o", "--output", metavar="OUT.png", help="write the panels to a PNG")
    p.add_argument("--size", type=cli._size, metavar="WxH",
                   help="pixel size of one panel in the PNG (default 320x280)")
    p.add_argument("--cols", type=cli._positive(int), help="text width in cells")
    p.add_argument("--rows", type=cli._positive(int), help="text height in cells")
    p.add_argument("--cell-aspect", type=cli._positive(float), default=2.0, metavar="R",
                   help="cell height / width (default 2.0)")
    p.add_argument("--ramp", choices=("short", "long"), default="short",
                   help="character ramp for text")
    p.add_argument("--fps", type=cli._positive(float), default=30.0,
                   help="frame rate limit of the animation (default 30)")
    cli._add_terminal_options(p)
    p.set_defaults(run=cmd_compare)

    p = sub.add_parser("explain", help="the lecture's computation for one face or pixel, "
                       "with its numbers")
    cli._add_scene_options(p)
    where = p.add_mutually_exclusive_group()
    where.add_argument("--face", type=int, metavar="N", help="triangle N, evaluated at its "
                       "centroid")
    where.add_argument("--pixel", type=_pixel, metavar="X,Y", help="pixel X,Y of the image "
                       "rendered at --size, with the shading model in use (default: the "
                       "centre pixel)")
    p.add_argument("--size", type=cli._size, metavar="WxH",
                   help="image size for --pixel (default: the scene's, 640x480)")
    p.set_defaults(run=cmd_explain)

    p = sub.add_parser("record", help="the light's orbit to a GIF, PNG sequence, "
                       "asciinema .cast or .txt")
    cli._add_scene_options(p)
    p.add_argument("-o", "--output", metavar="FILE", required=True,
                   help=".gif, .png (a sequence NAME_000.png ...), .cast or .txt")
    p.add_argument("--frames", type=cli._positive(int), default=48,
                   help="number of frames (default 48)")
    p.add_argument("--seconds", type=cli._positive(float), metavar="S",
                   help="record S seconds instead of one full orbit")
    p.add_argument("--size", type=cli._size, metavar="WxH",
                   help="pixel size of .gif and .png frames (default 320x240)")
    p.add_argument("--cols", type=cli._positive(int), default=80,
                   help="width in cells of .cast and .txt (default 80)")
    p.add_argument("--rows", type=cli._positive(int), default=24,
                   help="height in cells of .cast and .txt (default 24)")
    p.add_argument("--cell-aspect", type=cli._positive(float), default=2.0, metavar="R",
                   help="cell height / width (default 2.0)")
    p.add_argument("--ramp", choices=("short", "long"), default="short",
                   help="character ramp for ascii glyphs and .txt")
    p.add_argument("--glyphs", choices=("ascii", "half", "braille"),
                   help=".cast glyphs (default: half, ascii without colour)")
    p.add_argument("--color", choices=("always", "never"), default="always",
                   help=".cast colour (default always)")
    p.add_argument("--color-depth", choices=("16", "256", "truecolor"), default="truecolor",
                   help=".cast colour depth (default truecolor)")
    p.add_argument("--show", action="append", choices=("normals", "light", "depth",
                                                        "normal-colors"),
                   help="draw an overlay into every frame (repeatable)")
    p.set_defaults(run=cmd_record)


def _given(args: argparse.Namespace, *names: str) -> bool:
    return any(getattr(args, n, None) not in (None, False) for n in names)


def cmd_compare(args: argparse.Namespace) -> int:
    from termshade import compare
    from termshade.cli import _print_warnings, _text_size, scene_from_args
    from termshade.output.color import decide_color
    from termshade.output.files import atomic_write
    from termshade.output.text import RAMPS

    scene = scene_from_args(args)
    _print_warnings(scene)
    if scene.model.source == "prism" and not _given(args, "scene", "light", "light_dir",
                                                    "exponent"):
        scene = compare.teaching_defaults(scene)
    if args.output:
        if not args.output.lower().endswith(".png"):
            raise UsageError("compare writes .png files", args.output)
        w, h = args.size or (320, 280)
        atomic_write(args.output, compare.compare_png(scene, args.what, w, h, time=args.time))
        return 0
    isatty = sys.stdout.isatty()
    choice = decide_color(args.color, args.color_depth, os.environ, isatty)
    glyphs = args.glyphs or ("half" if choice.depth else "ascii")
    if isatty and sys.stdin.isatty() and choice.escapes:
        return compare.animate(scene, args.what, glyphs=glyphs, depth=choice.depth,
                               ramp=RAMPS[args.ramp], cell_aspect=args.cell_aspect,
                               fps=args.fps, time0=args.time)
    from termshade.output.ansi import encode_lines, encode_text

    cols, rows = _text_size(args, sys.stdout)
    cells = compare.compare_cells(scene, args.what, cols, rows, glyphs=glyphs,
                                  use_color=choice.depth > 0, ramp=RAMPS[args.ramp],
                                  cell_aspect=args.cell_aspect, time=args.time)
    data = encode_lines(cells, choice.depth) + b"\n" if choice.depth else \
        (encode_text(cells) + "\n").encode("utf-8")
    sys.stdout.flush()
    sys.stdout.buffer.write(data)
    sys.stdout.buffer.flush()
    return 0


def explain_scene(args: argparse.Namespace):
    """The scene ``explain`` uses: the options' scene; for the built-in triangle without
    a scene file, the lecture's worked example, with --light/--light-dir on top."""
    from termshade.cli import scene_from_args
    from termshade.explain import lecture_scene

    scene = scene_from_args(args)
    if scene.model.source == "triangle" and not args.scene:
        lights = scene.lights
        scene = lecture_scene(scene)
        if args.light or args.light_dir:
            scene = replace(scene, lights=lights)
    return scene


def cmd_explain(args: argparse.Namespace) -> int:
    from termshade.cli import _print_warnings
    from termshade.explain import explain_face, explain_pixel

    scene = explain_scene(args)
    _print_warnings(scene)
    w, h = args.size or (scene.width, scene.height)
    try:
        if args.face is not None:
            text, _ = explain_face(scene, args.face, time=args.time)
        else:
            x, y = args.pixel if args.pixel else (w // 2, h // 2)
            text, _, _ = explain_pixel(scene, x, y, w, h, time=args.time)
    except IndexError as exc:
        raise UsageError(str(exc)) from None
    sys.stdout.write(text)
    sys.stdout.flush()
    return 0


def cmd_record(args: argparse.Namespace) -> int:
    from termshade.cli import _print_warnings, scene_from_args
    from termshade.output.color import normalize_depth
    from termshade.record import record

    scene = scene_from_args(args)
    _print_warnings(scene)
    depth = 0 if args.color == "never" else normalize_depth(args.color_depth)
    record(scene, args.output, frames=args.frames, seconds=args.seconds,
           size=args.size or (320, 240), cols=args.cols, rows=args.rows, glyphs=args.glyphs,
           depth=depth, ramp=args.ramp, cell_aspect=args.cell_aspect, shows=args.show or ())
    return 0
