"""The command line: ``termshade [render|view] ...``.

User errors print one line, ``termshade: error: FILE:LINE: what is wrong``,
and exit with status 2; a closed output pipe ends quietly.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
from dataclasses import replace
from typing import Sequence

from termshade.errors import TermshadeError, UsageError
from termshade.scene import MODES, SHADINGS, SPECULAR_MODELS, Light, Scene

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors raised as :class:`UsageError`."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


def _triple(text: str) -> tuple[float, float, float]:
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(abs(v) < float("inf") for v in values):
        raise argparse.ArgumentTypeError(f"expected X,Y,Z (three numbers), got '{text}'")
    return values  # type: ignore[return-value]


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not abs(value) < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number, got '{text}'")
    return value


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(p) for p in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 640x480, got '{text}'") from None
    if not (0 < w <= 16384 and 0 < h <= 16384):
        raise argparse.ArgumentTypeError(f"size {text}: width and height must be 1 to 16384")
    return w, h


def _positive(kind: type) -> object:
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
        if not value > 0 or value == float("inf"):
            raise argparse.ArgumentTypeError(f"must be positive, got '{text}'")
        return value
    parse.__name__ = kind.__name__
    return parse


def _add_scene_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("model", nargs="?", help="mesh file or built-in: cube, prism, sphere, "
                   "torus, teapot, tux, triangle (default: the scene's, else teapot)")
    p.add_argument("--scene", metavar="FILE", help="TOML scene file (options override it; "
                   "its keys: docs/spec/scene.md)")
    p.add_argument("--mode", choices=MODES, help="wire, cull, fill or shade")
    p.add_argument("--shading", choices=SHADINGS, help="flat, gouraud or phong")
    p.add_argument("--specular", "--specular-model", dest="specular_model",
                   choices=SPECULAR_MODELS, help="phong (r.v), blinn (n.h) or none")
    light = p.add_mutually_exclusive_group()
    light.add_argument("--light", type=_triple, metavar="X,Y,Z", help="one point light here")
    light.add_argument("--light-dir", type=_triple, metavar="X,Y,Z",
                       help="one directional light travelling along this direction")
    p.add_argument("--exponent", type=float, metavar="F", help="specular exponent f")
    p.add_argument("--crease", type=float, metavar="DEG", help="crease angle for normals")
    p.add_argument("--sides", type=int, metavar="N", help="sides of the built-in prism")
    p.add_argument("--no-cull", action="store_true", help="draw back faces in fill/shade")
    p.add_argument("--time", type=_finite, default=0.0, metavar="S",
                   help="animation time in seconds (orbiting lights move)")


def _add_render(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="render one frame to the terminal or a file")
    _add_scene_options(p)
    p.add_argument("-o", "--output", metavar="OUT", help=".png, .npy, .txt or .ans (default: "
                   "the terminal)")
    p.add_argument("--size", type=_size, metavar="WxH", help="pixel size of image outputs")
    p.add_argument("--cols", type=_positive(int), help="text width in cells")
    p.add_argument("--rows", type=_positive(int), help="text height in cells")
    p.add_argument("--cell-aspect", type=_positive(float), default=2.0, metavar="R",
                   help="cell height / width (default 2.0)")
    p.add_argument("--ramp", choices=("short", "long"), default="short",
                   help="character ramp for text: 10 steps or about 70")
    p.add_argument("--show", action="append", choices=("normals", "light", "depth",
                                                        "normal-colors"),
                   help="see inside the pipeline: normals as lines, the light as a marker, "
                   "the depth buffer, normals as colours (repeatable)")
    _add_terminal_options(p)


def _overlay(frame, scene: Scene, args: argparse.Namespace):
    """``frame`` with the ``--show`` overlays drawn on it (termshade.overlays)."""
    if not getattr(args, "show", None):
        return frame
    from termshade.overlays import apply

    return apply(frame, scene, args.show, time=args.time)


def _add_terminal_options(p: argparse.ArgumentParser) -> None:
    """Glyph set and colour options of terminal output (render and view)."""
    p.add_argument("--glyphs", choices=("ascii", "half", "braille"),
                   help="ascii: one pixel per cell; half: two per cell (upper half "
                   "block); braille: 2x4 dots (default: half with colour, else ascii)")
    p.add_argument("--color", choices=("auto", "always", "never"), default="auto",
                   help="colour escape codes (auto: NO_COLOR, FORCE_COLOR, TERM, a tty)")
    p.add_argument("--color-depth", choices=("16", "256", "truecolor"), default=None,
                   help="colour depth (default: from COLORTERM and TERM)")


def _add_view(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("view", help="the interactive full-screen viewer (the default)")
    _add_scene_options(p)
    p.add_argument("--cell-aspect", type=_positive(float), default=2.0, metavar="R",
                   help="cell height / width (default 2.0)")
    p.add_argument("--ramp", choices=("short", "long"), default="short",
                   help="character ramp of the ascii glyphs: 10 steps or about 70")
    p.add_argument("--fps", type=_positive(float), default=60.0,
                   help="frame rate limit (default 60)")
    p.add_argument("--tolerance", type=int, default=None, metavar="N", choices=range(0, 33),
                   help="truecolor: leave a cell as it is on screen while its colour is "
                   "within N of 255 levels per channel (default 1; 0 = exact)")
    _add_terminal_options(p)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="termshade", description="Render 3D models in the terminal with "
                     "ambient, Lambert, Phong and Blinn lighting; flat, Gouraud or Phong shading.",
                     epilog="What is computed: docs/spec/shading.md; scene files: "
                     "docs/spec/scene.md (in the termshade repository).")
    from termshade import __version__

    parser.add_argument("--version", action="version", version=f"termshade {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser)
    _add_render(sub)
    _add_view(sub)
    from termshade import cli, teach_cli

    teach_cli.add_commands(sub, cli)  # compare, explain, record
    return parser


def scene_from_args(args: argparse.Namespace) -> Scene:
    """The scene the options describe, with its mesh loaded."""
    from termshade.api import with_mesh
    from termshade.scenefile import read_scene_file

    scene = read_scene_file(args.scene) if args.scene else Scene()
    model = scene.model
    if args.model:
        model = replace(model, source=args.model)
    if args.crease is not None:
        if not 0 <= args.crease <= 180:
            raise UsageError(f"--crease: {args.crease} is out of range [0, 180]")
        model = replace(model, crease_angle=args.crease)
    if args.sides is not None:
        if not 3 <= args.sides <= 4096:
            raise UsageError(f"--sides: {args.sides} is out of range [3, 4096]")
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
        if not 0 <= args.exponent <= 1e6:
            raise UsageError(f"--exponent: {args.exponent} is out of range [0, 1000000]")
        material = replace(material, exponent=args.exponent)
    scene = replace(scene, model=model, settings=rs, lights=lights, material=material)
    return with_mesh(scene)


def _text_size(args: argparse.Namespace, stream) -> tuple[int, int]:
    """(cols, rows): the options, else the terminal's size, else 80 x 24."""
    cols, rows = 80, 24
    if stream.isatty():
        size = shutil.get_terminal_size((80, 25))
        cols, rows = size.columns, max(size.lines - 1, 1)  # keep the prompt line
    return args.cols or cols, args.rows or rows


