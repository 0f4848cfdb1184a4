"""Sextants with the smooth mosaics' wedges (output/wedges.py): geometry from the
Unicode names, hand-computed areas, and the fit of a diagonal edge."""

import numpy as np
import pytest

from termshade.output.blocks import block_codes, sextant_mask
from termshade.output.cells import SPACE
from termshade.output.fit import SEXTANTS
from termshade.output.palette import for_depth
from termshade.output.shapes import cells_shapes
from termshade.output.wedges import (
    FIRST,
    LAST,
    wedge_geometry,
    wedge_mask,
    wedge_shapes,
)

W0 = 64 + 26  # the first wedge's row: after the sextants and the block elements


@pytest.mark.parametrize(
    "code, area",
    [
        # LOWER LEFT ... LOWER MIDDLE LEFT TO LOWER CENTRE: legs 1/3 and 1/2: 1/12
        (0x1FB3C, 1 / 12),
        # LOWER LEFT ... LOWER MIDDLE LEFT TO LOWER RIGHT: legs 1/3 and 1: 1/6
        (0x1FB3D, 1 / 6),
        # LOWER LEFT ... UPPER LEFT TO LOWER CENTRE: legs 1 and 1/2: 1/4
        (0x1FB40, 1 / 4),
        # UPPER LEFT ... UPPER MIDDLE LEFT TO UPPER CENTRE: 1/12
        (0x1FB57, 1 / 12),
        # UPPER RIGHT ... UPPER MIDDLE LEFT TO LOWER MIDDLE RIGHT: above y = 1/3 + x/3,
        # the integral of 1/3 + x/3 over [0, 1]: 1/2
        (0x1FB67, 1 / 2),
        # LOWER RIGHT ... LOWER MIDDLE LEFT TO UPPER MIDDLE RIGHT: below y = 2/3 - x/3: 1/2
        (0x1FB46, 1 / 2),
    ],
)
def test_wedge_areas_by_hand(code, area):
    assert wedge_mask(code, 48, 72).mean() == pytest.approx(area, abs=2e-3)


def test_every_wedge_name_is_read_and_pairs_fill_the_cell():
    for code in range(FIRST, LAST + 1):
        start, end, corner = wedge_geometry(code)
        assert start != end and 0 < wedge_mask(code, 16, 24).mean() < 1
    # the 44 wedges are 22 lines, each with the two sides: together the cell
    lines: dict[frozenset, list[int]] = {}
    for code in range(FIRST, LAST + 1):
        start, end, _ = wedge_geometry(code)
        lines.setdefault(frozenset((start, end)), []).append(code)
    assert len(lines) == 22 and all(len(pair) == 2 for pair in lines.values())
    for a, b in lines.values():
        together = wedge_mask(a, 16, 24) + wedge_mask(b, 16, 24)
        assert together == pytest.approx(np.ones((24, 16)), abs=1e-9), (hex(a), hex(b))
    with pytest.raises(ValueError, match="not a wedge"):
        wedge_geometry(0x1FB68)


def test_sextant_masks_are_the_blocks():
    m = sextant_mask(0b100001, 4, 6)  # sub-cells 1 (top left) and 6 (bottom right)
    assert m[:2, :2].all() and m[4:, 2:].all() and m.sum() == 8


def test_the_table_holds_the_sextants_the_blocks_then_the_wedges():
    from termshade.output.shapes import TIE
    from termshade.output.wedges import WEDGE_BIAS

    sh = wedge_shapes()
    assert sh.bias[0] == 0 and (sh.bias[1:W0] == np.float32(TIE)).all()
    assert sh.bias[W0:] == pytest.approx(np.full(44, TIE + WEDGE_BIAS))
    assert sh.codes[0] == SPACE and (sh.codes[:64] == SEXTANTS).all()
    assert sh.codes[64:W0].tolist() == block_codes()
    assert sh.codes[W0:].tolist() == list(range(FIRST, LAST + 1))
    assert (sh.across, sh.down, sh.whole_from) == (4, 12, 0.9)


