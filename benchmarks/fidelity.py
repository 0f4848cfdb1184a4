"""How close a terminal frame is to the picture: decode, paint, compare.

The bytes a program writes for ``cols`` x ``rows`` cells are decoded with the VT
emulator pyte and each cell is painted at ``CELL_W`` x ``CELL_H`` pixels: its
glyph's shape in the foreground colour over the background colour (the
terminal's default background is black, its default foreground light grey).
Block elements, quadrants, sextants and octants are exact geometric masks; other
glyphs (ASCII, braille) are drawn with DejaVu Sans Mono when it is installed
and are blank otherwise. The painting is compared with the scene rendered at
``REFERENCE_SAMPLES`` x ``REFERENCE_SAMPLES`` samples per painted pixel, over
black, area-averaged to the painting's grid: RMSE in 8-bit sRGB (the frame's
clamped values, as termshade writes them), lower is better.

Used by ``benchmarks/bench_fidelity.py`` and the fidelity tests.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from functools import lru_cache
from pathlib import Path

import numpy as np

from termshade.output.cells import QUADRANTS
from termshade.output.color import TRUECOLOR
from termshade.output.files import png_bytes
from termshade.output.fit import HALF_TABLE, OCTANTS, SEXTANTS
from termshade.output.present import Target, present, render_for
from termshade.pipeline import render
from termshade.scene import Scene

CELL_W, CELL_H = 12, 24
"""Painted pixels per cell (a 1:2 cell; painted pixels are square)."""
REFERENCE_SAMPLES = 2
"""Samples per painted pixel along each axis of the reference rendering."""
DEFAULT_BG = (0, 0, 0)
DEFAULT_FG = (229, 229, 229)
FONTS = ("/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf",)

# xterm's 16 colours, by pyte's names
_NAMED = {"black": (0, 0, 0), "red": (205, 0, 0), "green": (0, 205, 0),
          "brown": (205, 205, 0), "blue": (0, 0, 238), "magenta": (205, 0, 205),
          "cyan": (0, 205, 205), "white": (229, 229, 229), "brightblack": (127, 127, 127),
          "brightred": (255, 0, 0), "brightgreen": (0, 255, 0), "brightbrown": (255, 255, 0),
          "brightblue": (92, 92, 255), "brightmagenta": (255, 0, 255),
          "brightcyan": (0, 255, 255), "brightwhite": (255, 255, 255)}


@lru_cache(maxsize=1)
def block_shapes() -> dict[int, np.ndarray]:
    """Every block glyph of the half, quadrant, sextant and octant sets as a
    ``CELL_H`` x ``CELL_W`` float32 mask (1 = foreground)."""
    shapes: dict[int, np.ndarray] = {}
    for table, across, down in ((HALF_TABLE, 1, 2), (QUADRANTS, 2, 2), (SEXTANTS, 2, 3),
                                (OCTANTS, 2, 4)):
        for pattern, code in enumerate(table.tolist()):
            bits = (pattern >> np.arange(across * down)) & 1
            grid = bits.reshape(down, across).astype(np.float32)
            shapes[code] = np.repeat(np.repeat(grid, CELL_H // down, 0), CELL_W // across, 1)
    return shapes


@lru_cache(maxsize=1)
def _font():
    from PIL import ImageFont

    for path in FONTS:
        if Path(path).is_file():
            return ImageFont.truetype(path, 20)  # advance 0.602 em: 12 px
    return None


@lru_cache(maxsize=4096)
def glyph_shape(code: int) -> np.ndarray:
    """The mask of one glyph (:func:`block_shapes`, else drawn with the font)."""
    shape = block_shapes().get(code)
    if shape is not None:
        return shape
    font = _font()
    if font is None or code == 0x20:
        return np.zeros((CELL_H, CELL_W), np.float32)
    from PIL import Image, ImageDraw

    img = Image.new("L", (CELL_W, CELL_H), 0)
    ImageDraw.Draw(img).text((0, 0), chr(code), fill=255, font=font)
    return np.asarray(img, np.float32) / 255.0


def _rgb(value: str, default: tuple[int, int, int]) -> tuple[int, int, int]:
    if value == "default":
        return default
    if value in _NAMED:
        return _NAMED[value]
    return int(value[0:2], 16), int(value[2:4], 16), int(value[4:6], 16)


def paint(data: bytes, cols: int, rows: int) -> np.ndarray:
    """The picture ``data`` makes on a ``cols`` x ``rows`` terminal.

    Returns
    -------
    ndarray, shape (rows * CELL_H, cols * CELL_W, 3), float32, 0..255
    """
    import pyte

    screen = pyte.Screen(cols, rows + 1)  # room for a final newline
    screen.set_mode(pyte.modes.LNM)
    pyte.ByteStream(screen).feed(data)
    out = np.empty((rows * CELL_H, cols * CELL_W, 3), np.float32)
    for r in range(rows):
        line = screen.buffer[r]
        for c in range(cols):
            cell = line[c]
            fg, bg = _rgb(cell.fg, DEFAULT_FG), _rgb(cell.bg, DEFAULT_BG)
            if cell.reverse:
                fg, bg = bg, fg
            a = glyph_shape(ord(cell.data[0]) if cell.data else 0x20)[..., None]
            out[r * CELL_H:(r + 1) * CELL_H, c * CELL_W:(c + 1) * CELL_W] = (
                np.asarray(bg, np.float32) * (1 - a) + np.asarray(fg, np.float32) * a)
    return out


def reference(scene: Scene, cols: int, rows: int, time: float = 0.0,
              samples: int = REFERENCE_SAMPLES) -> np.ndarray:
    """The scene over black at the painting's grid, area-averaged from ``samples``
    x ``samples`` per pixel.

    Returns
    -------
    ndarray, shape (rows * CELL_H, cols * CELL_W, 3), float32, 0..255
    """
    w, h = cols * CELL_W, rows * CELL_H
    frame = render(scene, w * samples, h * samples, time=time, pixel_aspect=1.0)
    c = np.clip(np.nan_to_num(frame.color, nan=0.0), 0.0, 1.0) * frame.mask[..., None]
    c = c.reshape(h, samples, w, samples, 3).mean(axis=(1, 3))
    return (c * 255.0).astype(np.float32)


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    """Root mean square difference of two paintings (over pixels and channels)."""
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - b) ** 2)))


def termshade_bytes(scene: Scene, glyphs: str, cols: int, rows: int, time: float = 0.0,
                    depth: int = TRUECOLOR, samples: int | None = None,
                    background: tuple[float, float, float] | None = None) -> bytes:
    """What ``termshade render`` writes for the scene (the lines target); with
    ``background``, for a terminal whose background colour is known."""
    extra: dict = {"background": background}
    if samples is not None:
        extra["samples"] = samples
    target = Target(kind="lines", glyphs=glyphs, depth=depth, cols=cols, rows=rows, **extra)
    return present(render_for(scene, target, time), target)


def chafa_bytes(picture: np.ndarray, symbols: str, cols: int, rows: int,
                extra: tuple[str, ...] = ()) -> bytes | None:
    """What chafa writes for ``picture`` (a painting-sized 0..255 image) in ``cols`` x
    ``rows`` cells of the symbol class ``symbols``; None without chafa."""
    exe = shutil.which("chafa")
    if exe is None:
        return None
    rgba = np.concatenate([np.clip(picture + 0.5, 0, 255).astype(np.uint8),
                           np.full(picture.shape[:2] + (1,), 255, np.uint8)], axis=2)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ref.png"
        path.write_bytes(png_bytes(rgba))
        cmd = [exe, "-f", "symbols", "--symbols", symbols, "-w", "9", "-c", "full",
               "--size", f"{cols}x{rows}", "--stretch", "--animate", "off", *extra, str(path)]
        return subprocess.run(cmd, check=True, capture_output=True).stdout
