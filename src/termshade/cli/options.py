"""The command line's options: value parsers, the shared option groups, the parser.

Only the standard library and termshade's lightweight modules are imported
here, so ``termshade --help`` and ``--version`` start without numpy.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Callable, Mapping
from typing import Any

from termshade import __version__
from termshade.errors import UsageError, bound_text
from termshade.output.kinds import CHOICES
from termshade.scene import MODES, SHADINGS, SPECULAR_MODELS

COMMANDS = ("render", "view", "compare", "explain", "record")
"""The subcommands; ``termshade.cli.<name>`` runs each (``run(args) -> int``)."""

SHOWS = ("normals", "light", "depth", "normal-colors")
#: ``termshade.output.glyphs.CHOICES``, from the module of names that imports nothing
#: (``--help`` and ``--version`` start without numpy).
GLYPH_CHOICES = CHOICES
WHATS = ("shading", "specular", "terms")
MAX_CELLS = 4096
"""Largest ``--cols`` and ``--rows``."""
MAX_FRAMES = 100000
"""Largest ``record --frames``."""


def help_width(environ: Mapping[str, str] = os.environ) -> int:
    """The width argparse's formatters wrap help at: the terminal's columns less 2, as
    ``shutil.get_terminal_size`` gives them (``COLUMNS`` first, then standard output's
    terminal, else 80), without importing shutil: argparse makes a formatter for every
    option it is given, and shutil brings bz2, lzma and fnmatch (3 ms of each start)."""
    try:
        columns = int(environ.get("COLUMNS", "0"))
    except ValueError:
        columns = 0
    if columns <= 0:
        try:
            columns = os.get_terminal_size(sys.__stdout__.fileno()).columns  # type: ignore[union-attr]
        except (AttributeError, ValueError, OSError):
            columns = 0
    return (columns if columns > 0 else 80) - 2


class HelpFormatter(argparse.HelpFormatter):
    """argparse's formatter at :func:`help_width`."""

    def __init__(self, prog: str, **kwargs: Any) -> None:
        kwargs.setdefault("width", help_width())
        super().__init__(prog, **kwargs)


class RawDescriptionHelpFormatter(HelpFormatter, argparse.RawDescriptionHelpFormatter):
    """argparse's formatter that keeps the description's lines, at :func:`help_width`."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors raised as :class:`UsageError`, and formatters that
    do not import shutil (:class:`HelpFormatter`)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


# --- values ---------------------------------------------------------------------------


#: Largest magnitude of a coordinate given on the command line or in a scene file (a
#: light's position, a direction): the pipeline is tested up to here (squares and
#: differences of such numbers stay finite in float64 where it needs them).
MAX_COORD = 1e300


def triple(text: str) -> tuple[float, float, float]:
    """``X,Y,Z``: three numbers, each -1e300 to 1e300."""
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(abs(v) <= MAX_COORD for v in values):  # NaN too
        raise argparse.ArgumentTypeError(
            f"expected X,Y,Z (three numbers, each -1e300 to 1e300), got '{text}'"
        )
    return values


triple.bounds = (-MAX_COORD, MAX_COORD, False)  # type: ignore[attr-defined]


def finite(text: str) -> float:
    """A number from -1e300 to 1e300."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not abs(value) <= MAX_COORD:
        raise argparse.ArgumentTypeError(f"{text} is out of range (-1e300 to 1e300)")
    return value


finite.bounds = (-MAX_COORD, MAX_COORD, False)  # type: ignore[attr-defined]


