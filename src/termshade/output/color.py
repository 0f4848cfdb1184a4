"""Colour depth reduction (truecolor to xterm 256 / 16) and the colour decision.

Everything here is data: no escape codes are written in this module (that is
:mod:`termshade.output.ansi`'s job).

Colour decision precedence (:func:`decide_color`)
-------------------------------------------------
1. ``mode="never"``: no colour. ``mode="always"``: colour, whatever the
   environment says (the command-line flag is the most explicit wish).
2. ``mode="auto"``, in this order, first match wins:

   a. ``TERM=dumb``: no escape codes at all (plain text).
   b. ``NO_COLOR`` set and non-empty: no colour. It beats ``FORCE_COLOR``:
      NO_COLOR (https://no-color.org) is a user preference, while FORCE_COLOR
      is usually set by a CI system; a user who wants colour anyway passes
      ``--color=always``.
   c. ``FORCE_COLOR`` set, non-empty and not ``"0"``: colour, even when the
      output is not a tty. Its value does not select a depth.
   d. output is not a tty: no escape codes (plain text for pipes and files).
   e. otherwise: colour.

``escapes`` says whether any escape sequence may be written. Without colour
it stays True on a tty (cursor positioning is still fine there) and is False
for non-ttys and ``TERM=dumb``; with colour it is always True.

Depth when colour is on and none is given: ``COLORTERM`` in
{``truecolor``, ``24bit``} (case-insensitive) gives truecolor, else ``TERM``
containing ``256color`` gives 256, else 16.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np

TRUECOLOR = 16777216
"""Depth value for 24-bit colour."""

CUBE_LEVELS = np.array([0, 95, 135, 175, 215, 255], dtype=np.int32)
"""Channel values of the xterm 6x6x6 colour cube (indices 16..231)."""

GREY_LEVELS = np.arange(8, 239, 10, dtype=np.int32)
"""The 24 values of the xterm grey ramp (indices 232..255): 8, 18, ..., 238."""

XTERM16 = np.array([
    (0, 0, 0), (205, 0, 0), (0, 205, 0), (205, 205, 0),
    (0, 0, 238), (205, 0, 205), (0, 205, 205), (229, 229, 229),
    (127, 127, 127), (255, 0, 0), (0, 255, 0), (255, 255, 0),
    (92, 92, 255), (255, 0, 255), (0, 255, 255), (255, 255, 255),
], dtype=np.int32)
"""Standard xterm RGB values of colours 0..15, shape (16, 3)."""


def _nearest_cube_lut() -> np.ndarray:
    """Index (0..5) of the nearest cube level for every byte value, shape (256,)."""
    values = np.arange(256, dtype=np.int32)[:, None]
    return np.argmin((values - CUBE_LEVELS[None, :]) ** 2, axis=1).astype(np.int32)


_CUBE_LUT = _nearest_cube_lut()


def _sq_dist(rgb: np.ndarray, r: np.ndarray, g: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared RGB distance between ``rgb`` (..., 3) int32 and channel arrays (...)."""
    return (rgb[..., 0] - r) ** 2 + (rgb[..., 1] - g) ** 2 + (rgb[..., 2] - b) ** 2


def rgb_to_256(rgb: np.ndarray) -> np.ndarray:
    """Nearest xterm-256 colour index of truecolor values.

    Only the colour cube (16..231) and the grey ramp (232..255) are
    candidates; 0..15 are left out because terminals theme them. The nearer
    of the nearest cube colour and the nearest grey wins (squared RGB
    distance); a tie goes to the cube.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (..., 3), integer 0..255

    Returns
    -------
    numpy.ndarray, shape (...), uint8
        Indices in 16..255.
    """
    rgb = np.asarray(rgb).astype(np.int32)
    ci = _CUBE_LUT[rgb]                               # (..., 3) level index per channel
    cube_rgb = CUBE_LEVELS[ci]
    cube_idx = 16 + 36 * ci[..., 0] + 6 * ci[..., 1] + ci[..., 2]
    # The nearest grey level to a colour is the level nearest to its mean.
    total = rgb.sum(axis=-1)
    k = np.clip(np.floor((total / 3.0 - 8.0) / 10.0 + 0.5), 0, 23).astype(np.int32)
    grey = GREY_LEVELS[k]
    d_cube = _sq_dist(rgb, cube_rgb[..., 0], cube_rgb[..., 1], cube_rgb[..., 2])
    d_grey = _sq_dist(rgb, grey, grey, grey)
    return np.where(d_grey < d_cube, 232 + k, cube_idx).astype(np.uint8)