def test_a_diagonal_edge_is_drawn_as_its_wedge():
    # a cell of 4 x 12 samples split along 1FB3D's line, orange below, blue above:
    # the fit picks 1FB3D or its complement 1FB53 with the colours swapped
    sh = wedge_shapes()
    ink = sh.ink[W0 + 0x1FB3D - FIRST].reshape(12, 4)
    orange, blue = np.array([0.9, 0.5, 0.1]), np.array([0.1, 0.2, 0.8])
    color = (ink[..., None] * orange + (1 - ink[..., None]) * blue).astype(np.float32)
    cells = cells_shapes(color, np.ones((12, 4), bool), sh)
    code = int(cells.chars[0, 0])
    assert code in (0x1FB3D, 0x1FB53)
    ink_colour = cells.fg[0, 0] if code == 0x1FB3D else cells.bg[0, 0]
    assert ink_colour[0] > ink_colour[2]  # the wedge's side is the orange one


def test_with_the_background_unknown_a_partial_cell_draws_its_coverage():
    # the model covers the lower left triangle of the cell: a wedge over the default
    sh = wedge_shapes()
    ink = sh.ink[W0 + 0x1FB40 - FIRST].reshape(12, 4)
    cells = cells_shapes(np.full((12, 4, 3), 0.5, np.float32), ink > 0.5, sh)
    assert int(cells.chars[0, 0]) == 0x1FB40
    assert cells.has_fg[0, 0] and not cells.has_bg[0, 0]


def test_wedges_in_256_colours_use_palette_colours():
    sh = wedge_shapes()
    pal = for_depth(256)
    rng = np.random.default_rng(1)
    color = rng.random((24, 16, 3)).astype(np.float32)
    cells = cells_shapes(color, np.ones((24, 16), bool), sh, palette=pal)
    known = {tuple(c) for c in pal.rgb.tolist()}
    assert {tuple(c) for c in cells.bg.reshape(-1, 3).tolist()} <= known
    assert {tuple(c) for c in cells.fg[cells.has_fg].tolist()} <= known


def test_wedge_angles_on_screen_by_hand():
    from termshade.output.wedges import wedge_angle

    # LOWER MIDDLE LEFT (0, 2/3) to LOWER RIGHT (1, 1): rises 1/3 of a cell twice as
    # high as wide over its width, atan(2/3) = 33.69 degrees (y down)
    assert np.degrees(wedge_angle(0x1FB3D)) == pytest.approx(33.690, abs=1e-3)
    # UPPER LEFT (0, 0) to LOWER CENTRE (1/2, 1): atan(2 / 0.5) = 75.96 degrees
    assert np.degrees(wedge_angle(0x1FB40)) == pytest.approx(75.964, abs=1e-3)
    # UPPER MIDDLE LEFT (0, 1/3) to UPPER CENTRE (1/2, 0): 180 - atan(4/3) = 126.87
    assert np.degrees(wedge_angle(0x1FB57)) == pytest.approx(126.870, abs=1e-3)


def test_edge_angles_of_steps():
    from termshade.output.shapes import edge_angles

    left_right = np.tile([0.0, 0.0, 1.0, 1.0], 6)  # 4 x 6 samples, a vertical edge
    top_bottom = np.repeat([0.0, 0.0, 0.0, 1.0, 1.0, 1.0], 4)  # a level edge
    flat = np.full(24, 0.5)
    angles = edge_angles(np.stack([left_right, top_bottom, flat]), 4, 6)
    assert np.degrees(angles[0]) == pytest.approx(90.0, abs=1e-4)
    assert np.degrees(angles[1]) == pytest.approx(0.0, abs=1e-4) or np.degrees(
        angles[1]
    ) == pytest.approx(180.0, abs=1e-4)
    assert np.isnan(angles[2])


def test_a_level_edge_through_a_cell_is_a_block_not_a_tooth():
    # the model covers the lower third of a cell (4 of its 12 sample rows), the
    # background unknown: a sloped wedge of about that area could win on coverage; the
    # edge is level, more than ANGLE_TOLERANCE from every wedge's slope (the shallowest
    # is 34 degrees), so the sextant pattern of the lower row draws it; the lower half
    # (6 rows) is the block element, not the sloped wedge through the middle
    sh = wedge_shapes()
    for rows, want in ((4, int(SEXTANTS[0b110000])), (6, 0x2584)):
        mask = np.zeros((12, 4), bool)
        mask[12 - rows :] = True
        cells = cells_shapes(np.full((12, 4, 3), 0.6, np.float32), mask, sh)
        assert int(cells.chars[0, 0]) == want
