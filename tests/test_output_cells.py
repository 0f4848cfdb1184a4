"""Frames to terminal cells: pixel grids, ramp mapping, ascii/half/braille cells."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

try:
    import termshade  # noqa: F401
except ImportError:  # not installed: use the checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from conftest import frame_from_pixels as frame
from termshade.output.cells import (
    RAMP_10,
    RAMP_70,
    Cells,
    cells_ascii,
    cells_braille,
    cells_half,
    luminance,
    ramp_indices,
    to_rgb8,
)
from termshade.output.glyphs import pixel_grid

RED, GREEN, BLUE, WHITE = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0, 1.0)


# ---------------------------------------------------------------- pixel grid


@pytest.mark.parametrize(
    "glyphs, expected",
    [
        ("ramp", (80, 24, 2.0)),
        ("ascii", (320, 192, 1.0)),
        ("half", (80, 48, 1.0)),
        ("braille", (160, 96, 1.0)),
    ],
)
def test_pixel_grid(glyphs, expected):
    assert pixel_grid(glyphs, 80, 24) == expected


def test_pixel_grid_cell_aspect():
    assert pixel_grid("ramp", 10, 5, cell_aspect=2.4) == (10, 5, 2.4)
    assert pixel_grid("ascii", 10, 5, cell_aspect=2.4) == (40, 40, 1.2)
    assert pixel_grid("half", 10, 5, cell_aspect=2.4) == (10, 10, 1.2)
    assert pixel_grid("braille", 10, 5, cell_aspect=2.4) == (20, 20, 1.2)


def test_pixel_grid_round_sphere():
    """The displayed height / width of the pixel grid is that of the cell grid,
    so a circle in pixels (corrected by pixel_aspect) is round on screen."""
    cols, rows, cell_aspect = 100, 40, 2.0
    for glyphs in ("ascii", "half", "braille"):
        w, h, aspect = pixel_grid(glyphs, cols, rows, cell_aspect)
        assert h * aspect / (w * 1.0) == pytest.approx(rows * cell_aspect / cols)


def test_pixel_grid_unknown():
    with pytest.raises(ValueError):
        pixel_grid("sixel", 10, 10)


# ------------------------------------------------------- 8 bit and luminance


def test_to_rgb8_rounding_clamp_nan():
    c = np.array(
        [[0.0, 1.0, 0.5], [-0.3, 7.0, np.nan], [0.999, 1 / 255, 0.5 / 255 - 1e-4]], np.float32
    )
    assert to_rgb8(c).tolist() == [[0, 255, 128], [0, 255, 0], [255, 1, 0]]
    assert to_rgb8(c).dtype == np.uint8


@given(hnp.arrays(np.float32, (5, 3), elements=st.floats(-2, 3, width=32)))
def test_to_rgb8_matches_formula(c):
    expected = np.floor(np.clip(c, 0, 1) * np.float32(255) + np.float32(0.5)).astype(np.uint8)
    assert np.array_equal(to_rgb8(c), expected)


def test_luminance_weights_and_clamp():
    c = np.array([RED, GREEN, BLUE, WHITE, (2.0, -1.0, 0.0), (0, 0, 0)], np.float32)
    assert luminance(c) == pytest.approx([0.2126, 0.7152, 0.0722, 1.0, 0.2126, 0.0], abs=1e-6)


@pytest.mark.parametrize(
    "y, n, index",
    [
        (0.0, 10, 0),
        (0.0999, 10, 0),
        (0.1001, 10, 1),
        (0.5, 10, 5),
        (0.4999, 10, 4),
        (0.9999, 10, 9),
        (1.0, 10, 9),
        (0.0, 4, 0),
        (0.25, 4, 1),
        (0.75, 4, 3),
        (1.0, 4, 3),
        (0.5, 1, 0),
        (1.0, 1, 0),
    ],
)
def test_ramp_index_mapping(y, n, index):
    """index = min(floor(Y * n), n - 1)."""
    assert ramp_indices(np.array([y]), n).tolist() == [index]


@given(st.floats(0, 1, width=32), st.integers(1, 80))
def test_ramp_index_property(y, n):
    idx = int(ramp_indices(np.array([y], np.float32), n)[0])
    assert idx == min(math.floor(np.float32(y) * np.float32(n)), n - 1)
    assert 0 <= idx < n


def test_ramps():
    assert len(RAMP_10) == 10
    assert 65 <= len(RAMP_70) <= 70
    for ramp in (RAMP_10, RAMP_70):
        assert " " not in ramp and len(set(ramp)) == len(ramp)
    assert RAMP_10[0] == "." and RAMP_10[-1] == "@"
    assert RAMP_70[0] == "." and RAMP_70[-1] == "$"


# ---------------------------------------------------------------------- ascii


def test_cells_ascii_2x2():
    color, mask = frame(2, 2, {(0, 0): RED, (0, 1): GREEN, (1, 0): (0.55, 0.55, 0.55)})
    cells = cells_ascii(color, mask)
    # Y: red 0.2126 -> 2 ':', green 0.7152 -> 7 '#', grey 0.55 -> 5 '+'
    assert cells.text() == [":#", "+ "]
    assert cells.has_fg.tolist() == [[True, True], [True, False]]
    assert not cells.has_bg.any()
    assert cells.fg[0, 0].tolist() == [255, 0, 0]
    assert cells.fg[0, 1].tolist() == [0, 255, 0]
    assert cells.fg[1, 0].tolist() == [140, 140, 140]
    assert cells.chars.dtype == np.uint32 and cells.fg.dtype == np.uint8


def test_cells_ascii_black_covered_is_not_space():
    color, mask = frame(1, 3, {(0, 0): (0, 0, 0), (0, 1): (-5, -5, -5)})
    assert cells_ascii(color, mask).text() == [".. "]
    assert cells_ascii(color, mask, ramp=RAMP_70).text() == [".. "]


def test_cells_ascii_unclamped_bright_is_last_char():
    color, mask = frame(1, 2, {(0, 0): (3.0, 3.0, 3.0), (0, 1): WHITE})
    assert cells_ascii(color, mask).text() == ["@@"]
    assert cells_ascii(color, mask, ramp=RAMP_70).text() == ["$$"]
    assert cells_ascii(color, mask).fg[0, 0].tolist() == [255, 255, 255]


def test_cells_ascii_long_ramp_index():
    grey = 0.5 + 0.5 / len(RAMP_70)  # mid-bucket: no float boundary issue
    color, mask = frame(1, 1, {(0, 0): (grey, grey, grey)})
    k = math.floor(grey * len(RAMP_70))
    assert cells_ascii(color, mask, ramp=RAMP_70).text() == [RAMP_70[k]]


def test_cells_ascii_no_color():
    color, mask = frame(1, 2, {(0, 0): RED})
    cells = cells_ascii(color, mask, use_color=False)
    assert cells.text() == [": "]
    assert not cells.has_fg.any() and not cells.has_bg.any()


@pytest.mark.parametrize("ramp", ["", " .:", "ab c"])
def test_cells_ascii_bad_ramp(ramp):
    color, mask = frame(1, 1, {(0, 0): RED})
    with pytest.raises(ValueError):
        cells_ascii(color, mask, ramp=ramp)


def test_cells_bad_shapes():
    with pytest.raises(ValueError):
        cells_ascii(np.zeros((2, 2, 3), np.float32), np.zeros((2, 3), bool))
    with pytest.raises(ValueError):
        cells_half(np.zeros((3, 2, 3), np.float32), np.zeros((3, 2), bool))
    with pytest.raises(ValueError):
        cells_braille(np.zeros((4, 3, 3), np.float32), np.zeros((4, 3), bool))


# ----------------------------------------------------------------------- half


def half_2x2():
    """Cells: both covered (red over blue), top only (white), bottom only (green), empty."""
    return frame(4, 2, {(0, 0): RED, (1, 0): BLUE, (0, 1): WHITE, (3, 0): GREEN})


def test_cells_half_2x2():
    cells = cells_half(*half_2x2())
    assert cells.text() == ["▀▀", "▄ "]
    assert cells.has_fg.tolist() == [[True, True], [True, False]]
    assert cells.has_bg.tolist() == [[True, False], [False, False]]
    assert cells.fg[0, 0].tolist() == [255, 0, 0]
    assert cells.bg[0, 0].tolist() == [0, 0, 255]
    assert cells.fg[0, 1].tolist() == [255, 255, 255]
    assert cells.fg[1, 0].tolist() == [0, 255, 0]


def test_cells_half_no_color():
    color, mask = frame(4, 2, {(0, 0): RED, (1, 0): BLUE, (0, 1): WHITE, (3, 0): GREEN})
    mask[3, 1] = False
    cells = cells_half(color, mask, use_color=False)
    assert cells.text() == ["█▀", "▄ "]
    assert not cells.has_fg.any() and not cells.has_bg.any()


@settings(max_examples=60)
@given(st.integers(1, 5), st.integers(1, 6), st.data())
def test_cells_half_matches_reference(rows, cols, data):
    color = data.draw(
        hnp.arrays(np.float32, (2 * rows, cols, 3), elements=st.floats(-0.5, 1.5, width=32))
    )
    mask = data.draw(hnp.arrays(bool, (2 * rows, cols)))
    cells = cells_half(color, mask)
    rgb = to_rgb8(color)
    for r in range(rows):
        for c in range(cols):
            t, b = mask[2 * r, c], mask[2 * r + 1, c]
            ch = chr(cells.chars[r, c])
            assert ch == ("▀" if t else "▄" if b else " ")
            assert cells.has_fg[r, c] == (t or b)
            assert cells.has_bg[r, c] == (t and b)
            if t:
                assert cells.fg[r, c].tolist() == rgb[2 * r, c].tolist()
            elif b:
                assert cells.fg[r, c].tolist() == rgb[2 * r + 1, c].tolist()
            if t and b:
                assert cells.bg[r, c].tolist() == rgb[2 * r + 1, c].tolist()


# -------------------------------------------------------------------- braille


def test_cells_braille_2x2():
    # cell (0,0): dots (0,0) red and (3,1) blue -> bits 0x01|0x80, mean (0.5, 0, 0.5)
    # cell (0,1): dot (1,0) white -> 0x02
    # cell (1,0): all 8 dots green -> 0xff; cell (1,1): empty
    pixels = {(0, 0): RED, (3, 1): BLUE, (1, 2): WHITE}
    pixels.update({(4 + y, x): GREEN for y in range(4) for x in range(2)})
    cells = cells_braille(*frame(8, 4, pixels))
    assert cells.chars.tolist() == [[0x2881, 0x2802], [0x28FF, 0x20]]
    assert cells.text() == ["⢁⠂", "⣿ "]
    assert cells.has_fg.tolist() == [[True, True], [True, False]]
    assert not cells.has_bg.any()
    assert cells.fg[0, 0].tolist() == [128, 0, 128]
    assert cells.fg[0, 1].tolist() == [255, 255, 255]
    assert cells.fg[1, 0].tolist() == [0, 255, 0]


@pytest.mark.parametrize(
    "y, x, bit",
    [
        (0, 0, 0x01),
        (1, 0, 0x02),
        (2, 0, 0x04),
        (0, 1, 0x08),
        (1, 1, 0x10),
        (2, 1, 0x20),
        (3, 0, 0x40),
        (3, 1, 0x80),
    ],
)
def test_cells_braille_dot_bits(y, x, bit):
    cells = cells_braille(*frame(4, 2, {(y, x): WHITE}))
    assert cells.chars.tolist() == [[0x2800 + bit]]


def test_cells_braille_mean_of_clamped():
    cells = cells_braille(*frame(4, 2, {(0, 0): (3.0, 0.0, -1.0), (1, 0): (0.0, 0.0, 1.0)}))
    assert cells.fg[0, 0].tolist() == [128, 0, 128]


def test_cells_braille_no_color():
    cells = cells_braille(*frame(4, 2, {(0, 0): RED}), use_color=False)
    assert cells.text() == ["⠁"]
    assert not cells.has_fg.any()


# ---------------------------------------------------------------------- Cells


def test_cells_blank_and_validation():
    blank = Cells.blank(2, 3)
    assert blank.shape == (2, 3) and blank.text() == ["   ", "   "]
    with pytest.raises(ValueError):
        Cells(
            np.zeros((2, 2), np.uint32),
            np.zeros((2, 2, 3), np.uint8),
            np.zeros((2, 3, 3), np.uint8),
            np.zeros((2, 2), bool),
            np.zeros((2, 2), bool),
        )


# --- quadrant glyphs (lines with the half set) ---


def test_quadrant_patterns():
    from termshade.output.cells import cells_quadrant

    named = {
        (1, 0, 0, 0): "▘",
        (0, 1, 0, 0): "▝",
        (0, 0, 1, 0): "▖",
        (0, 0, 0, 1): "▗",
        (1, 1, 0, 0): "▀",
        (0, 0, 1, 1): "▄",
        (1, 0, 1, 0): "▌",
        (0, 1, 0, 1): "▐",
        (1, 0, 0, 1): "▚",
        (0, 1, 1, 0): "▞",
        (1, 1, 1, 1): "█",
        (0, 1, 1, 1): "▟",
        (1, 0, 1, 1): "▙",
        (1, 1, 1, 0): "▛",
        (1, 1, 0, 1): "▜",
        (0, 0, 0, 0): " ",
    }
    for (tl, tr, bl, br), ch in named.items():
        mask = np.array([[tl, tr], [bl, br]], bool)
        color = np.zeros((2, 2, 3), np.float32)
        color[0, 0] = (1.0, 0.0, 0.0)
        color[1, 1] = (0.0, 0.0, 1.0)
        cells = cells_quadrant(color, mask)
        assert cells.text() == [ch]
        assert cells.has_fg[0, 0] == mask.any() and not cells.has_bg[0, 0]
        if tl and br and not (tr or bl):
            assert tuple(cells.fg[0, 0]) == (128, 0, 128)  # mean of the drawn quarters


def test_line_glyphs_and_grid():
    from termshade.output.glyphs import glyph_set

    def line_glyphs(name, mode):
        return glyph_set(name, mode).name

    assert line_glyphs("half", "wire") == "quadrant" == line_glyphs("half", "cull")
    assert line_glyphs("half", "fill") == "half"
    assert line_glyphs("braille", "wire") == "braille-dots"
    assert line_glyphs("ascii", "cull") == "ramp"
    assert pixel_grid("quadrant", 80, 23, 2.0) == (160, 46, 2.0)
