"""A small sixel decoder for the tests: what a terminal would paint."""

from __future__ import annotations

import re

import numpy as np

_TOKEN = re.compile(
    rb'"(\d+);(\d+);(\d+);(\d+)|#(\d+)(?:;(\d+);(\d+);(\d+);(\d+))?|!(\d+)(.)|([?-~])|(\$)|(-)'
)


def decode(data: bytes) -> tuple[np.ndarray, dict[int, tuple[int, int, int]]]:
    """The image of one sixel sequence, (H, W, 4) uint8 (alpha 0: not painted), and
    its colour registers in percent."""
    start = data.index(b"\x1bP")
    q = data.index(b"q", start)
    end = data.index(b"\x1b\\", q)
    body = data[q + 1 : end]
    width = height = 0
    registers: dict[int, tuple[int, int, int]] = {}
    pixels: dict[tuple[int, int], int] = {}
    x = band = 0
    color = 0

    def put(value: int, count: int) -> None:
        nonlocal x
        for _ in range(count):
            for k in range(6):
                if value >> k & 1:
                    pixels[(band * 6 + k, x)] = color
            x += 1

    pos = 0
    while pos < len(body):
        m = _TOKEN.match(body, pos)
        if m is None:
            raise ValueError(f"bad sixel data at {pos}: {body[pos : pos + 20]!r}")
        pos = m.end()
        g = m.groups()
        if g[0] is not None:
            width, height = int(g[2]), int(g[3])
        elif g[4] is not None:
            color = int(g[4])
            if g[5] is not None:
                assert g[5] == b"2", "only RGB colour definitions"
                registers[color] = (int(g[6]), int(g[7]), int(g[8]))
        elif g[9] is not None:
            put(g[10][0] - 63, int(g[9]))
        elif g[11] is not None:
            put(g[11][0] - 63, 1)
        elif g[12] is not None:
            x = 0
        elif g[13] is not None:
            x = 0
            band += 1
    out = np.zeros((height, width, 4), np.uint8)
    for (y, xx), c in pixels.items():
        r, gg, b = registers[c]
        out[y, xx] = (round(r * 2.55), round(gg * 2.55), round(b * 2.55), 255)
    return out, registers
