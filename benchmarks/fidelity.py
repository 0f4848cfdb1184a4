"""How close a terminal frame is to the picture: decode, paint, compare.

The bytes a program writes for ``cols`` x ``rows`` cells are decoded with the VT
emulator pyte and each cell is painted at ``CELL_W`` x ``CELL_H`` pixels by
``benchmarks/screenshot.py``: its glyph's shape in the foreground colour over the
background colour (the default colours are screenshot's, light grey on
near-black #121212). Block elements, quadrants, sextants, wedges, octants and braille are
exact geometric masks; other glyphs (ASCII) are drawn with DejaVu Sans Mono when
it is installed. The painting is compared with the scene rendered at
``REFERENCE_SAMPLES`` x ``REFERENCE_SAMPLES`` samples per painted pixel, over
the default background, area-averaged to the painting's grid: RMSE in 8-bit sRGB
(the frame's clamped values, as termshade writes them), lower is better.

Used by ``benchmarks/bench_fidelity.py`` and the fidelity tests.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from screenshot import DEFAULT_BG, screen_of
from screenshot import paint as paint_screen
from termshade.output.color import TRUECOLOR
from termshade.output.files import png_bytes
from termshade.output.present import Target, present, render_for
from termshade.pipeline import render
from termshade.scene import Scene

CELL_W, CELL_H = 12, 24
"""Painted pixels per cell (a 1:2 cell; painted pixels are square)."""
REFERENCE_SAMPLES = 2
"""Samples per painted pixel along each axis of the reference rendering."""
TERMINAL_BG = tuple(v / 255 for v in DEFAULT_BG)
"""The painted terminal's default background as frame values (for ``background=``)."""


def paint(data: bytes, cols: int, rows: int) -> np.ndarray:
    """The picture ``data`` makes on a ``cols`` x ``rows`` terminal
    (:func:`screenshot.paint` at ``CELL_W`` x ``CELL_H`` pixels per cell).

    Returns
    -------
    ndarray, shape (rows * CELL_H, cols * CELL_W, 3), float32, 0..255
    """
    screen = screen_of(data, cols, rows + 1)  # room for a final newline
    return np.asarray(paint_screen(screen, (CELL_W, CELL_H)), np.float32)[: rows * CELL_H]


def reference(
    scene: Scene, cols: int, rows: int, time: float = 0.0, samples: int = REFERENCE_SAMPLES
) -> np.ndarray:
    """The scene over the terminal's default background at the painting's grid,
    area-averaged from ``samples`` x ``samples`` per pixel.

    Returns
    -------
    ndarray, shape (rows * CELL_H, cols * CELL_W, 3), float32, 0..255
    """
    w, h = cols * CELL_W, rows * CELL_H
    frame = render(scene, w * samples, h * samples, time=time, pixel_aspect=1.0)
    c = np.where(
        frame.mask[..., None],
        np.clip(np.nan_to_num(frame.color, nan=0.0), 0.0, 1.0),
        np.asarray(TERMINAL_BG, np.float32),
    )
    c = c.reshape(h, samples, w, samples, 3).mean(axis=(1, 3))
    return (c * 255.0).astype(np.float32)


def rmse(a: np.ndarray, b: np.ndarray) -> float:
    """Root mean square difference of two paintings (over pixels and channels)."""
    return float(np.sqrt(np.mean((np.asarray(a, np.float64) - b) ** 2)))


def cell_delta_e(painting: np.ndarray, ref: np.ndarray, cols: int, rows: int) -> float:
    """Mean OKLab distance (x 100) of each cell's mean colour, painting against
    reference, over the cells where the reference is not the terminal's background
    (any channel of its mean more than one code away): how far the colour a cell
    shows from a distance is from the picture's."""
    from termshade.output.palette import oklab_float

    def means(p: np.ndarray) -> np.ndarray:
        return np.asarray(p, np.float64).reshape(rows, CELL_H, cols, CELL_W, 3).mean(axis=(1, 3))

    a, b = means(painting), means(ref)
    on = np.abs(b - np.asarray(TERMINAL_BG) * 255).max(axis=2) > 1.0
    if not on.any():
        return 0.0
    return float(np.linalg.norm(oklab_float(a[on]) - oklab_float(b[on]), axis=1).mean() * 100)