def size(text: str) -> tuple[int, int]:
    """``WxH``, each 1 to 16384."""
    try:
        w, h = (int(p) for p in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, e.g. 640x480, got '{text}'") from None
    if not (0 < w <= 16384 and 0 < h <= 16384):
        raise argparse.ArgumentTypeError(f"size {text}: width and height must be 1 to 16384")
    return w, h


size.bounds = (1, 16384, False)  # type: ignore[attr-defined]


def ranged(kind: type, low: float, high: float, *, open_low: bool = False) -> Callable[[str], Any]:
    """A parser of values of ``kind`` (int or float) in ``[low, high]`` (``(low, high]``
    with ``open_low``); a value outside is a one-line error that names the range."""
    if open_low:
        shown = f"above {bound_text(low)}, at most {bound_text(high)}"
    else:
        shown = f"{bound_text(low)} to {bound_text(high)}"

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
        inside = (value > low if open_low else value >= low) and value <= high
        if not inside:  # NaN too
            raise argparse.ArgumentTypeError(f"{text} is out of range ({shown})")
        return value

    parse.__name__ = kind.__name__
    parse.bounds = (low, high, open_low)  # type: ignore[attr-defined]
    return parse


def positive(kind: type, high: float = 1e6) -> Callable[[str], Any]:
    """A parser of positive values of ``kind`` up to ``high``."""
    return ranged(kind, 0, high, open_low=True)


def pixel(text: str) -> tuple[int, int]:
    """``X,Y``: two whole numbers (inside the image: checked by ``explain`` at its size)."""
    try:
        x, y = (int(p) for p in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected X,Y (two whole numbers), got '{text}'"
        ) from None
    return x, y


pixel.bounds = "the image"  # type: ignore[attr-defined]


def face(text: str) -> int:
    """A triangle's index (one of the mesh's: checked by ``explain`` with the mesh)."""
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got '{text}'") from None


face.bounds = "the mesh"  # type: ignore[attr-defined]


# --- option groups --------------------------------------------------------------------


def add_scene_options(p: argparse.ArgumentParser) -> None:
    """The model and what to render: every command."""
    p.add_argument(
        "model",
        nargs="?",
        help="mesh file, '-' for standard input, or built-in: "
        "cube, prism, sphere, torus, teapot, tux, triangle (default: the scene's, "
        "else teapot)",
    )
    p.add_argument(
        "--mesh-format",
        choices=MESH_FORMATS,
        help="the format of a mesh on standard input (default: told by its first bytes)",
    )
    p.add_argument(
        "--scene",
        metavar="FILE",
        help="TOML scene file (options override it; its keys: docs/spec/scene.md)",
    )
    p.add_argument("--mode", choices=MODES, help="wire, cull, fill or shade")
    p.add_argument("--shading", choices=SHADINGS, help="flat, gouraud or phong")
    p.add_argument(
        "--specular",
        "--specular-model",
        dest="specular_model",
        choices=SPECULAR_MODELS,
        help="phong (r.v), blinn (n.h) or none",
    )
    light = p.add_mutually_exclusive_group()
    light.add_argument(
        "--light", type=triple, metavar="X,Y,Z", help="one point light here (each -1e300 to 1e300)"
    )
    light.add_argument(
        "--light-dir",
        type=triple,
        metavar="X,Y,Z",
        help="one directional light travelling along this direction (each -1e300 to 1e300, "
        "not all 0)",
    )
    p.add_argument(
        "--exponent",
        type=ranged(float, 0, 1e6),
        metavar="F",
        help="specular exponent f, 0 to 1000000 (default: the material's, 20)",
    )
    p.add_argument(
        "--crease",
        type=ranged(float, 0, 180),
        metavar="DEG",
        help="crease angle for normals, 0 to 180 degrees (default 180: smooth)",
    )
    p.add_argument(
        "--sides",
        type=ranged(int, 3, 4096),
        metavar="N",
        help="sides of the built-in prism, 3 to 4096 (default 12)",
    )
    p.add_argument("--no-cull", action="store_true", help="draw back faces in fill/shade")
    p.add_argument(
        "--time",
        type=finite,
        default=0.0,
        metavar="S",
        help="animation time in seconds, -1e300 to 1e300 (orbiting lights move; default 0)",
    )


def add_samples(p: argparse.ArgumentParser) -> None:
    """``--samples``: supersampling of terminal output."""
    p.add_argument(
        "--samples",
        type=ranged(int, 1, 4),
        default=None,
        metavar="N",
        help="text: render N x N samples per glyph sub-pixel and average them, "
        "1 to 4 (default 1; on a terminal that tells its background colour up to 3, "
        "within 120,000 pixels; 3 smooths edges, about 9x the pixels)",
    )


def add_cell_options(
    p: argparse.ArgumentParser, *, ramp_help: str = "character ramp for text: 10 steps or about 70"
) -> None:
    """The shape of terminal cells and the character ramp."""
    p.add_argument(
        "--cell-aspect",
        type=ranged(float, 0.25, 8),
        default=2.0,
        metavar="R",
        help="cell height / width, 0.25 to 8 (default 2.0)",
    )
    p.add_argument("--ramp", choices=("short", "long"), default="short", help=ramp_help)


def add_terminal_options(p: argparse.ArgumentParser) -> None:
    """Glyph set and colour of terminal output (render, view, compare)."""
    p.add_argument(
        "--glyphs",
        choices=GLYPH_CHOICES,
        help="ramp: a character by luminance, one pixel per cell; "
        "half, quadrant, sextant, octant: blocks of 1x2, 2x2, 2x3, 2x4 pixels "
        "in two fitted colours; mosaic: sextants and the block elements (eighths, "
        "quadrants); wedge: those and the diagonal wedges between the sextants' "
        "corners; ascii, braille: the character (ASCII) or dot pattern whose "
        "shape fits the cell best, in two fitted colours (default: "
        "TERMSHADE_GLYPHS, else on kitty, foot, VTE, WezTerm, Contour, Ghostty "
        "mosaic for render (sextant in 16 colours) and sextant for the viewer, half "
        "elsewhere and in tmux, "
        "ramp without colour, ascii on a terminal without a UTF-8 locale)",
    )
    p.add_argument(
        "--color",
        choices=("auto", "always", "never"),
        default="auto",
        help="colour escape codes (auto: NO_COLOR, FORCE_COLOR, TERM, a tty)",
    )
    p.add_argument(
        "--color-depth",
        choices=("16", "256", "truecolor"),
        default=None,
        help="colour depth (default: from COLORTERM and TERM)",
    )


def add_text_size(
    p: argparse.ArgumentParser, cols: int | None = None, rows: int | None = None
) -> None:
    """``--cols`` and ``--rows`` of text output."""
    say = (lambda n: f" (default {n})") if cols else (lambda n: " (default: the terminal's)")
    p.add_argument(
        "--cols",
        type=ranged(int, 1, MAX_CELLS),
        default=cols,
        help=f"text width in cells, 1 to {MAX_CELLS}" + say(cols),
    )
    p.add_argument(
        "--rows",
        type=ranged(int, 1, MAX_CELLS),
        default=rows,
        help=f"text height in cells, 1 to {MAX_CELLS}" + say(rows),
    )


PIXELS = ("auto", "kitty", "sixel", "iterm", "off")
"""``--pixels``: the terminal graphics protocols (termshade.graphics.CHOICES)."""


def add_pixels(p: argparse.ArgumentParser) -> None:
    """``--pixels``: real pixels through a terminal graphics protocol."""
    p.add_argument(
        "--pixels",
        choices=PIXELS,
        default=None,
        help="on a terminal, show real pixels: kitty graphics (kitty, Ghostty, WezTerm, "
        "Konsole), sixel (foot, xterm -ti vt340, mlterm, WezTerm, Windows Terminal) or "
        "iTerm2 images; auto asks the terminal, off draws glyphs "
        "(default: TERMSHADE_PIXELS, else auto)",
    )


def add_shows(p: argparse.ArgumentParser, help: str) -> None:
    p.add_argument("--show", action="append", choices=SHOWS, help=help)


MESH_FORMATS = ("obj", "ply", "stl", "off", "gltf", "glb")
"""``--mesh-format``: the mesh formats termshade reads."""

FORMATS = ("png", "npy", "txt", "ans", "kitty", "sixel", "iterm")
"""``render --format``: the kinds of output ``-o`` writes."""

RECORD_FORMATS = ("gif", "cast", "txt")
"""``record --format``: the recordings one stream holds (a PNG sequence is files)."""

EPILOG = """\
termshade alone (or termshade MODEL) opens the interactive viewer on the teapot (or
MODEL) with the light orbiting. Its keys: w c f s (wire, cull, fill, shade),
1 2 3 (flat, Gouraud, Phong), b (Phong/Blinn), g (glyphs), arrows and mouse
(orbit), + - (zoom), l j k space (the light), a d e (terms), v p o (compare,
explain, overlays), r (reset), h (help), q (quit). `termshade COMMAND -h` for each
command's options.

What is computed: docs/spec/shading.md; scene files: docs/spec/scene.md (in the
termshade repository)."""


# --- commands -------------------------------------------------------------------------


def _add_render(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="render one frame to the terminal or a file")
    add_scene_options(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        help=".png, .npy, .txt, .ans, or a terminal image stream: .kitty, .six, .iterm; "
        "'-' for standard output (default: the terminal)",
    )
    p.add_argument(
        "--format",
        choices=FORMATS,
        help="the output's format where its name "
        "does not say (-o -, /dev/null, a pipe); default: text as on the terminal",
    )
    p.add_argument(
        "--size",
        type=size,
        metavar="WxH",
        help="pixel size of image outputs, 1 to 16384 each (default: the scene's, 640x480)",
    )
    add_text_size(p)
    add_pixels(p)
    add_cell_options(p)
    add_shows(
        p,
        "see inside the pipeline: normals as lines, the light as a marker, "
        "the depth buffer, normals as colours (repeatable)",
    )
    add_terminal_options(p)
    add_samples(p)


def _add_view(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("view", help="the interactive full-screen viewer (the default)")
    add_scene_options(p)
    add_cell_options(p, ramp_help="character ramp of the ramp glyphs: 10 steps or about 70")
    p.add_argument(
        "--fps",
        type=positive(float, 1000),
        default=60.0,
        help="frame rate limit, up to 1000 (default 60)",
    )
    p.add_argument(
        "--tolerance",
        type=ranged(int, 0, 32),
        default=None,
        metavar="N",
        help="truecolor: leave a cell as it is on screen while its colour is "
        "within N of 255 levels per channel, 0 to 32 (default 1; 0 = exact)",
    )
    add_terminal_options(p)
    add_pixels(p)


def _add_compare(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("compare", help="shading models side by side, the light orbiting")
    add_scene_options(p)
    p.add_argument(
        "--what",
        choices=WHATS,
        default="shading",
        help="shading: flat | Gouraud | Phong (default); specular: Phong r.v | "
        "Blinn n.h; terms: ambient | diffuse | specular | sum",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="OUT.png",
        help="write the panels to a PNG ('-', /dev/null, a pipe: PNG too)",
    )
    p.add_argument(
        "--size",
        type=size,
        metavar="WxH",
        help="pixel size of one panel in the PNG, 1 to 16384 each (default 320x280)",
    )
    add_text_size(p)
    add_cell_options(p, ramp_help="character ramp for text")
    p.add_argument(
        "--fps",
        type=positive(float, 1000),
        default=30.0,
        help="frame rate limit of the animation, up to 1000 (default 30)",
    )
    add_terminal_options(p)
    add_pixels(p)
    add_samples(p)


def _add_explain(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "explain", help="the lecture's computation for one face or pixel, with its numbers"
    )
    add_scene_options(p)
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--face",
        type=face,
        metavar="N",
        help="triangle N (0 to the mesh's triangles - 1), evaluated at its centroid",
    )
    where.add_argument(
        "--pixel",
        type=pixel,
        metavar="X,Y",
        help="pixel X,Y of the image "
        "rendered at --size, with the shading model in use (default: the "
        "centre pixel)",
    )
    p.add_argument(
        "--size",
        type=size,
        metavar="WxH",
        help="image size for --pixel, 1 to 16384 each (default: the scene's, 640x480)",
    )


def _add_record(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "record", help="the light's orbit to a GIF, PNG sequence, asciinema .cast or .txt"
    )
    add_scene_options(p)
    p.add_argument(
        "-o",
        "--output",
        metavar="FILE",
        required=True,
        help=".gif, .png (a sequence NAME_000.png ...), .cast or .txt; '-' for standard output",
    )
    p.add_argument(
        "--format",
        choices=RECORD_FORMATS,
        help="the output's format where its name does not say (-o -, /dev/null, a pipe; "
        "default gif)",
    )
    p.add_argument(
        "--frames",
        type=ranged(int, 1, MAX_FRAMES),
        default=48,
        help=f"number of frames, 1 to {MAX_FRAMES} (default 48)",
    )
    p.add_argument(
        "--seconds",
        type=positive(float, 86400),
        metavar="S",
        help="record S seconds instead of one full orbit, above 0, at most 86400 (a day)",
    )
    p.add_argument(
        "--size",
        type=size,
        metavar="WxH",
        help="pixel size of .gif and .png frames, 1 to 16384 each (default 320x240)",
    )
    p.add_argument(
        "--cols",
        type=ranged(int, 1, MAX_CELLS),
        default=80,
        help=f"width in cells of .cast and .txt, 1 to {MAX_CELLS} (default 80)",
    )
    p.add_argument(
        "--rows",
        type=ranged(int, 1, MAX_CELLS),
        default=24,
        help=f"height in cells of .cast and .txt, 1 to {MAX_CELLS} (default 24)",
    )
    add_cell_options(p, ramp_help="character ramp of the ramp glyphs and .txt")
    p.add_argument(
        "--glyphs",
        choices=GLYPH_CHOICES,
        help=".cast glyphs (default: TERMSHADE_GLYPHS, else half, ramp without colour)",
    )
    p.add_argument(
        "--color",
        choices=("always", "never"),
        default="always",
        help=".cast colour (default always)",
    )
    p.add_argument(
        "--color-depth",
        choices=("16", "256", "truecolor"),
        default="truecolor",
        help=".cast colour depth (default truecolor)",
    )
    add_shows(p, "draw an overlay into every frame (repeatable)")


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``termshade`` parser with every subcommand, or with the one named ``only``
    (one of :data:`COMMANDS`: a command's own parse needs no other's parser, 10 ms of
    a start)."""
    parser = Parser(
        prog="termshade",
        description="Render 3D models in the terminal with "
        "ambient, Lambert, Phong and Blinn lighting; flat, Gouraud or Phong shading.",
        usage="termshade [MODEL] [view options]  |  termshade COMMAND ...",
        formatter_class=RawDescriptionHelpFormatter,
        epilog=EPILOG,
    )
    parser.add_argument("--version", action="version", version=f"termshade {__version__}")
    sub = parser.add_subparsers(dest="command", parser_class=Parser, prog="termshade")
    adders = dict(
        zip(
            COMMANDS, (_add_render, _add_view, _add_compare, _add_explain, _add_record), strict=True
        )
    )
    for name, add in adders.items():
        if only in (None, name):
            add(sub)
    return parser


#: Options whose value may start with a minus sign without being a plain number.
VECTOR_OPTIONS = ("--light", "--light-dir", "--size", "--pixel")
#: Options with a number as their value, which may be negative (``--time -1e3``).
NUMBER_OPTIONS = (
    "--time",
    "--exponent",
    "--crease",
    "--sides",
    "--samples",
    "--cell-aspect",
    "--cols",
    "--rows",
    "--fps",
    "--tolerance",
    "--face",
    "--frames",
    "--seconds",
)
_NUMBER_LIST = re.compile(r"^-([0-9.]|inf|nan)", re.I)


def join_negative_values(argv: list[str]) -> list[str]:
    """``--light -5,3,-1`` as ``--light=-5,3,-1``, ``--time -1e3`` as ``--time=-1e3`` (also
    for an abbreviation such as ``--light-d``): argparse takes a value starting with '-'
    that is not a plain number for an option and refuses it ("expected one argument")."""
    valued = VECTOR_OPTIONS + NUMBER_OPTIONS
    out: list[str] = []
    i = 0
    while i < len(argv):
        option = [o for o in valued if o == argv[i]] or [
            o for o in valued if len(argv[i]) > 3 and o.startswith(argv[i])
        ]
        if len(option) == 1 and i + 1 < len(argv) and _NUMBER_LIST.match(argv[i + 1]):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out
