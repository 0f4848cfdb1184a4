"""``termshade compare``: shading models side by side (a PNG, the viewer, or text)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace

from termshade import compare
from termshade.output.files import atomic_write, is_regular
from termshade.output.present import RAMPS, file_kind, present_cells
from termshade.scene import Scene
from termshade.viewer import run_viewer

from .common import color_choice, lines_target, loaded_scene, text_size, write_stdout


def given(args: argparse.Namespace, *names: str) -> bool:
    """Whether any of the options ``names`` was given."""
    return any(getattr(args, n, None) not in (None, False) for n in names)


def compare_scene(args: argparse.Namespace) -> Scene:
    """The options' scene; the prism's teaching defaults when no light, exponent or
    scene file is given (:func:`termshade.compare.teaching_defaults`)."""
    scene = loaded_scene(args)
    if scene.model.source == "prism" and not given(args, "scene", "light", "light_dir", "exponent"):
        scene = compare.teaching_defaults(scene)
    return scene


def run(args: argparse.Namespace) -> int:
    if args.output and args.output != "-" and is_regular(args.output):
        file_kind(args.output, (".png",))  # a stream ('-', /dev/null, a pipe) gets a PNG too
    scene = compare_scene(args)
    if args.output:
        w, h = args.size or (320, 280)
        data = compare.compare_png(scene, args.what, w, h, time=args.time)
        if args.output == "-":
            write_stdout(data)
        else:
            atomic_write(args.output, data)
        return 0
    isatty = sys.stdout.isatty()
    choice = color_choice(args, isatty)
    if isatty and sys.stdin.isatty() and choice.escapes:
        return run_viewer(
            scene,
            glyphs=args.glyphs,
            color=args.color,
            depth=args.color_depth,
            ramp=RAMPS[args.ramp],
            cell_aspect=args.cell_aspect,
            fps=args.fps,
            time=args.time,
            pixels=args.pixels,
            compare=args.what,
        )
    cols, rows = text_size(args, sys.stdout)
    target = lines_target(args, choice.depth, cols, rows)
    if not args.rows:  # the labels' rows and the rows the panels need, as render prints
        target = replace(target, rows=compare.panel_layout(scene, args.what, target).height)
    cells = compare.compare_cells(scene, args.what, target, time=args.time)
    write_stdout(present_cells(cells, target))
    return 0
