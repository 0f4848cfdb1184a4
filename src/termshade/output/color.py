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
from typing import Literal

import numpy as np

from termshade import kernels
from termshade.classcache import dataclass
from termshade.jit import njit

TRUECOLOR = 16777216
"""Depth value for 24-bit colour."""

CUBE_LEVELS = np.array([0, 95, 135, 175, 215, 255], dtype=np.int32)
"""Channel values of the xterm 6x6x6 colour cube (indices 16..231)."""

GREY_LEVELS = np.arange(8, 239, 10, dtype=np.int32)
"""The 24 values of the xterm grey ramp (indices 232..255): 8, 18, ..., 238."""

XTERM16 = np.array(
    [
        (0, 0, 0),
        (205, 0, 0),
        (0, 205, 0),
        (205, 205, 0),
        (0, 0, 238),
        (205, 0, 205),
        (0, 205, 205),
        (229, 229, 229),
        (127, 127, 127),
        (255, 0, 0),
        (0, 255, 0),
        (255, 255, 0),
        (92, 92, 255),
        (255, 0, 255),
        (0, 255, 255),
        (255, 255, 255),
    ],
    dtype=np.int32,
)
"""Standard xterm RGB values of colours 0..15, shape (16, 3)."""


def _nearest_cube_lut() -> np.ndarray:
    """Index (0..5) of the nearest cube level for every byte value, shape (256,)."""
    values = np.arange(256, dtype=np.int32)[:, None]
    return np.argmin((values - CUBE_LEVELS[None, :]) ** 2, axis=1).astype(np.int32)


_CUBE_LUT = _nearest_cube_lut()


@njit(cache=True)
def _to_256_kernel(rgb, cube_lut, cube_levels, out):
    """Nearest 256-colour index of each row of ``rgb`` (N, 3) int32."""
    for i in range(rgb.shape[0]):
        r, g, b = rgb[i, 0], rgb[i, 1], rgb[i, 2]
        ir, ig, ib = cube_lut[r], cube_lut[g], cube_lut[b]
        dr = r - cube_levels[ir]
        dg = g - cube_levels[ig]
        db = b - cube_levels[ib]
        d_cube = dr * dr + dg * dg + db * db
        # The nearest grey level to a colour is the one nearest to its mean:
        # k = round((mean - 8) / 10) = floor((sum - 24 + 15) / 30), clamped.
        k = (r + g + b - 9) // 30
        k = min(max(k, 0), 23)
        v = 8 + 10 * k
        d_grey = (r - v) * (r - v) + (g - v) * (g - v) + (b - v) * (b - v)
        if d_grey < d_cube:
            out[i] = 232 + k
        else:
            out[i] = 16 + 36 * ir + 6 * ig + ib


@njit(cache=True)
def _to_16_kernel(rgb, palette, out):
    """Nearest of ``palette`` (16, 3) for each row of ``rgb`` (N, 3) int32."""
    for i in range(rgb.shape[0]):
        best = 0
        best_d = 1 << 30
        for j in range(palette.shape[0]):
            dr = rgb[i, 0] - palette[j, 0]
            dg = rgb[i, 1] - palette[j, 1]
            db = rgb[i, 2] - palette[j, 2]
            d = dr * dr + dg * dg + db * db
            if d < best_d:
                best_d = d
                best = j
        out[i] = best


def _as_rows(rgb: np.ndarray) -> np.ndarray:
    rgb = np.asarray(rgb)
    if rgb.shape[-1:] != (3,):
        raise ValueError(f"expected an (..., 3) array, got shape {rgb.shape}")
    return np.ascontiguousarray(rgb.reshape(-1, 3), dtype=np.int32)


def rgb_to_256(rgb: np.ndarray) -> np.ndarray:
    """Nearest xterm-256 colour index of truecolor values.

    Only the colour cube (16..231) and the grey ramp (232..255) are
    candidates; 0..15 are left out because terminals theme them. The nearer
    of the nearest cube colour (per-channel nearest level) and the nearest
    grey wins (squared RGB distance); a tie goes to the cube.

    Parameters
    ----------
    rgb : numpy.ndarray, shape (..., 3), integer 0..255

    Returns
    -------
    numpy.ndarray, shape (...), uint8
        Indices in 16..255.
    """
    rows = _as_rows(rgb)
    out = np.empty(rows.shape[0], dtype=np.uint8)
    kernels.pick(_to_256_kernel, "color:to_256_kernel")(rows, _CUBE_LUT, CUBE_LEVELS, out)
    return out.reshape(np.shape(rgb)[:-1])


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
    rows = _as_rows(rgb)
    out = np.empty(rows.shape[0], dtype=np.uint8)
    kernels.pick(_to_16_kernel, "color:to_16_kernel")(rows, XTERM16, out)
    return out.reshape(np.shape(rgb)[:-1])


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


def decide_color(mode: str, depth: DepthArg, env: Mapping[str, str], isatty: bool) -> ColorChoice:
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
