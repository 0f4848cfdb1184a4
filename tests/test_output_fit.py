"""Fitted block glyphs (termshade.output.fit) and their numpy twin."""

import itertools
import unicodedata

import numpy as np
import pytest

from termshade import kernels
from termshade.output.cells import QUADRANTS
from termshade.output.fit import (
    HALF_TABLE,
    OCTANTS,
    SEXTANTS,
    cells_octant,
    cells_quadrant_fit,
    cells_sextant,
    downsample,
    fit_cells,
    on_background,
    split_patterns,
    sub_pixels,
)
from termshade.plain.fit import best_splits


def _cell(values, across, down):
    """One cell's frame from its sub-pixel colours, row by row: (down, across, 3)."""
    return np.asarray(values, np.float32).reshape(down, across, 3)


def _byte(v):
    return int(np.floor(255 * np.float32(v) + 0.5))


# --- code points ---


def test_sextants_follow_their_unicode_names():
    for pattern in range(64):
        code = int(SEXTANTS[pattern])
        if 0x1FB00 <= code <= 0x1FB3B:
            digits = unicodedata.name(chr(code)).removeprefix("BLOCK SEXTANT-")
            assert sum(1 << (int(d) - 1) for d in digits) == pattern
    assert [int(SEXTANTS[p]) for p in (0, 21, 42, 63)] == [0x20, 0x258C, 0x2590, 0x2588]
    assert sorted(int(c) for c in SEXTANTS if c >= 0x1FB00) == list(range(0x1FB00, 0x1FB3C))


def test_octants_run_in_pattern_order_over_the_ones_unicode_16_names():
    older = [p for p in range(256) if not 0x1CD00 <= OCTANTS[p] <= 0x1CDE5]
    assert older == [
        0,
        1,
        2,
        3,
        5,
        10,
        15,
        20,
        40,
        63,
        64,
        80,
        85,
        90,
        95,
        128,
        160,
        165,
        170,
        175,
        192,
        240,
        245,
        250,
        252,
        255,
    ]
    named = [int(OCTANTS[p]) for p in range(256) if p not in older]
    assert named == list(range(0x1CD00, 0x1CDE6))
    # anchors from UnicodeData 16.0: BLOCK OCTANT-3, -23, -5, -2345678
    assert [int(OCTANTS[p]) for p in (4, 6, 16, 254)] == [0x1CD00, 0x1CD01, 0x1CD09, 0x1CDE5]
    assert len(set(OCTANTS.tolist())) == 256


def test_octant_patterns_of_older_characters():
    expected = {
        0b00000101: 0x2598,
        0b10100000: 0x2597,  # quadrants: octants 1, 3; 6, 8
        0b11111111: 0x2588,
        0b00001111: 0x2580,
        0b11110000: 0x2584,
        0b01010101: 0x258C,
        0b10101010: 0x2590,
        0b10100101: 0x259A,
        0b01011010: 0x259E,
        0b11000000: 0x2582,
        0b11111100: 0x2586,
        0b00000011: 0x1FB82,
        0b00111111: 0x1FB85,
        0b00000001: 0x1CEA8,
        0b00000010: 0x1CEAB,
        0b01000000: 0x1CEA3,
        0b10000000: 0x1CEA0,
        0b00010100: 0x1FBE6,
        0b00101000: 0x1FBE7,
    }
    for pattern, code in expected.items():
        assert int(OCTANTS[pattern]) == code, hex(pattern)
    assert list(HALF_TABLE) == [0x20, 0x2580, 0x2584, 0x2588]


# --- the fit ---


def test_two_colour_sextant_gets_its_split_and_zero_error():
    red, blue = (0.8, 0.1, 0.1), (0.1, 0.2, 0.9)
    for pattern in range(1, 63):
        values = [red if pattern >> i & 1 else blue for i in range(6)]
        pat, fg, bg, err = best_splits(np.asarray([values], np.float64))
        a, b = (red, blue) if pattern & 1 else (blue, red)
        assert pat[0] in (pattern, 63 ^ pattern) and pat[0] & 1
        assert err[0] == pytest.approx(0, abs=1e-12)
        np.testing.assert_allclose(fg[0], a)
        np.testing.assert_allclose(bg[0], b)
        cells = cells_sextant(_cell(values, 2, 3), np.ones((3, 2), bool))
        assert cells.chars[0, 0] == SEXTANTS[pat[0]]
        assert tuple(cells.fg[0, 0]) == tuple(_byte(v) for v in a)
        assert tuple(cells.bg[0, 0]) == tuple(_byte(v) for v in b)
        assert cells.has_fg[0, 0] and cells.has_bg[0, 0]


def test_quadrant_means_by_hand():
    # grey 0, 0 / 0.4, 1: {TL, TR, BL} vs {BR} has error 2 (0.4/3)^2 + (0.8/3)^2 = 0.1067
    # per channel, below {TL, TR} vs {BL, BR} (2 * 0.3^2 = 0.18): pattern 1+2+4, ▛
    grey = [(v, v, v) for v in (0.0, 0.0, 0.4, 1.0)]
    cells = cells_quadrant_fit(_cell(grey, 2, 2), np.ones((2, 2), bool))
    assert cells.chars[0, 0] == 0x259B
    assert tuple(cells.fg[0, 0]) == (34,) * 3  # floor(255 * 0.4 / 3 + 0.5)
    assert tuple(cells.bg[0, 0]) == (255,) * 3
    _, _, _, err = best_splits(np.asarray([grey], np.float64))
    assert err[0] == pytest.approx(3 * (2 * (0.4 / 3) ** 2 + (0.8 / 3) ** 2))


