"""Glyph sets as data (termshade.output.glyphs)."""

import numpy as np
import pytest

from termshade.errors import UsageError
from termshade.output.cells import cells_half
from termshade.output.fit import cells_octant, cells_quadrant_fit, cells_sextant
from termshade.output.glyphs import (
    CHOICES,
    GLYPH_SETS,
    default_glyphs,
    glyph_set,
    sextant_terminal,
    showable,
)


@pytest.mark.parametrize(
    "name, across, down, aspect",
    [
        ("ascii", 4, 8, 1.0),
        ("ramp", 1, 1, 2.0),
        ("half", 1, 2, 1.0),
        ("braille", 2, 4, 1.0),
        ("quadrant", 2, 2, 2.0),
        ("sextant", 2, 3, 4 / 3),
        ("octant", 2, 4, 1.0),
        ("mosaic", 4, 12, 2 / 3),
        ("wedge", 4, 12, 2 / 3),
    ],
)
def test_grid_is_cells_times_pixels_per_cell(name, across, down, aspect):
    g = GLYPH_SETS[name]
    assert (g.across, g.down) == (across, down)
    # 7 x 3 cells of aspect 2: pixel aspect = 2 * across / down
    assert g.grid(7, 3, 2.0) == (7 * across, 3 * down, aspect)


def test_line_modes_draw_half_with_quadrants_and_others_unchanged():
    assert glyph_set("half", "wire").name == "quadrant"
    assert glyph_set("half", "cull").name == "quadrant"
    assert glyph_set("half", "shade").name == "half"
    assert glyph_set("braille", "wire").name == "braille-dots"
    assert glyph_set("braille", "shade").name == "braille"
    assert glyph_set("ascii", "cull").name == "ramp"  # a line is thinner than a glyph
    assert glyph_set("ascii", "shade").name == "ascii"


def test_unknown_set_is_a_value_error():
    with pytest.raises(ValueError, match="unknown glyph set 'sixel'"):
        glyph_set("sixel")


def test_default_is_half_with_colour_on_utf8_else_ascii():
    plain = {"TERM": "xterm-256color"}
    assert default_glyphs(16777216, env=plain) == "half"
    assert default_glyphs(16, env=plain) == "half"
    assert default_glyphs(0, env=plain) == "ramp"
    assert default_glyphs(0, utf8=False, env=plain) == "ramp"
    assert default_glyphs(256, utf8=False, env=plain) == "ascii"


@pytest.mark.parametrize(
    "env, name",
    [
        ({"TERM": "xterm-kitty"}, "kitty"),
        ({"KITTY_WINDOW_ID": "1", "TERM": "xterm"}, "kitty"),
        ({"TERM": "foot"}, "foot"),
        ({"TERM": "foot-extra"}, "foot"),
        ({"TERM": "xterm-256color", "VTE_VERSION": "7600"}, "VTE"),
        ({"TERM": "xterm-256color", "WEZTERM_PANE": "0"}, "WezTerm"),
        ({"TERM_PROGRAM": "WezTerm"}, "WezTerm"),
        ({"TERM": "contour"}, "Contour"),
        ({"TERM": "xterm-ghostty"}, "Ghostty"),
        ({"TERM_PROGRAM": "ghostty"}, "Ghostty"),
        ({"TERM": "xterm-256color"}, None),
        ({"TERM": "alacritty"}, None),
        ({"TERM": "linux"}, None),
        # inside tmux the outer terminal is not known, whatever leaked into the environment
        ({"TERM": "tmux-256color", "KITTY_WINDOW_ID": "1"}, None),
        ({"TERM": "screen-256color", "VTE_VERSION": "7600"}, None),
        ({"TERM": "xterm-kitty", "TMUX": "/tmp/tmux-0/default,1,0"}, None),
    ],
)
def test_sextant_terminals_from_the_environment(env, name):
    assert sextant_terminal(env) == name
    assert default_glyphs(16777216, env=env) == ("sextant" if name else "half")
    assert default_glyphs(16777216, env=env, still=True) == ("mosaic" if name else "half")
    assert default_glyphs(256, env=env, still=True) == ("mosaic" if name else "half")
    assert default_glyphs(16, env=env, still=True) == ("sextant" if name else "half")
    assert default_glyphs(16777216, env=env, terminal=False) == "half"  # a file


def test_termshade_glyphs_overrides_the_default():
    assert default_glyphs(16777216, env={"TERMSHADE_GLYPHS": "octant"}) == "octant"
    assert default_glyphs(0, env={"TERMSHADE_GLYPHS": "half", "TERM": "foot"}) == "half"
    with pytest.raises(UsageError, match="TERMSHADE_GLYPHS=sixel is not a glyph set"):
        default_glyphs(16777216, env={"TERMSHADE_GLYPHS": "sixel"})


def test_showable_drops_sextants_and_octants_where_unknown():
    order = ("half", "quadrant", "sextant", "mosaic", "wedge", "octant", "ramp", "braille")
    assert showable(order, env={"TERM": "xterm-kitty"}) == order
    assert "wedge" not in showable(order, env={"TERM": "foot"})  # wedges not seen there
    assert showable(order, "wedge", env={"TERM": "foot"}) == order
    assert showable(order, env={"TERM": "tmux-256color"}) == ("half", "quadrant", "ramp", "braille")
    assert showable(order, "octant", env={"TERM": "xterm"}) == (
        "half",
        "quadrant",
        "octant",
        "ramp",
        "braille",
    )


def test_choices_are_known_and_only_the_ramp_is_plain():
    assert set(CHOICES) <= set(GLYPH_SETS)
    assert [n for n, g in GLYPH_SETS.items() if not g.unicode] == ["ramp", "ascii"]


def test_cell_functions_are_the_cells_module_ones():
    rng = np.random.default_rng(3)
    color = rng.random((24, 6, 3), dtype=np.float32)
    mask = rng.random((24, 6)) > 0.3
    for name, direct in (
        ("half", cells_half),
        ("quadrant", cells_quadrant_fit),
        ("sextant", cells_sextant),
        ("octant", cells_octant),
    ):
        a = GLYPH_SETS[name].cells(color, mask, True, ".")
        b = direct(color, mask, use_color=True)
        assert np.array_equal(a.chars, b.chars) and np.array_equal(a.fg, b.fg)
        assert np.array_equal(a.has_bg, b.has_bg)


def test_the_cli_and_the_viewer_know_every_glyph_set():
    from termshade.cli.options import GLYPH_CHOICES
    from termshade.output.glyphs import CHOICES, GLYPH_SETS
    from termshade.viewer.state import GLYPH_ORDER

    assert GLYPH_CHOICES == CHOICES  # written out there so that --help needs no numpy
    assert sorted(GLYPH_ORDER) == sorted(CHOICES) and set(CHOICES) <= set(GLYPH_SETS)
