"""A PNG of what a terminal shows: termshade's output decoded through pyte and painted.

Three sources of terminal bytes:

    python benchmarks/screenshot.py -o out.png --cols 160 --rows 48 -- \\
        termshade render teapot --mode wire --color always
    python benchmarks/screenshot.py -o out.png --cols 160 --rows 48 --input frame.ans
    python benchmarks/screenshot.py -o out.png --cols 160 --rows 48 --tmux "w" -- termshade teapot

``--tmux KEYS`` starts the command in a detached tmux session of that size, sends
the keys (space separated tmux key names; ``wait:S`` sleeps S seconds), waits
``--settle`` seconds and captures the pane with its escape codes.

Painting: each cell is ``--cell WxH`` pixels in its background colour; block
elements (U+2580..U+259F), sextants, wedges (U+1FB3C..U+1FB67), octants and braille are
painted as exact geometric masks, other characters with DejaVu Sans Mono when present, else PIL's
default font. Colours: truecolor and 256 as sent, the 16 named ones from the
xterm palette; the default colours are light grey on near-black.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import time
import uuid

import numpy as np
import pyte
from PIL import Image, ImageDraw, ImageFont

DEFAULT_FG = (204, 204, 204)
DEFAULT_BG = (18, 18, 18)
XTERM_16 = {
    "black": (0, 0, 0),
    "red": (205, 0, 0),
    "green": (0, 205, 0),
    "brown": (205, 205, 0),
    "yellow": (205, 205, 0),
    "blue": (0, 0, 238),
    "magenta": (205, 0, 205),
    "cyan": (0, 205, 205),
    "white": (229, 229, 229),
    "brightblack": (127, 127, 127),
    "brightred": (255, 0, 0),
    "brightgreen": (0, 255, 0),
    "brightbrown": (255, 255, 0),
    "brightyellow": (255, 255, 0),
    "brightblue": (92, 92, 255),
    "brightmagenta": (255, 0, 255),
    "brightcyan": (0, 255, 255),
    "brightwhite": (255, 255, 255),
}
FONT_PATHS = (
    "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf",
    "/usr/share/fonts/dejavu/DejaVuSansMono.ttf",
    "/Library/Fonts/DejaVuSansMono.ttf",
)

# braille dot bits by (row, col) in the 2x4 grid
_BRAILLE = ((0x01, 0x08), (0x02, 0x10), (0x04, 0x20), (0x40, 0x80))


def colour(name: str, default: tuple[int, int, int]) -> tuple[int, int, int]:
    """A pyte colour (``"default"``, a name, or 6 hex digits) as RGB."""
    if name == "default":
        return default
    if name in XTERM_16:
        return XTERM_16[name]
    try:
        return int(name[0:2], 16), int(name[2:4], 16), int(name[4:6], 16)
    except (ValueError, IndexError):
        return default


def _span(n: int, start: float, end: float) -> np.ndarray:
    """Coverage (n,) of pixels 0..n-1 by the interval [start, end) in pixel units: an
    eighth of a 12-pixel cell is 1.5 pixels, the second one half covered."""
    i = np.arange(n)
    return np.clip(np.minimum(i + 1, end) - np.maximum(i, start), 0.0, 1.0)


def block_mask(code: int, w: int, h: int) -> np.ndarray | None:
    """Coverage (h, w) float in [0, 1] of a block element or braille pattern; None
    for any other character."""
    m = np.zeros((h, w))
    if code == 0x2580:
        m[:] = _span(h, 0, h / 2)[:, None]
    elif 0x2581 <= code <= 0x2588:  # lower 1/8 .. full block
        m[:] = _span(h, h - h * (code - 0x2580) / 8, h)[:, None]
    elif 0x2589 <= code <= 0x258F:  # left 7/8 .. left 1/8
        m[:] = _span(w, 0, w * (0x2590 - code) / 8)[None, :]
    elif code == 0x2590:
        m[:, w // 2 :] = 1
    elif 0x2591 <= code <= 0x2593:  # light, medium, dark shade
        m[:] = (code - 0x2590) / 4
    elif code == 0x2594:
        m[:] = _span(h, 0, h / 8)[:, None]
    elif code == 0x2595:
        m[:] = _span(w, w - w / 8, w)[None, :]
    elif 0x2596 <= code <= 0x259F:  # quadrants
        quads = {
            0x2596: "l",
            0x2597: "r",
            0x2598: "L",
            0x2599: "Llr",
            0x259A: "Lr",
            0x259B: "LRl",
            0x259C: "LRr",
            0x259D: "R",
            0x259E: "Rl",
            0x259F: "Rlr",
        }
        for q in quads[code]:
            rows = slice(0, h // 2) if q.isupper() else slice(h // 2, h)
            cols = slice(0, w // 2) if q.lower() == "l" else slice(w // 2, w)
            m[rows, cols] = 1
    elif 0x2800 <= code <= 0x28FF:
        bits = code - 0x2800
        r = max(min(w / 2, h / 4) * 0.32, 0.7)
        yy, xx = np.mgrid[0:h, 0:w] + 0.5
        for row in range(4):
            for col in range(2):
                if bits & _BRAILLE[row][col]:
                    cx, cy = (col + 0.5) * w / 2, (row + 0.5) * h / 4
                    m[(xx - cx) ** 2 + (yy - cy) ** 2 <= r * r] = 1
    elif 0x1FB3C <= code <= 0x1FB67:  # the smooth mosaics' wedges
        from termshade.output.wedges import wedge_mask

        m = wedge_mask(code, w, h)
    else:
        cells = _block_patterns().get(code)
        if cells is None:
            return None
        grid = np.asarray(cells, float)  # sextants, octants: (down, across) on/off
        down, across = grid.shape
        ys = np.minimum(np.arange(h) * down // h, down - 1)
        xs = np.minimum(np.arange(w) * across // w, across - 1)
        m = grid[ys][:, xs]
    return m


def _block_patterns() -> dict[int, np.ndarray]:
    """The sub-cell patterns of termshade's fitted block glyphs (sextants, octants and
    the quarter blocks octants use), by code point."""
    if not _PATTERNS:
        from termshade.output.fit import OCTANTS, SEXTANTS

        for table, down in ((SEXTANTS, 3), (OCTANTS, 4)):
            for pattern, code in enumerate(table.tolist()):
                bits = (pattern >> np.arange(2 * down)) & 1
                _PATTERNS.setdefault(code, bits.reshape(down, 2))
    return _PATTERNS


_PATTERNS: dict[int, np.ndarray] = {}


def load_font(size: int) -> ImageFont.ImageFont:
    for path in FONT_PATHS:
        if os.path.exists(path):
            return ImageFont.truetype(path, size)
    return ImageFont.load_default()


def paint(screen: pyte.Screen, cell: tuple[int, int] = (8, 16)) -> Image.Image:
    """The screen as an RGB image of ``cell`` (w, h) pixels per character."""
    cw, ch = cell
    cols, rows = screen.columns, screen.lines
    img = np.zeros((rows * ch, cols * cw, 3), np.float64)
    font = load_font(int(ch * 0.8))
    text_cells = []
    for r in range(rows):
        line = screen.buffer[r]
        for c in range(cols):
            char = line[c]
            fg, bg = colour(char.fg, DEFAULT_FG), colour(char.bg, DEFAULT_BG)
            if char.reverse:
                fg, bg = bg, fg
            y, x = r * ch, c * cw
            img[y : y + ch, x : x + cw] = bg
            data = char.data or " "
            if data == " ":
                continue
            m = block_mask(ord(data[0]), cw, ch)
            if m is None:
                text_cells.append((x, y, data, fg))
                continue
            img[y : y + ch, x : x + cw] = m[..., None] * np.array(fg) + (
                1 - m[..., None]
            ) * np.array(bg)
    out = Image.fromarray(np.clip(img + 0.5, 0, 255).astype(np.uint8), "RGB")
    draw = ImageDraw.Draw(out)
    for x, y, data, fg in text_cells:
        draw.text((x, y + ch * 0.05), data, fill=fg, font=font)
    return out


def screen_of(data: bytes, cols: int, rows: int) -> pyte.Screen:
    """Feed terminal bytes through pyte; bare newlines act as CR LF (as a tty's onlcr)."""
    screen = pyte.Screen(cols, rows)
    stream = pyte.ByteStream(screen)
    stream.feed(data.replace(b"\r\n", b"\n").replace(b"\n", b"\r\n"))
    return screen


def run_command(argv: list[str], cols: int, rows: int) -> bytes:
    env = {**os.environ, "COLUMNS": str(cols), "LINES": str(rows)}
    return subprocess.run(argv, env=env, stdout=subprocess.PIPE, check=True).stdout


def run_tmux(
    argv: list[str], cols: int, rows: int, keys: str, settle: float, start: float
) -> bytes:
    """Run ``argv`` in a detached tmux session, send ``keys``, capture the pane."""
    name = f"shot-{uuid.uuid4().hex[:8]}"
    subprocess.run(
        [
            "tmux",
            "new-session",
            "-d",
            "-s",
            name,
            "-x",
            str(cols),
            "-y",
            str(rows),
            shlex.join(argv),
        ],
        check=True,
    )
    try:
        time.sleep(start)
        for key in keys.split():
            if key.startswith("wait:"):
                time.sleep(float(key[5:]))
            else:
                subprocess.run(["tmux", "send-keys", "-t", name, key], check=True)
                time.sleep(0.2)
        time.sleep(settle)
        out = subprocess.run(
            ["tmux", "capture-pane", "-p", "-e", "-t", name], stdout=subprocess.PIPE, check=True
        ).stdout
        return out[:-1] if out.endswith(b"\n") else out  # no scroll after the last row
    finally:
        subprocess.run(["tmux", "kill-session", "-t", name], check=False)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-o", "--output", required=True, help="PNG to write")
    p.add_argument("--cols", type=int, default=160)
    p.add_argument("--rows", type=int, default=48)
    p.add_argument("--cell", default="8x16", help="pixels per cell, WxH")
    p.add_argument("--input", help="file of captured terminal bytes instead of a command")
    p.add_argument("--tmux", metavar="KEYS", help="run the command in tmux, send KEYS")
    p.add_argument("--settle", type=float, default=1.5, help="tmux: seconds after the keys")
    p.add_argument("--start", type=float, default=3.0, help="tmux: seconds before the keys")
    p.add_argument("command", nargs=argparse.REMAINDER)
    args = p.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if args.input:
        with open(args.input, "rb") as f:
            data = f.read()
        # tmux capture-pane ends its last row with a newline, which would scroll the
        # painted screen up by one row
        if data.endswith(b"\n") and data.count(b"\n") >= args.rows:
            data = data[:-1]
    elif not command:
        p.error("give a command after -- or --input FILE")
    elif args.tmux is not None:
        data = run_tmux(command, args.cols, args.rows, args.tmux, args.settle, args.start)
    else:
        data = run_command(command, args.cols, args.rows)
    cw, ch = (int(v) for v in args.cell.split("x"))
    paint(screen_of(data, args.cols, args.rows), (cw, ch)).save(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
