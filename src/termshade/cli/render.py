"""``termshade render``: one frame to the terminal or a file (.png, .npy, .txt, .ans,
and the escape streams of the terminal graphics protocols, .kitty, .six, .iterm).

On a terminal the frame is drawn in real pixels where the terminal has a
graphics protocol (:mod:`termshade.graphics`; ``--pixels``), else in glyphs."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from dataclasses import replace
from typing import TYPE_CHECKING

from termshade.api import keep_prepared, rehearsal
from termshade.errors import SceneError
from termshade.framing import fitted_height
from termshade.output.color import TRUECOLOR, normalize_depth
from termshade.output.files import atomic_write, is_regular
from termshade.output.kinds import PROTOCOLS, SUFFIXES
from termshade.output.present import (
    Target,
    file_kind,
    fitted_rows,
    present,
    render_for,
    still_samples,
)
from termshade.pipeline import Frame
from termshade.scene import Scene

from .asking import answer, to_terminal
from .common import color_choice, lines_target, loaded_scene, text_size, write_stdout
from .heap import frame_ahead

if TYPE_CHECKING:  # the terminal's questions: imported for a terminal only (a PNG: never)
    from termshade.graphics import Pixels

OUTPUTS = (".png", ".npy", ".txt", ".ans", *SUFFIXES)
"""The files ``-o`` writes."""


def output_kind(args: argparse.Namespace) -> str:
    """The kind of output asked for: ``--format``; else by ``-o``'s suffix; text on the
    terminal without ``-o`` or with ``-o -``; a ``.ans`` text file for a name that is
    not a regular file (``/dev/null``, a pipe) and has no known suffix."""
    if args.format:
        return (
            "lines"
            if args.format == "ans" and args.output in (None, "-") and sys.stdout.isatty()
            else args.format
        )
    if args.output in (None, "-"):
        return "lines"
    if not is_regular(args.output) and not any(args.output.lower().endswith(s) for s in OUTPUTS):
        return "ans"
    kind = file_kind(args.output, OUTPUTS)
    return SUFFIXES.get("." + kind, kind)


def terminal_pixels(args: argparse.Namespace) -> Pixels | None:
    """The pixel protocol of a frame for the terminal (:func:`.asking.to_terminal`; asked
    since the command line was read), None for a file; sets ``args.color_depth`` to
    truecolor when the terminal says it has direct colour and neither ``--color-depth``
    nor ``COLORTERM`` says a depth."""
    if not to_terminal(args):
        return None
    from termshade.graphics import asks_colour, dropped_note

    found = answer(args)
    if asks_colour(args.color_depth, args.color, os.environ) and found.rgb:
        args.color_depth = "truecolor"
    if found.dropped:
        print(dropped_note(found), file=sys.stderr)
    return found


def run(args: argparse.Namespace) -> int:
    kind = output_kind(args)
    scene = loaded_scene(args)
    pixels = terminal_pixels(args)
    if pixels is not None and pixels.protocol:
        target = pixel_target(scene, args, pixels)
    else:
        target = output_target(scene, args, kind)
    mode = scene.settings.mode
    small = replace(target, cols=4, rows=2, width=4, height=2)
    warming = rehearsal(lambda s: present(render_for(s, small), small, mode), scene)
    if target.in_cells and not args.rows:
        target = fitted_rows(scene, target)
    if pixels is not None:
        target = over_background(target, pixels, args.samples, mode)
    w, h, _ = target.pixels(mode)
    frame_ahead(w * h * target.supersampling(mode) ** 2)
    with kept_palette(target):
        frame = render_for(scene, target, args.time)
        note_frame(frame, scene)
        data = present(frame, target, mode)
    if pixels is not None and pixels.protocol:  # the prompt goes below the image
        data += b"\n"
    if warming is not None:
        warming.join()
    if args.output in (None, "-"):
        write_stdout(data)
    else:
        atomic_write(args.output, data)
    keep_prepared(scene)  # the next render of this file starts from its preparation
    return 0


def kept_palette(target: Target) -> contextlib.AbstractContextManager[object]:
    """The palette's colour pairs kept between runs (:func:`~termshade.io.tables.kept_pairs`)
    for a target in cells; nothing for one in pixels."""
    if not target.in_cells:
        return contextlib.nullcontext()
    from termshade.io.tables import kept_pairs
    from termshade.output.palette import for_depth

    return kept_pairs(for_depth(target.depth))


def output_target(scene: Scene, args: argparse.Namespace, kind: str) -> Target:
    """What ``-o`` (or its absence) asks for, sized by the options.

    Text for standard output (``lines``) and ``.ans`` is as wide as the
    terminal (or ``--cols``); its colour follows ``--color`` and the
    environment, a file counting as a terminal.
    """
    shows = tuple(args.show or ())
    if kind in ("png", "npy", *PROTOCOLS):  # a protocol's file: at its own pixel size
        width, height = args.size or (scene.width, scene.height)
        if not args.size and args.scene and 0 in (width, height):
            raise empty_image(args.scene, "width" if width == 0 else "height", kind)
        if kind in PROTOCOLS:
            return Target(kind=kind, width=width, height=height, cols=0, rows=0, shows=shows)
        return Target(kind=kind, width=width, height=height, shows=shows)
    if kind == "txt":
        return Target(
            kind="txt",
            glyphs="ramp",
            depth=0,
            cols=args.cols or 80,
            rows=args.rows or 24,
            cell_aspect=args.cell_aspect,
            ramp=args.ramp,
            shows=shows,
            samples=args.samples or 1,
        )
    cols, rows = text_size(args, sys.stdout)
    if kind == "ans":  # a file has no terminal: the depth asked for, truecolor by default
        depth = 0 if args.color == "never" else normalize_depth(args.color_depth or TRUECOLOR)
        return lines_target(args, depth, cols, rows, kind)
    choice = color_choice(args, isatty=sys.stdout.isatty())
    return lines_target(args, choice.depth, cols, rows, kind)


def pixel_target(scene: Scene, args: argparse.Namespace, pixels: Pixels) -> Target:
    """A frame in real pixels over the terminal's width (or ``--cols``) and the rows
    the framed model needs (or ``--rows``), at the terminal's cell size in pixels;
    ``--size`` sets the pixels instead."""
    cols, rows = text_size(args, sys.stdout)
    cw, ch = pixels.cell
    if args.size:
        width, height = args.size
        cols, rows = max(-(-width // cw), 1), max(-(-height // ch), 1)
    else:
        width, height = cols * cw, rows * ch
        if not args.rows:
            rows = max(fitted_height(scene, width, height, 1.0, step=ch) // ch, 1)
            height = rows * ch
        width, height = pixels.fit(width, height)
    return Target(
        kind=pixels.protocol,
        width=width,
        height=height,
        cols=cols,
        rows=rows,
        shows=tuple(args.show or ()),
        registers=pixels.registers,
    )


def over_background(target: Target, pixels: Pixels, samples: int | None, mode: str) -> Target:
    """Text for a terminal that told its background colour (OSC 11; not inside tmux,
    whose outer terminal is another): the edges fitted against that colour, and
    supersampled within :data:`~termshade.output.present.SAMPLE_BUDGET` unless
    ``--samples`` says how much."""
    from termshade.graphics import told_background

    background = told_background(pixels, os.environ)
    if target.kind != "lines" or target.depth <= 0 or background is None:
        return target
    known = replace(target, background=background)
    return replace(known, samples=samples or still_samples(known, mode))


def empty_image(scene_file: str, key: str, kind: str) -> SceneError:
    """The error of a scene file whose ``[image]`` size is 0 for an output in pixels
    (0 is allowed for cells, which size themselves), at that key's line."""
    from termshade.scenefile import line_in_file

    return SceneError(
        f"image.{key} = 0: a {kind} image needs at least 1 pixel a side (or give --size WxH)",
        scene_file,
        line_in_file(scene_file, f"image.{key}"),
    )


def note_frame(frame: Frame, scene: Scene) -> None:
    """Say on stderr when a line mode drew a lattice instead of every edge, and when
    nothing could be drawn because every face of the mesh has zero area."""
    from termshade.pipeline import known_render_mesh

    rm = None if scene.mesh is None else known_render_mesh(scene.mesh, scene.model.crease_angle)
    if rm is not None and len(rm.valid) and not rm.valid.any():
        print(
            f"termshade: warning: {scene.model.source}: every face has zero area "
            "(its corners coincide or lie on a line): nothing to draw",
            file=sys.stderr,
        )
    if frame.lines is not None:
        drawn, total = frame.lines
        print(
            f"termshade: note: {scene.settings.mode}: the mesh is denser than the frame; "
            f"drew a coarser lattice of {drawn:,} lines and the outline "
            f"(of {total:,} edges)",
            file=sys.stderr,
        )