RENDER_OUTPUTS = (".png", ".npy", ".txt", ".ans")


def _check_output_format(path: str) -> None:
    """Refuse an unknown ``-o`` suffix before any work is done."""
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in RENDER_OUTPUTS:
        shown = f"'{suffix}'" if suffix else "(none)"
        raise UsageError(f"unknown output format {shown} (known: {', '.join(RENDER_OUTPUTS)})",
                         path)


def cmd_render(args: argparse.Namespace) -> int:
    import termshade.api

    if args.output:
        _check_output_format(args.output)
    scene = scene_from_args(args)
    _print_warnings(scene)
    small_args = argparse.Namespace(**{**vars(args), "cols": 4, "rows": 2, "size": (4, 2),
                                       "rehearsal": True})
    rehearsal = termshade.api.rehearsal(lambda small: _render_output(small, small_args), scene)
    out = _render_output(scene, args)
    if rehearsal is not None:
        rehearsal.join()
    if isinstance(out, bytes) and not args.output:
        sys.stdout.flush()
        sys.stdout.buffer.write(out)
        sys.stdout.buffer.flush()
    elif isinstance(out, bytes):
        from termshade.output.files import atomic_write

        atomic_write(args.output, out)
    else:
        termshade.api.save(out, args.output, ramp=args.ramp)
    return 0


