"""Frames in real pixels: the terminal graphics protocols as one table.

A protocol turns an 8-bit RGBA frame into the bytes that show it at the
cursor over ``cols`` x ``rows`` cells (:func:`encode`); :class:`PixelStream`
shows a sequence of frames in one place, each replacing the last (the
viewer). Detection, shared memory and the terminal's cell size are the
terminal side's (:mod:`termshade.graphics`).

========  ==========================  ===============================
protocol  terminals                    encoding
========  ==========================  ===============================
kitty     kitty, Ghostty, WezTerm,     :mod:`.kitty`: RGB(A), zlib,
          Konsole                      base64 chunks, two ids in turn
sixel     foot, WezTerm, xterm         :mod:`.sixel`: per-frame palette,
          (vt340), mlterm, Konsole,    ordered dithering, run lengths
          Windows Terminal
iterm     iTerm2, WezTerm, mintty      :mod:`.iterm`: base64 PNG in OSC 1337
========  ==========================  ===============================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import field

import numpy as np

from termshade.classcache import dataclass

from . import iterm, kitty, sixel
from .files import png_bytes
from .kinds import PROTOCOLS

TMUX_START = b"\x1bPtmux;"

REFIT = 1.25
"""A sixel stream cuts a new palette when the last one fits a frame worse than this
many times (plus half a level) what it did when it was cut."""


def encode(
    rgba: np.ndarray,
    protocol: str,
    cols: int = 0,
    rows: int = 0,
    *,
    colors: int = sixel.REGISTERS,
) -> bytes:
    """The bytes that show ``rgba`` once, at the cursor.

    Parameters
    ----------
    rgba : ndarray, shape (H, W, 4), uint8
        Alpha 0: the terminal's background shows.
    protocol : one of :data:`PROTOCOLS`
    cols, rows : int
        Cells to show it over (kitty and iTerm2 scale to them; the frame should
        be rendered at their pixel size); 0: the image's own size.
    colors : int
        Sixel colour registers.
    """
    if protocol == "kitty":
        return kitty.image(rgba, cols=cols, rows=rows)
    if protocol == "sixel":
        return sixel.image(rgba, colors=colors)
    if protocol == "iterm":
        height, width = rgba.shape[:2]
        return iterm.image(png_bytes(rgba), cols or f"{width}px", rows or f"{height}px")
    raise ValueError(f"unknown pixel protocol {protocol!r} (known: {', '.join(PROTOCOLS)})")


def passthrough(data: bytes) -> bytes:
    """``data`` wrapped for tmux's passthrough (``allow-passthrough on``): one
    ``ESC P tmux; ... ESC \\`` per escape sequence, every ESC inside doubled."""
    if not data:
        return b""
    out = []
    for part in data.split(b"\x1b\\"):
        if part:
            out.append(TMUX_START + (part + b"\x1b\\").replace(b"\x1b", b"\x1b\x1b") + b"\x1b\\")
    return b"".join(out)


@dataclass
class PixelStream:
    """Frames shown one after another at one place, each replacing the last.

    Parameters
    ----------
    protocol : one of :data:`PROTOCOLS`
    colors : int
        Sixel colour registers.
    background : (r, g, b) 8-bit
        Sixel and iTerm2 frames are opaque, so a new frame covers the last one
        everywhere: uncovered pixels get this colour (the terminal's background
        when known).
    tmux : bool
        Wrap the images for tmux's passthrough.
    compress : bool
        zlib for kitty frames sent in the escape stream.
    writer : callable, optional
        ``writer(raw) -> name`` hands a kitty frame's raw pixels to the terminal
        another way (shared memory, :func:`termshade.graphics.write_shm`); the
        stream then only names it. None: in the escape stream.
    """

    protocol: str
    colors: int = sixel.REGISTERS
    background: tuple[int, int, int] = (0, 0, 0)
    tmux: bool = False
    compress: bool = True
    writer: Callable[[bytes], str] | None = None
    serial: int = field(default=0, init=False)
    bytes_sent: int = field(default=0, init=False)
    palette: np.ndarray | None = field(default=None, init=False, repr=False)
    palette_fit: float = field(default=0.0, init=False)
    palettes_cut: int = field(default=0, init=False)

    def frame(self, rgba: np.ndarray, row: int, col: int, cols: int, rows: int) -> bytes:
        """The bytes that show ``rgba`` over ``cols`` x ``rows`` cells from (row, col)
        (0-based), replacing the previous frame; the cursor is saved and restored."""
        if self.protocol == "kitty":
            image = kitty.frame(rgba, cols, rows, self.serial, self.compress, writer=self.writer)
        elif self.protocol == "sixel":
            palette = self._sixel_palette(rgba)
            image = sixel.image(
                rgba, colors=self.colors, background=self.background, palette=palette
            )
        elif self.protocol == "iterm":
            png = png_bytes(_opaque(rgba, self.background), compress_level=1)
            image = iterm.image(png, cols, rows)
        else:
            raise ValueError(f"unknown pixel protocol {self.protocol!r}")
        self.serial += 1
        if self.tmux:
            image = passthrough(image)
        data = b"\x1b7" + b"\x1b[%d;%dH" % (row + 1, col + 1) + image + b"\x1b8"
        self.bytes_sent += len(data)
        return data

    def _sixel_palette(self, rgba: np.ndarray) -> np.ndarray:
        """The last frame's palette while it fits this frame nearly as well as it fit
        its own (:data:`REFIT`), else a new median cut: fewer cuts, and a still picture
        keeps its colours exactly from frame to frame."""
        rgb, covered = rgba[..., :3], rgba[..., 3] > 0
        if self.palette is not None:
            err = sixel.palette_error(rgb, covered, self.palette)
            if err <= REFIT * self.palette_fit + 0.5:
                return self.palette
        self.palette = sixel.palette_for(rgb, covered, max(self.colors - 1, 1))
        self.palette_fit = sixel.palette_error(rgb, covered, self.palette)
        self.palettes_cut += 1
        return self.palette

    def clear(self) -> bytes:
        """Bytes that remove what the stream showed (kitty: its images; sixel and
        iTerm2 images are text-cell content, gone when the cells are redrawn)."""
        shown, self.serial = self.serial, 0
        if self.protocol != "kitty" or shown == 0:
            return b""
        data = kitty.delete(kitty.IMAGE_IDS[0]) + kitty.delete(kitty.IMAGE_IDS[1])
        return passthrough(data) if self.tmux else data


def _opaque(rgba: np.ndarray, background: tuple[int, int, int]) -> np.ndarray:
    """``rgba`` with uncovered pixels in ``background`` and alpha 255."""
    out = np.array(rgba, copy=True)
    out[rgba[..., 3] == 0, :3] = background
    out[..., 3] = 255
    return out