@pytest.mark.parametrize("n", [2, 4, 6, 8])
def test_best_split_is_the_brute_force_minimum(n):
    rng = np.random.default_rng(n)
    samples = rng.random((40, n, 3))
    pat, fg, bg, err = best_splits(samples)
    for cell, p, e in zip(samples, pat, err, strict=True):
        errors = []
        for bits in itertools.product((0, 1), repeat=n):
            a = np.array(bits, bool)
            errors.append(
                sum(((cell[s] - cell[s].mean(axis=0)) ** 2).sum() for s in (a, ~a) if s.any())
            )
        assert e == pytest.approx(min(errors), abs=1e-9)
        on = (p >> np.arange(n)) & 1
        assert on[0] == 1


def test_patterns_are_the_full_one_then_gray_code():
    p = split_patterns(4)
    assert p[0] == 15 and sorted(p.tolist()) == [1, 3, 5, 7, 9, 11, 13, 15]
    # a Gray code from pattern 1, with the full pattern taken out (one step of two bits)
    assert p[1] == 1
    steps = [bin(int(a) ^ int(b)).count("1") for a, b in zip(p[1:-1], p[2:], strict=True)]
    assert sorted(steps) == [1] * (len(steps) - 1) + [2]


def test_uniform_cell_is_one_full_block():
    color = np.full((4, 2, 3), 0.5, np.float32)
    cells = cells_octant(color, np.ones((4, 2), bool))
    assert cells.chars[0, 0] == 0x2588 and cells.has_fg[0, 0] and not cells.has_bg[0, 0]
    assert tuple(cells.fg[0, 0]) == (128, 128, 128)


def test_partly_covered_cell_keeps_the_default_background():
    color = _cell([(1, 0, 0), (0, 1, 0), (0, 0, 1), (0.5, 0.5, 0.5), (1, 1, 1), (0, 0, 0)], 2, 3)
    mask = np.array([[True, False], [True, False], [False, False]])
    cells = cells_sextant(color, mask)
    assert cells.chars[0, 0] == SEXTANTS[0b000101]
    assert cells.has_fg[0, 0] and not cells.has_bg[0, 0]
    assert tuple(cells.fg[0, 0]) == (128, 0, 128)  # mean of red and blue
    empty = cells_sextant(color, np.zeros((3, 2), bool))
    assert empty.chars[0, 0] == 0x20 and not empty.has_fg[0, 0]


def test_without_colour_the_coverage_pattern():
    rng = np.random.default_rng(1)
    mask = rng.random((8, 6)) > 0.5
    cells = fit_cells(rng.random((8, 6, 3)), mask, 2, 4, OCTANTS, use_color=False)
    bits = (sub_pixels(mask, 2, 4).astype(int) << np.arange(8)).sum(axis=2)
    assert np.array_equal(cells.chars, OCTANTS[bits])
    assert not cells.has_fg.any() and not cells.has_bg.any()


@pytest.mark.parametrize(
    "across, down, table", [(2, 2, QUADRANTS), (2, 3, SEXTANTS), (2, 4, OCTANTS)]
)
def test_kernel_and_twin_agree(across, down, table):
    rng = np.random.default_rng(7)
    h, w = 12 * down, 10 * across
    color = (rng.random((h, w, 3)) * 1.4 - 0.2).astype(np.float32)
    color[:down, :across] = 0.3  # a uniform cell
    color[0, 2] = np.nan
    mask = rng.random((h, w)) > 0.15
    mask[: 2 * down] = True
    out = {}
    for choice in ("numba", "plain"):
        with kernels.forced(choice):
            out[choice] = fit_cells(color, mask, across, down, table)
    for name in ("chars", "fg", "bg", "has_fg", "has_bg"):
        np.testing.assert_array_equal(
            getattr(out["numba"], name), getattr(out["plain"], name), err_msg=name
        )


# --- supersampling and a known background ---


def test_downsample_by_hand():
    color = np.zeros((2, 4, 3), np.float32)
    color[:, :2] = [[0.2, 0.4, 0.6], [0.4, 0.4, 0.4]][0]
    color[1, 0] = (1.0, 1.0, 1.0)
    mask = np.array([[True, True, True, False], [True, False, False, False]])
    depth = np.array([[3, 2, 5, 9], [1, 9, 9, 9]], np.float32)
    face = np.array([[7, 8, 4, -1], [6, -1, -1, -1]], np.int32)
    c, m, d, f = downsample(color, mask, depth, face, 2)
    assert m.tolist() == [[True, False]]  # 3 of 4 samples; 1 of 4
    np.testing.assert_allclose(c[0, 0], (np.array([0.2, 0.4, 0.6]) * 2 + 1.0) / 3)
    np.testing.assert_allclose(c[0, 1], 0.0)  # the uncovered samples' colour
    assert d[0, 0] == 1 and f[0, 0] == 6 and d[0, 1] == np.inf and f[0, 1] == -1
    c, m, _, _ = downsample(color, mask, depth, face, 2, background=(1.0, 0.0, 0.0))
    assert m.tolist() == [[True, True]]
    np.testing.assert_allclose(c[0, 1], [0.75, 0.0, 0.0])  # 1 covered black + 3 red


def test_on_background_makes_edge_cells_two_colour():
    color = np.full((2, 4, 3), 0.6, np.float32)
    mask = np.array([[True, False, False, False], [True, False, False, False]])
    c, m = on_background(color, mask, 1, 2, (0.0, 0.0, 0.0))
    assert m.tolist() == [[True, False, False, False]] * 2
    cells = cells_quadrant_fit(*on_background(color, mask, 2, 2, (0.0, 0.0, 0.0)))
    assert cells.chars[0, 0] == 0x258C and cells.has_bg[0, 0]  # ▌ over explicit black
    assert tuple(cells.bg[0, 0]) == (0, 0, 0) and cells.chars[0, 1] == 0x20