def _render_output(scene: Scene, args: argparse.Namespace):
    """What ``args`` ask for: a Frame for an image or text file, else terminal bytes
    (for ``.ans`` or standard output)."""
    import termshade
    from termshade.lines import terminal_spacing

    if args.output and not args.output.lower().endswith(".ans"):
        width, height = args.size or (scene.width, scene.height)
        if os.path.splitext(args.output)[1].lower() == ".txt":
            cols = args.cols or 80
            frame = termshade.render(scene, cols, args.rows or 24, time=args.time,
                                     pixel_aspect=args.cell_aspect,
                                     line_spacing=terminal_spacing(cols, cols))
        else:
            frame = termshade.render(scene, width, height, time=args.time)
        _note_thinned(frame, scene, args)
        return _overlay(frame, scene, args)
    isatty = bool(args.output) or sys.stdout.isatty()
    return _terminal_bytes(scene, args, isatty=isatty)


def _note_thinned(frame, scene: Scene, args: argparse.Namespace) -> None:
    """Say on stderr when a line mode drew a lattice instead of every edge."""
    if frame.lines is not None and not getattr(args, "rehearsal", False):
        drawn, total = frame.lines
        print(f"termshade: note: {scene.settings.mode}: the mesh is denser than the frame; "
              f"drew a coarser lattice of {drawn:,} lines and the outline "
              f"(of {total:,} edges)", file=sys.stderr)


