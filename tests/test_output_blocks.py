"""Block elements beside the sextants (output/blocks.py): masks by hand, the table,
and edges the sextants' thirds cannot draw."""

import numpy as np
import pytest

from termshade.output.blocks import (
    QUADRANTS,
    block_codes,
    block_mask,
    mosaic_shapes,
    sextant_mask,
)
from termshade.output.cells import SPACE
from termshade.output.fit import SEXTANTS
from termshade.output.shapes import cells_shapes


@pytest.mark.parametrize(
    "code, rows, cols",
    [
        (0x2581, slice(21, 24), slice(0, 16)),  # lower 1/8: the last 3 of 24 rows
        (0x2585, slice(9, 24), slice(0, 16)),  # lower 5/8: 15 rows
        (0x2587, slice(3, 24), slice(0, 16)),  # lower 7/8
        (0x258F, slice(0, 24), slice(0, 2)),  # left 1/8: 2 of 16 columns
        (0x258A, slice(0, 24), slice(0, 12)),  # left 3/4
        (0x2594, slice(0, 3), slice(0, 16)),  # upper 1/8
        (0x2595, slice(0, 24), slice(14, 16)),  # right 1/8
        (0x2580, slice(0, 12), slice(0, 16)),  # upper half
        (0x2597, slice(12, 24), slice(8, 16)),  # quadrant lower right
    ],
)
def test_block_masks_by_hand(code, rows, cols):
    want = np.zeros((24, 16))
    want[rows, cols] = 1
    assert np.array_equal(block_mask(code, 16, 24), want)


def test_quadrant_masks_are_their_quarters():
    # ▚ (U+259A): upper left and lower right
    m = block_mask(0x259A, 16, 24)
    assert m[:12, :8].all() and m[12:, 8:].all() and m.sum() == 2 * 12 * 8
    assert len(QUADRANTS) == 10
    with pytest.raises(ValueError, match="not one of the block elements"):
        block_mask(0x2588, 16, 24)  # the full block is a sextant pattern


def test_the_blocks_are_what_sextants_cannot_draw():
    codes = block_codes()
    assert len(codes) == len(set(codes)) == 26
    assert not set(codes) & set(SEXTANTS.tolist())  # no ▌ ▐ █ twice
    masks = {tuple(sextant_mask(p, 16, 24).ravel()) for p in range(64)}
    assert not any(tuple(block_mask(c, 16, 24).ravel()) in masks for c in codes)


def test_the_table_holds_the_sextants_then_the_blocks():
    sh = mosaic_shapes()
    assert sh.codes[0] == SPACE and (sh.codes[:64] == SEXTANTS).all()
    assert sh.codes[64:].tolist() == block_codes()
    assert (sh.across, sh.down, sh.whole_from) == (4, 12, 0.9)
    # ink per sample: lower 5/8 is 7.5 of 12 sample rows, the middle row half inked
    ink = sh.ink[64 + block_codes().index(0x2585)].reshape(12, 4)
    assert ink[:4].sum() == 0 and ink[5:].min() == 1 and ink[4] == pytest.approx(0.5)


@pytest.mark.parametrize("code", [0x2582, 0x2586, 0x258E, 0x258A, 0x2580, 0x2599])
def test_an_edge_off_the_sextant_grid_is_drawn_as_its_block(code):
    # a cell coloured as the block draws it, copper over blue: the fit finds the block
    # (or its complement with the colours swapped, when that is in the set too). The
    # edges lie between sample rows or columns: lower 1/4 and 3/4 are 3 and 9 of the 12
    # rows, left 1/4 and 3/4 1 and 3 of the 4 columns. (An edge inside a sample, as at
    # 5/8, is seen only blurred and ties with its neighbours.)
    sh = mosaic_shapes()
    codes = sh.codes.tolist()
    ink = sh.ink[codes.index(code)].reshape(12, 4)
    copper, blue = np.array([0.8, 0.45, 0.2]), np.array([0.1, 0.2, 0.7])
    color = (ink[..., None] * copper + (1 - ink[..., None]) * blue).astype(np.float32)
    cells = cells_shapes(color, np.ones((12, 4), bool), sh)
    got = int(cells.chars[0, 0])
    fg, bg = cells.fg[0, 0].astype(int), cells.bg[0, 0].astype(int)
    if got != code:  # the complement: its ink is the other side
        assert np.array_equal(sh.ink[codes.index(got)], 1 - sh.ink[codes.index(code)])
        fg, bg = bg, fg
    assert np.abs(fg - 255 * copper).max() <= 1 and np.abs(bg - 255 * blue).max() <= 1


def test_with_the_background_unknown_the_coverage_picks_the_eighth():
    # the model covers the lower 2/8 of the cell (3 of 12 sample rows): ▂ over the
    # terminal's own background, not a sextant's third
    mask = np.zeros((12, 4), bool)
    mask[9:] = True
    cells = cells_shapes(np.full((12, 4, 3), 0.5, np.float32), mask, mosaic_shapes())
    assert int(cells.chars[0, 0]) == 0x2582
    assert cells.has_fg[0, 0] and not cells.has_bg[0, 0]


def test_a_nearly_covered_cell_keeps_its_two_colours():
    # the lid's knob over the teapot's body: dark in the top third, light below, one
    # corner sample of 48 uncovered; drawn with the two colours (the sextant row), not
    # as one solid block of their mean
    color = np.zeros((12, 4, 3), np.float32)
    color[:4] = 0.1
    color[4:] = 0.7
    mask = np.ones((12, 4), bool)
    mask[0, 0] = False
    cells = cells_shapes(color, mask, mosaic_shapes())
    code = int(cells.chars[0, 0])
    assert code in (int(SEXTANTS[0b000011]), int(SEXTANTS[0b111100]))
    assert cells.has_fg[0, 0] and cells.has_bg[0, 0]
