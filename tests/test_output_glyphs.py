"""Glyph sets as data (termshade.output.glyphs)."""

import numpy as np
import pytest

from termshade.output.cells import cells_half, cells_quadrant
from termshade.output.glyphs import CHOICES, GLYPH_SETS, default_glyphs, glyph_set


@pytest.mark.parametrize("name, across, down, aspect", [
    ("ascii", 1, 1, 2.0), ("half", 1, 2, 1.0), ("braille", 2, 4, 1.0), ("quadrant", 2, 2, 2.0)])
def test_grid_is_cells_times_pixels_per_cell(name, across, down, aspect):
    g = GLYPH_SETS[name]
    assert (g.across, g.down) == (across, down)
    # 7 x 3 cells of aspect 2: pixel aspect = 2 * across / down
    assert g.grid(7, 3, 2.0) == (7 * across, 3 * down, aspect)


def test_line_modes_draw_half_with_quadrants_and_others_unchanged():
    assert glyph_set("half", "wire").name == "quadrant"
    assert glyph_set("half", "cull").name == "quadrant"
    assert glyph_set("half", "shade").name == "half"
    assert glyph_set("braille", "wire").name == "braille"
    assert glyph_set("ascii", "cull").name == "ascii"


def test_unknown_set_is_a_value_error():
    with pytest.raises(ValueError, match="unknown glyph set 'sixel'"):
        glyph_set("sixel")


def test_default_is_half_with_colour_on_utf8_else_ascii():
    assert default_glyphs(16777216) == "half"
    assert default_glyphs(16) == "half"
    assert default_glyphs(0) == "ascii"
    assert default_glyphs(256, utf8=False) == "ascii"


def test_choices_are_known_and_only_ascii_is_plain():
    assert set(CHOICES) <= set(GLYPH_SETS)
    assert [n for n, g in GLYPH_SETS.items() if not g.unicode] == ["ascii"]


def test_cell_functions_are_the_cells_module_ones():
    rng = np.random.default_rng(3)
    color = rng.random((4, 6, 3), dtype=np.float32)
    mask = rng.random((4, 6)) > 0.3
    for name, direct in (("half", cells_half), ("quadrant", cells_quadrant)):
        a = GLYPH_SETS[name].cells(color, mask, True, ".")
        b = direct(color, mask, use_color=True)
        assert np.array_equal(a.chars, b.chars) and np.array_equal(a.fg, b.fg)
        assert np.array_equal(a.has_bg, b.has_bg)