def rgb_to_16(rgb: np.ndarray) -> np.ndarray:
    """Nearest of the 16 standard xterm colours (squared RGB distance).

    Ties go to the lower index, so pure red (255, 0, 0) gives 9.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (..., 3), integer 0..255

    Returns
    -------
    numpy.ndarray, shape (...), uint8
        Indices in 0..15.
    """
    rgb = np.asarray(rgb).astype(np.int32)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    best = np.zeros(r.shape, dtype=np.uint8)
    best_d = _sq_dist(XTERM16[0], r, g, b)
    for i in range(1, 16):
        d = _sq_dist(XTERM16[i], r, g, b)
        closer = d < best_d
        best[closer] = i
        best_d = np.where(closer, d, best_d)
    return best


@dataclass(frozen=True)
class ColorChoice:
    """Outcome of :func:`decide_color`.

    Attributes
    ----------
    escapes : bool
        Whether any escape sequence may be written (False: plain text).
    depth : int
        0 (no colour), 16, 256 or 16777216 (truecolor).
    """

    escapes: bool
    depth: int


DepthArg = Literal[16, 256, "truecolor"] | int | str | None


def normalize_depth(depth: DepthArg) -> int:
    """Map a depth argument to 0, 16, 256 or 16777216.

    Accepts 0, 16, 256, 16777216, ``"truecolor"``/``"24bit"`` and their
    decimal string forms; raises ValueError otherwise.
    """
    if isinstance(depth, str):
        low = depth.strip().lower()
        if low in ("truecolor", "24bit"):
            return TRUECOLOR
        if low.isdigit():
            depth = int(low)
    if isinstance(depth, (int, np.integer)) and int(depth) in (0, 16, 256, TRUECOLOR):
        return int(depth)
    raise ValueError(f"unknown colour depth {depth!r}")


def detect_depth(env: Mapping[str, str]) -> int:
    """Colour depth the environment advertises: 16777216, 256 or 16."""
    if env.get("COLORTERM", "").strip().lower() in ("truecolor", "24bit"):
        return TRUECOLOR
    if "256color" in env.get("TERM", ""):
        return 256
    return 16


def _forced(env: Mapping[str, str]) -> bool:
    value = env.get("FORCE_COLOR", "")
    return value != "" and value != "0"


def decide_color(mode: str, depth: DepthArg, env: Mapping[str, str],
                 isatty: bool) -> ColorChoice:
    """Decide whether to use escape codes and colour, and at which depth.

    See the module docstring for the precedence.

    Parameters
    ----------
    mode : {"auto", "always", "never"}
        The ``--color`` option.
    depth : None, 16, 256 or "truecolor"
        The requested depth; None means detect it from ``env``.
    env : Mapping[str, str]
        The environment (passed in; ``os.environ`` is never read here).
    isatty : bool
        Whether the output stream is a terminal.

    Returns
    -------
    ColorChoice
    """
    if mode not in ("auto", "always", "never"):
        raise ValueError(f"unknown colour mode {mode!r}")
    dumb = env.get("TERM", "") == "dumb"
    if mode == "never":
        return ColorChoice(escapes=isatty and not dumb, depth=0)
    if mode == "auto":
        if dumb:
            return ColorChoice(escapes=False, depth=0)
        if env.get("NO_COLOR", "") != "":
            return ColorChoice(escapes=isatty, depth=0)
        if not _forced(env) and not isatty:
            return ColorChoice(escapes=False, depth=0)
    chosen = detect_depth(env) if depth is None else normalize_depth(depth)
    if chosen == 0:
        return ColorChoice(escapes=isatty and not dumb, depth=0)
    return ColorChoice(escapes=True, depth=chosen)
