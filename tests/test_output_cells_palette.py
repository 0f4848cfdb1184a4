"""Cells in 256 and 16 colours: every glyph set draws palette colours, dithered in
screen space at the sub-pixels (termshade.output.fit.palette_cells and the cells
functions' ``palette``); truecolor output is what it was."""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
import pytest

import termshade
from termshade import kernels
from termshade.output.color import TRUECOLOR
from termshade.output.fit import SEXTANTS, cells_sextant, palette_cells
from termshade.output.glyphs import CHOICES, cells_for
from termshade.output.palette import (
    XTERM16,
    XTERM256,
    Palette,
    for_depth,
    oklab_float,
    quantize,
)
from termshade.output.present import Target, present, render_for, to_cells

GOLDEN = {
    "ramp": "2d542cfcb1b44748",
    "half": "abb9fafa334032a4",
    "quadrant": "b69c6e13aec133e4",
    "sextant": "4eb09e331a94e8d2",
    "octant": "e5b6a0ba0073f86c",
    "braille-dots": "f85383a17f2e87ec",
}
"""sha256 (first 16 digits) of the .ans bytes of the teapot at time 1, 40x12 cells,
truecolor, written by the version before palettes (commit c241be3); ``braille-dots``
is the braille of then (the fitted ``braille``, ``ascii`` and ``wedge`` came later)."""


@pytest.mark.parametrize("choice", ["numba", "plain"])
@pytest.mark.parametrize("glyphs", sorted(GOLDEN))
def test_truecolor_bytes_are_what_they_were(glyphs, choice):
    scene = termshade.make_scene("teapot")
    # the teapot of then had no normals in its file (they came with commit eaac5c5),
    # and was turned 30 degrees about y (its own view came in session 13)
    assert scene.mesh is not None
    scene = replace(
        scene,
        model=replace(scene.model, rotate=(0.0, 30.0, 0.0)),
        mesh=replace(scene.mesh, normals=None, face_normals=None),
    )
    target = Target(kind="ans", glyphs=glyphs, depth=TRUECOLOR, cols=40, rows=12)
    with kernels.forced(choice):
        data = present(render_for(scene, target, 1.0), target)
    assert hashlib.sha256(data).hexdigest()[:16] == GOLDEN[glyphs]


FG_SHARE = {0x2580: 0.5, 0x2584: 0.5} | {
    int(code): bin(p).count("1") / 6 for p, code in enumerate(SEXTANTS.tolist())
}
"""The share of a cell its foreground draws, of half blocks and sextants."""