def two_colour_floor(ref: np.ndarray, cols: int, rows: int, rounds: int = 10) -> float:
    """An estimate of the least RMSE any glyph set of two colours a cell can reach on
    ``ref``: each cell's painted pixels split in two by the best threshold along their
    principal axis (the exact best split of their projection on it), refined by
    ``rounds`` of Lloyd's 2-means, each part drawn in its mean. The glyph shapes are
    free (any subset of the cell's pixels), so no real set goes below it; a set's gap
    to it is what its shapes cost.

    Parameters
    ----------
    ref : ndarray, shape (rows * CELL_H, cols * CELL_W, 3), 0..255
    """
    x = (
        np.asarray(ref, np.float64)
        .reshape(rows, CELL_H, cols, CELL_W, 3)
        .transpose(0, 2, 1, 3, 4)
        .reshape(rows * cols, CELL_H * CELL_W, 3)
    )
    n = x.shape[1]
    d = x - x.mean(axis=1, keepdims=True)
    axis = np.linalg.svd(d, full_matrices=False)[2][:, 0, :]  # (cells, 3)
    order = np.argsort(np.einsum("cpk,ck->cp", d, axis), axis=1)
    xs = np.take_along_axis(x, order[..., None], axis=1)
    below = np.cumsum(xs, axis=1)[:, :-1]  # sums of the first k, k = 1 .. n-1
    k = np.arange(1, n)[None, :, None]
    gain = ((below**2) / k + ((xs.sum(axis=1, keepdims=True) - below) ** 2) / (n - k)).sum(2)
    first = gain.argmax(axis=1) + 1  # pixels below the best threshold
    upper = np.zeros(order.shape, bool)
    upper[np.arange(n)[None, :] >= first[:, None]] = True
    part = np.empty(order.shape, bool)
    np.put_along_axis(part, order, upper, axis=1)
    for _ in range(rounds):
        c1 = (x * part[..., None]).sum(1) / np.maximum(part.sum(1), 1)[:, None]
        c0 = (x * ~part[..., None]).sum(1) / np.maximum((~part).sum(1), 1)[:, None]
        part = ((x - c1[:, None]) ** 2).sum(2) < ((x - c0[:, None]) ** 2).sum(2)
    sse = 0.0
    for side in (part, ~part):
        count = np.maximum(side.sum(1), 1)[:, None]
        mean = (x * side[..., None]).sum(1) / count
        sse += float((((x - mean[:, None]) ** 2).sum(2) * side).sum())
    return float(np.sqrt(sse / ref.size))


def termshade_bytes(
    scene: Scene,
    glyphs: str,
    cols: int,
    rows: int,
    time: float = 0.0,
    depth: int = TRUECOLOR,
    samples: int | None = None,
    background: tuple[float, float, float] | None = None,
) -> bytes:
    """What ``termshade render`` writes for the scene (the lines target); with
    ``background``, for a terminal whose background colour is known."""
    extra: dict = {"background": background}
    if samples is not None:
        extra["samples"] = samples
    target = Target(kind="lines", glyphs=glyphs, depth=depth, cols=cols, rows=rows, **extra)
    return present(render_for(scene, target, time), target)


def chafa_bytes(
    picture: np.ndarray,
    symbols: str,
    cols: int,
    rows: int,
    extra: tuple[str, ...] = (),
    colors: str = "full",
) -> bytes | None:
    """What chafa writes for ``picture`` (a painting-sized 0..255 opaque image) in ``cols`` x
    ``rows`` cells of the symbol class ``symbols`` with ``--colors colors``; None without
    chafa."""
    exe = shutil.which("chafa")
    if exe is None:
        return None
    rgba = np.concatenate(
        [
            np.clip(picture + 0.5, 0, 255).astype(np.uint8),
            np.full(picture.shape[:2] + (1,), 255, np.uint8),
        ],
        axis=2,
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "ref.png"
        path.write_bytes(png_bytes(rgba))
        cmd = [
            exe,
            "-f",
            "symbols",
            "--symbols",
            symbols,
            "-w",
            "9",
            "-c",
            colors,
            "--size",
            f"{cols}x{rows}",
            "--stretch",
            "--animate",
            "off",
            *extra,
            str(path),
        ]
        return subprocess.run(cmd, check=True, capture_output=True).stdout