def _terminal_bytes(scene: Scene, args: argparse.Namespace, isatty: bool) -> bytes:
    """One frame as a terminal shows it: colour and glyphs by the options and
    the environment, plain text when there is no colour; ends with a newline.

    The picture is as wide as the terminal (or ``--cols``); unless ``--rows``
    is given, a framed camera's picture has only the rows it needs (the
    model's projected height plus the margin), at most the terminal's height.
    """
    import termshade
    from termshade.framing import fitted_height
    from termshade.output.ansi import encode_lines, encode_text
    from termshade.lines import terminal_spacing
    from termshade.output.cells import cells_for, line_glyphs, pixel_grid
    from termshade.output.color import decide_color
    from termshade.output.text import RAMPS

    choice = decide_color(args.color, args.color_depth, os.environ, isatty)
    glyphs = line_glyphs(args.glyphs or ("half" if choice.depth else "ascii"),
                         scene.settings.mode)
    cols, rows = _text_size(args, sys.stdout)
    w, h, aspect = pixel_grid(glyphs, cols, rows, args.cell_aspect)
    if not args.rows:  # only the rows the framed picture needs, as far as the terminal has
        h = fitted_height(scene, w, h, aspect, step=h // rows)
    frame = _overlay(termshade.render(scene, w, h, time=args.time, pixel_aspect=aspect,
                                      line_spacing=terminal_spacing(w, cols)), scene, args)
    _note_thinned(frame, scene, args)
    use_color = choice.depth > 0
    cells = cells_for(glyphs, frame.color, frame.mask, use_color, RAMPS[args.ramp])
    if use_color:
        return encode_lines(cells, choice.depth) + b"\n"
    return (encode_text(cells) + "\n").encode("utf-8")


def cmd_view(args: argparse.Namespace) -> int:
    from termshade.output.text import RAMPS
    from termshade.terminal import require_tty
    from termshade.viewer import DEFAULT_TOLERANCE, run_viewer

    require_tty(sys.stdin.fileno(), sys.stdout.fileno())
    scene = scene_from_args(args)
    _print_warnings(scene)
    tolerance = DEFAULT_TOLERANCE if args.tolerance is None else args.tolerance
    return run_viewer(scene, glyphs=args.glyphs, color=args.color, depth=args.color_depth,
                      ramp=RAMPS[args.ramp], cell_aspect=args.cell_aspect, fps=args.fps,
                      tolerance=tolerance, time=args.time)


def _print_warnings(scene: Scene) -> None:
    for w in scene.warnings:  # the scene file's
        print(f"termshade: warning: {w}", file=sys.stderr)
    if scene.mesh is not None:
        for w in scene.mesh.warnings:
            print(f"termshade: warning: {w}", file=sys.stderr)


#: Options whose value is a comma list that may start with a minus sign.
_VECTOR_OPTIONS = ("--light", "--light-dir")
_NUMBER_LIST = re.compile(r"^-[0-9.]")


def _join_negative_values(argv: list[str]) -> list[str]:
    """``--light -5,3,-1`` as ``--light=-5,3,-1`` (also for an abbreviation such as
    ``--light-d``): argparse takes a value starting with '-' that is not a plain
    number for an option and refuses it."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        option = [o for o in _VECTOR_OPTIONS if o == argv[i]] or \
            [o for o in _VECTOR_OPTIONS if len(argv[i]) > 3 and o.startswith(argv[i])]
        if len(option) == 1 and i + 1 < len(argv) and _NUMBER_LIST.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def run(argv: Sequence[str]) -> int:
    argv = _join_negative_values(list(argv))
    parser = build_parser()
    commands = _subcommands(parser)
    if not argv or (argv[0] not in commands and argv[0] not in ("-h", "--help", "--version")):
        # `termshade`, `termshade MODEL`, `termshade --glyphs ascii`: the viewer
        argv = ["view", *argv]
    args = parser.parse_args(argv)
    _announce_first_compile(args.command)
    if args.command == "render":
        return cmd_render(args)
    if args.command == "view":
        return cmd_view(args)
    if getattr(args, "run", None) is not None:  # compare, explain, record (teach_cli)
        return args.run(args)
    parser.print_help()
    return EXIT_USAGE


def _announce_first_compile(command: str | None) -> None:
    """On a cold cache, start compiling the numba kernels in the background and, on a
    terminal, say so (the viewer shows the progress in its status line)."""
    from termshade import warmup

    if command and warmup.start() and command != "view" and sys.stderr.isatty():
        print("termshade: first run: compiling the fast kernels in the background (about "
              "a minute); until then frames use the numpy path", file=sys.stderr, flush=True)


def _subcommands(parser: argparse.ArgumentParser) -> set[str]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return set(action.choices)
    return set()


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``termshade`` command; returns the exit status."""
    try:
        return run(sys.argv[1:] if argv is None else argv)
    except TermshadeError as exc:
        print(f"termshade: error: {exc.location_message()}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): stop quietly, and keep Python
        # from complaining when it flushes stdout at exit
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        return 130


def console_main() -> None:
    """The installed ``termshade`` command: :func:`main`, then a fast exit.

    Everything is written and closed by then (files go through a rename,
    the terminal is restored in ``finally`` blocks), so the interpreter's
    teardown, which spends ~0.15 s finalising numba and LLVM, is skipped.
    """
    status = main()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (BrokenPipeError, OSError, ValueError):
            pass
    os._exit(status)


if __name__ == "__main__":
    console_main()
