"""What the commands share: the scene the options describe, warnings, the terminal."""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from typing import TextIO

from termshade.api import with_mesh
from termshade.errors import MeshError, SceneError, UsageError
from termshade.output.color import ColorChoice, decide_color
from termshade.output.present import Target, cell_target
from termshade.scene import Light, Scene
from termshade.scenefile import read_scene_file


def mesh_from_stdin(scene: Scene, mesh_format: str | None) -> Scene:
    """``scene`` with the mesh on standard input, read to its end (at most
    :data:`~termshade.io.stream.STREAM_LIMIT` bytes), in the format ``--mesh-format``
    names, else the one its first bytes tell (:func:`~termshade.io.stream.sniff_mesh_format`);
    errors name the file ``-``."""
    from pathlib import Path

    from termshade.io.formats import parse_mesh
    from termshade.io.stream import read_stream, sniff_mesh_format

    if _isatty(sys.stdin):
        raise UsageError("standard input is a terminal (give a mesh, e.g. < model.obj)", "-")
    data = read_stream(sys.stdin.buffer)
    if not data:
        raise UsageError("standard input is empty (give a mesh, e.g. < model.obj)", "-")
    mesh = parse_mesh(data, Path("-"), mesh_format or sniff_mesh_format(data[:4096]))
    return replace(scene, model=replace(scene.model, source="-"), mesh=mesh)


def _isatty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def scene_from_args(args: argparse.Namespace) -> Scene:
    """The scene the options describe, with its mesh loaded."""
    scene = read_scene_file(args.scene) if args.scene else Scene()
    model = scene.model
    if args.model and args.model != "-":
        model = replace(model, source=args.model)
    if args.crease is not None:  # the ranges are checked by the options' parsers
        model = replace(model, crease_angle=args.crease)
    if args.sides is not None:
        model = replace(model, sides=args.sides)
    rs = scene.settings
    for key in ("mode", "shading", "specular_model"):
        if getattr(args, key):
            rs = replace(rs, **{key: getattr(args, key)})
    if args.no_cull:
        rs = replace(rs, cull=False)
    lights = scene.lights
    if args.light:
        lights = (Light(type="point", position=args.light, orbit=False),)
    elif args.light_dir:
        if not any(args.light_dir):
            raise UsageError("--light-dir: must not be zero")
        lights = (Light(type="directional", direction=args.light_dir, orbit=False),)
    material = scene.material
    if args.exponent is not None:
        material = replace(material, exponent=args.exponent)
    scene = replace(scene, model=model, settings=rs, lights=lights, material=material)
    if args.model == "-":
        return mesh_from_stdin(scene, getattr(args, "mesh_format", None))
    try:
        return with_mesh(scene)
    except MeshError as exc:
        if args.scene and not args.model and exc.message == "no such file":
            raise missing_source(args.scene, scene.model.source) from None
        raise


def missing_source(scene_file: str, source: str) -> SceneError:
    """The error of a scene file whose ``model.source`` names no file: at that key's line,
    with where it was looked for (beside the scene file, then the current folder)."""
    from pathlib import Path

    from termshade.scenefile import line_in_file

    path = Path(scene_file)
    line = line_in_file(path, "model.source")
    places: list[str] = []
    if not Path(source).is_absolute():
        for place in (path.parent / source, Path(source)):
            if str(place.absolute()) not in places:
                places.append(str(place.absolute()))
    looked = f" (looked for {' and '.join(places)})" if places else ""
    return SceneError(f"model.source: {source}: no such file{looked}", path, line)


def print_warnings(scene: Scene) -> None:
    """The scene file's and the mesh's warnings on standard error, one line each."""
    for w in scene.warnings:
        print(f"termshade: warning: {w}", file=sys.stderr)
    if scene.mesh is not None:
        for w in scene.mesh.warnings:
            print(f"termshade: warning: {w}", file=sys.stderr)


def loaded_scene(args: argparse.Namespace) -> Scene:
    """:func:`scene_from_args`, its warnings printed."""
    scene = scene_from_args(args)
    print_warnings(scene)
    return scene


def terminal_size(stream: TextIO) -> tuple[int, int]:
    """(columns, lines) as ``shutil.get_terminal_size`` gives them (``COLUMNS`` and
    ``LINES`` first, then the terminal, else 80 x 25), without importing shutil (and
    with it bz2 and lzma)."""
    told = [_positive(os.environ.get("COLUMNS")), _positive(os.environ.get("LINES"))]
    if not all(told):
        try:
            found = tuple(os.get_terminal_size(stream.fileno()))
        except (AttributeError, ValueError, OSError):
            found = (0, 0)
        told = [t or f or d for t, f, d in zip(told, found, (80, 25), strict=True)]
    return told[0], told[1]


def _positive(text: str | None) -> int:
    """``text`` as a positive integer, else 0."""
    try:
        return max(int(text or ""), 0)
    except ValueError:
        return 0


def text_size(args: argparse.Namespace, stream: TextIO) -> tuple[int, int]:
    """(cols, rows): the options, else the terminal's size, else 80 x 24."""
    cols, rows = 80, 24
    if stream.isatty():
        size = terminal_size(stream)
        cols, rows = size[0], max(size[1] - 1, 1)  # keep the prompt line
    return args.cols or cols, args.rows or rows


def color_choice(args: argparse.Namespace, isatty: bool) -> ColorChoice:
    """Escapes and colour depth by ``--color``, ``--color-depth`` and the environment."""
    return decide_color(args.color, args.color_depth, os.environ, isatty)


def lines_target(
    args: argparse.Namespace, depth: int, cols: int, rows: int, kind: str = "lines"
) -> Target:
    """The target of text with colour (standard output or ``.ans``) by the options. On
    standard output the default glyphs follow the locale (ASCII without UTF-8, as in
    the viewer); a ``.ans`` file is UTF-8, to be shown elsewhere."""
    from termshade.output.glyphs import utf8_locale

    return cell_target(
        kind,
        depth,
        glyphs=args.glyphs,
        utf8=kind != "lines" or utf8_locale(os.environ),
        cols=cols,
        rows=rows,
        cell_aspect=args.cell_aspect,
        ramp=args.ramp,
        shows=tuple(getattr(args, "show", None) or ()),
        samples=getattr(args, "samples", None) or 1,
    )


def write_stdout(data: bytes) -> None:
    """``data`` to standard output, after whatever text is buffered there."""
    sys.stdout.flush()
    sys.stdout.buffer.write(data)
    sys.stdout.buffer.flush()