def frame_of(colour: tuple[int, int, int], h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    color = np.full((h, w, 3), np.asarray(colour, np.float32) / 255, np.float32)
    return color, np.ones((h, w), bool)


def rgb_set(cells, which: str) -> set[tuple[int, int, int]]:
    rgb, has = getattr(cells, which), getattr(cells, f"has_{which}")
    return {tuple(int(v) for v in c) for c in rgb[has]}


@pytest.mark.parametrize("depth", [256, 16])
@pytest.mark.parametrize("glyphs", CHOICES)
def test_every_set_draws_palette_colours(glyphs, depth):
    scene = termshade.make_scene("teapot")
    target = Target(kind="lines", glyphs=glyphs, depth=depth, cols=40, rows=12)
    frame = render_for(scene, target, 3.0)
    cells = to_cells(frame, target)
    palette = for_depth(depth)
    assert palette is not None
    allowed = {tuple(int(v) for v in c) for c in palette.rgb}
    drawn = rgb_set(cells, "fg") | rgb_set(cells, "bg")
    assert drawn and drawn <= allowed
    assert len(drawn) >= 2
    # the characters are those of the truecolor frame where a cell is not split
    # differently: the coverage (and so the blank cells) is the same. Blank: a space
    # in the default colours (the shape sets draw a uniform cell as a coloured space)
    true = to_cells(frame, Target(kind="lines", glyphs=glyphs, cols=40, rows=12))

    def blank(c):
        return (c.chars == 0x20) & ~c.has_bg

    assert (blank(cells) == blank(true)).all()


def test_half_blocks_dither_at_the_half_cells():
    # #3a2410 over 8 x 16 half cells (the grey 236 with dots of 52): each half is its
    # sub-pixel's dithered colour
    color, mask = frame_of((0x3A, 0x24, 0x10), 16, 8)
    palette = XTERM256
    cells = cells_for("half", color, mask, palette=palette)
    idx = quantize(np.full((16, 8, 3), (0x3A, 0x24, 0x10), np.uint8), palette, cell=(1, 2))
    assert (cells.fg == palette.rgb[idx[0::2]]).all()
    assert (cells.bg == palette.rgb[idx[1::2]]).all()
    assert cells.has_bg.all()
    assert sorted(np.unique(idx) + 16) == [52, 236]


def test_sextant_cell_shows_its_dither_pattern():
    colour = (0x73, 0x48, 0x1D)
    color, mask = frame_of(colour, 12, 8)  # 4 x 4 cells
    cells = cells_sextant(color, mask, palette=XTERM256)
    idx = quantize(np.full((12, 8, 3), colour, np.uint8), XTERM256, cell=(2, 3))
    for r in range(4):
        for c in range(4):
            sub = idx[3 * r : 3 * r + 3, 2 * c : 2 * c + 2].ravel()  # row by row
            bits = sum(1 << i for i in range(6) if sub[i] == sub[0])
            assert cells.chars[r, c] == SEXTANTS[bits]
            assert tuple(cells.fg[r, c]) == tuple(XTERM256.rgb[sub[0]])
            if bits != 63:
                other = sub[sub != sub[0]][0]
                assert cells.has_bg[r, c] and tuple(cells.bg[r, c]) == tuple(XTERM256.rgb[other])


def test_a_cell_of_three_colours_keeps_the_two_that_lose_least():
    # palette colours exactly, so the dither keeps them: red, red / dark red x 2 / blue x 2
    pal = Palette.from_rgb(np.array([[255, 0, 0], [215, 0, 0], [0, 0, 255]]))
    rows = [(255, 0, 0), (215, 0, 0), (0, 0, 255)]
    color = np.array([[rows[0]] * 2, [rows[1]] * 2, [rows[2]] * 2], np.float32) / 255
    mask = np.ones((3, 2), bool)
    pattern, fg, bg = palette_cells(color, mask, 2, 3, pal)
    # pairs (red, blue) and (dark red, blue) lose the same 2 d(red, dark red); the first
    # in sub-pixel order wins: red in front of sub-pixels 1-4 (dark red is nearer red)
    assert pattern[0, 0] == 0b001111 and fg[0, 0] == 0 and bg[0, 0] == 2


def test_a_partly_covered_cell_is_the_medoid_of_its_colours():
    pal = Palette.from_rgb(np.array([[255, 0, 0], [215, 0, 0], [0, 0, 255]]))
    color = np.array([[[255, 0, 0], [0, 0, 255]], [[255, 0, 0], [215, 0, 0]]], np.float32) / 255
    mask = np.array([[True, True], [True, False]])
    pattern, fg, bg = palette_cells(color, mask, 2, 2, pal)
    # covered: red, blue, red; red is at 0 from two of them
    assert pattern[0, 0] == 0b0111 and fg[0, 0] == 0 and bg[0, 0] == -1
    color[1, 1] = (0, 0, 1)  # one colour per cell (braille): red, blue, red, blue
    _, fg1, _ = palette_cells(color, np.ones((2, 2), bool), 2, 2, pal, single=True)
    assert fg1[0, 0] == 0  # equal losses: the first of equals
    color[1, 0] = (0, 0, 1)
    _, fg1, _ = palette_cells(color, np.ones((2, 2), bool), 2, 2, pal, single=True)
    assert fg1[0, 0] == 2


@pytest.mark.parametrize(("across", "down"), [(1, 2), (2, 2), (2, 3), (2, 4)])
def test_plain_twin_of_the_palette_kernel(across, down):
    rng = np.random.default_rng(across * 10 + down)
    h, w = 6 * down, 7 * across
    color = rng.random((h, w, 3)).astype(np.float32)
    color[: h // 2] = color[0, 0]  # uniform cells too
    mask = rng.random((h, w)) < 0.8
    mask[:, : w // 2] = True
    for pal in (XTERM256, XTERM16):
        for single in (False, True):
            got = []
            for choice in ("numba", "plain"):
                with kernels.forced(choice):
                    got.append(palette_cells(color, mask, across, down, pal, single))
            for a, b in zip(*got, strict=True):
                assert (a == b).all()


def test_cells_stay_where_the_frame_does_not_change():
    rng = np.random.default_rng(3)
    color = rng.random((24, 32, 3)).astype(np.float32) * 0.5
    other = color.copy()
    other[:, 16:] = rng.random((24, 16, 3))
    mask = np.ones((24, 32), bool)
    for glyphs in ("half", "sextant", "ramp", "braille"):
        a = cells_for(glyphs, color, mask, palette=XTERM256)
        b = cells_for(glyphs, other, mask, palette=XTERM256)
        cols = 16 if glyphs in ("half", "ramp") else 8
        assert (a.fg[:, :cols] == b.fg[:, :cols]).all()
        assert (a.chars[:, :cols] == b.chars[:, :cols]).all()


def test_the_dark_side_of_the_teapot_is_not_the_background():
    # time 2: most of the teapot is in the ambient light, about #1f1308
    scene = termshade.make_scene("teapot")
    for glyphs, depth in (("half", 256), ("sextant", 256), ("half", 16)):
        target = Target(kind="lines", glyphs=glyphs, depth=depth, cols=40, rows=12)
        frame = render_for(scene, target, 2.0)
        cells = to_cells(frame, target)
        true = to_cells(frame, Target(kind="lines", glyphs=glyphs, cols=40, rows=12))
        drawn = cells.has_fg
        background = {(18, 18, 18), (0, 0, 0)}
        fgs = [tuple(int(v) for v in c) for c in cells.fg[drawn]]
        lighter = np.mean([c not in background for c in fgs])
        assert lighter > 0.2, (glyphs, depth, lighter)

        # the mean colour of the drawn cells is near the truecolor one (in 16 colours
        # its lightness: they have no dark brown)
        def mean_of(c):  # of the sub-pixels: fg and bg by the share of the cell they draw
            share = np.vectorize(lambda ch: FG_SHARE.get(int(ch), 1.0))(c.chars)
            both = c.has_fg & c.has_bg
            w_fg = np.where(both, share, 1.0)[c.has_fg]
            w_bg = (1.0 - share)[both]
            rgb = np.concatenate([c.fg[c.has_fg], c.bg[both]]).astype(float)
            w = np.concatenate([w_fg, w_bg])
            return (rgb * w[:, None]).sum(axis=0) / w.sum()

        mean, want = mean_of(cells), mean_of(true)
        if depth == 256:  # the brown drawn in grey 234 (0.039 from it): within 0.04
            far = np.linalg.norm(oklab_float(mean) - oklab_float(want))
            assert far < 0.04, (glyphs, mean, want, far)
        light = oklab_float(mean)[0] - oklab_float(want)[0]
        assert abs(light) < 0.05, (glyphs, depth, mean, want)


def test_for_depth():
    assert for_depth(256) is XTERM256 and for_depth(16) is XTERM16
    assert for_depth(TRUECOLOR) is None and for_depth(0) is None
    assert XTERM256.weight == XTERM16.weight == 0.1
    assert XTERM256.light_weight == 0.6 and XTERM16.light_weight == 0.3
