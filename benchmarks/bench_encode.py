"""Benchmark of the terminal encoders on a 320x96-cell half-block frame.

Frames are an analytic shaded sphere (Lambert + Blinn-Phong on a
orange material, linear, unclamped), so the numbers do not depend on the
renderer. Two animations:

``light``
    The light orbits a smooth sphere: every covered cell changes each frame
    (worst realistic case for a diff).
``faceted``
    A flat-shaded (faceted, 24x12 facets) sphere spins under a fixed light:
    only cells whose facet changed are re-sent.

Run: ``.venv/bin/python benchmarks/bench_encode.py [--cols 320 --rows 96]``.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

try:
    import termshade  # noqa: F401
except ImportError:  # running from a checkout without installing
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from termshade.output.ansi import encode_diff, encode_full  # noqa: E402
from termshade.output.cells import cells_half  # noqa: E402
from termshade.output.color import TRUECOLOR  # noqa: E402
from termshade.output.glyphs import pixel_grid  # noqa: E402


def sphere_frame(
    width: int,
    height: int,
    pixel_aspect: float,
    light_angle: float,
    spin: float = 0.0,
    facets: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """A shaded sphere filling 90 % of the frame height.

    Parameters
    ----------
    width, height : int
        Pixel size.
    pixel_aspect : float
        Displayed pixel height / width.
    light_angle : float
        Angle of the light around the vertical axis, radians.
    spin : float
        Rotation of the sphere about the vertical axis (visible only when
        faceted), radians.
    facets : int
        0: smooth normals; n: flat normals quantised to n longitudes and n/2
        latitudes.

    Returns
    -------
    color : numpy.ndarray, shape (height, width, 3), float32
    mask : numpy.ndarray, shape (height, width), bool
    """
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    radius = 0.45 * height * pixel_aspect
    nx = (x + 0.5 - width / 2) / radius
    ny = -(y + 0.5 - height / 2) * pixel_aspect / radius
    r2 = nx * nx + ny * ny
    mask = r2 <= 1.0
    nz = np.sqrt(np.clip(1.0 - r2, 0.0, 1.0))
    if facets:
        lon = np.arctan2(nx, nz) + spin
        lat = np.arcsin(np.clip(ny, -1, 1))
        step = 2 * np.pi / facets
        lon = (np.floor(lon / step) + 0.5) * step - spin
        lat = (np.floor(lat / step) + 0.5) * step
        nx, ny, nz = np.cos(lat) * np.sin(lon), np.sin(lat), np.cos(lat) * np.cos(lon)
    light = np.array([np.sin(light_angle), 0.5, np.cos(light_angle)], np.float32)
    light /= np.linalg.norm(light)
    ndotl = np.clip(nx * light[0] + ny * light[1] + nz * light[2], 0.0, None)
    half = light + np.array([0, 0, 1], np.float32)
    half /= np.linalg.norm(half)
    spec = np.clip(nx * half[0] + ny * half[1] + nz * half[2], 0.0, None) ** 20
    base = np.array([0.8, 0.5, 0.2], np.float32)
    color = 0.1 * base + ndotl[..., None] * base + 0.5 * spec[..., None]
    color = np.where(mask[..., None], color, 0.0).astype(np.float32)
    return color, mask


def median_ms(fn, repeat: int) -> float:
    """Median wall time of ``fn()`` in milliseconds."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * statistics.median(times)


def run(cols: int, rows: int, depth: int, frames: int, repeat: int) -> None:
    """Print timings and frame sizes."""
    w, h, aspect = pixel_grid("half", cols, rows)
    for name, kw in (("light", {}), ("faceted", {"facets": 24})):
        if name == "light":
            seq = [sphere_frame(w, h, aspect, 0.1 * i, **kw) for i in range(frames)]
        else:
            seq = [sphere_frame(w, h, aspect, 0.6, spin=0.05 * i, **kw) for i in range(frames)]
        cells = [cells_half(c, m) for c, m in seq]
        encode_full(cells[0], depth)  # compile / load cache
        encode_diff(cells[0], cells[1], depth)
        t_cells = median_ms(lambda: cells_half(*seq[0]), repeat)
        t_full = median_ms(lambda: encode_full(cells[0], depth), repeat)
        t_both = median_ms(lambda: encode_full(cells_half(*seq[0]), depth), repeat)
        i = iter(range(10**9))
        t_diff = median_ms(
            lambda: encode_diff(cells[(k := next(i) % (frames - 1))], cells[k + 1], depth), repeat
        )
        full_sizes = [len(encode_full(c, depth)) for c in cells]
        diff_sizes = [len(encode_diff(a, b, depth)) for a, b in zip(cells, cells[1:])]
        covered = int(np.count_nonzero(cells[0].has_fg))
        print(f"[{name}] {cols}x{rows} cells, depth {depth}, covered cells {covered}")
        print(f"  cells_half            {t_cells:7.3f} ms")
        print(f"  encode_full           {t_full:7.3f} ms")
        print(f"  cells_half+encode_full{t_both:7.3f} ms")
        print(f"  encode_diff           {t_diff:7.3f} ms")
        print(f"  full frame bytes      {statistics.median(full_sizes) / 1e3:7.1f} kB (median)")
        print(
            f"  diff frame bytes      {statistics.median(diff_sizes) / 1e3:7.1f} kB (median),"
            f" max {max(diff_sizes) / 1e3:.1f} kB"
        )


def main(argv: list[str] | None = None) -> None:
    """Command-line entry point."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cols", type=int, default=320)
    p.add_argument("--rows", type=int, default=96)
    p.add_argument("--depth", default="truecolor")
    p.add_argument("--frames", type=int, default=12)
    p.add_argument("--repeat", type=int, default=50)
    a = p.parse_args(argv)
    depth = TRUECOLOR if a.depth == "truecolor" else int(a.depth)
    run(a.cols, a.rows, depth, a.frames, a.repeat)


if __name__ == "__main__":
    main()
