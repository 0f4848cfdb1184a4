"""Glyph shapes fitted with two colours (output/shapes.py): the least-squares rule,
hand-computed on tiny cells, the ASCII and braille tables, and whole frames."""

import numpy as np
import pytest

from termshade.output.cells import BRAILLE_BASE, SPACE
from termshade.output.palette import for_depth, oklab_float
from termshade.output.shapes import (
    BRAILLE_DOT_RADIUS,
    CHUNK,
    ascii_shapes,
    braille_shapes,
    cells_shapes,
    fit_coverage,
    fit_shapes,
    shapes_from_masks,
)

# A cell of 1 x 2 samples (top, bottom), each of 2 fine pixels side by side.
# "A": top (1, 1), bottom (0.5, 0.5); "B": the top half exactly.
MASKS = np.array(
    [
        [[0.0, 0.0], [0.0, 0.0]],  # space
        [[1.0, 1.0], [0.5, 0.5]],  # A
        [[1.0, 1.0], [0.0, 0.0]],  # B
    ]
)
CODES = np.array([SPACE, ord("A"), ord("B")], np.uint32)


def tiny(glyphs=(0, 1, 2)):
    return shapes_from_masks("tiny", CODES[list(glyphs)], MASKS[list(glyphs)], 1, 2)


def grey(top, bottom):
    return np.array([[[top] * 3, [bottom] * 3]], np.float32)  # (1 cell, 2 samples, 3)


def test_the_gram_of_a_soft_glyph_by_hand():
    sh = tiny()
    assert sh.ink[1].tolist() == [1.0, 0.5]
    # G0 = (1 + 1 + .25 + .25) / 2, G1 = (.25 + .25) / 2, G2 = (.25 + .25) / 2
    assert sh.gram[1] == pytest.approx([1.25, 0.25, 0.25])
    assert sh.gram[2] == pytest.approx([1.0, 0.0, 1.0])
    # M+ of [[1.25, .25], [.25, .25]]: det 0.25, inverse [[1, -1], [-1, 5]]
    assert sh.inverse[1] == pytest.approx([1.0, -1.0, 5.0])
    # the space: M = [[0, 0], [0, 2]], M+ = [[0, 0], [0, 0.5]]
    assert sh.inverse[0] == pytest.approx([0.0, 0.0, 0.5])


def test_a_glyph_whose_best_colours_leave_the_range_is_measured_clamped():
    # white over black with only the space and A: unclamped A wants f = 1, b = -1
    # (error 0). b clamps to 0; f is solved again for it: f = (RA - G1 b) / G0 =
    # 1 / 1.25 = 0.8, E = Q - 2 f RA + G0 f^2 = 1 - 1.6 + 0.8 = 0.2 per channel (0.25
    # with f left at 1), below the space's 0.5
    index, fg, bg = fit_shapes(grey(1.0, 0.0), tiny((0, 1)))
    assert index.tolist() == [1]
    assert fg[0] == pytest.approx([0.8] * 3) and bg[0].tolist() == [0.0, 0.0, 0.0]


def test_the_exact_shape_wins_with_its_colours():
    index, fg, bg = fit_shapes(grey(0.8, 0.2), tiny())
    assert index.tolist() == [2]
    assert fg[0] == pytest.approx([0.8] * 3) and bg[0] == pytest.approx([0.2] * 3)


def test_a_uniform_cell_is_a_space_in_its_colour():
    index, _, bg = fit_shapes(grey(0.4, 0.4), tiny())
    assert index.tolist() == [0]
    assert bg[0] == pytest.approx([0.4] * 3)


def test_masks_must_start_with_an_empty_space():
    with pytest.raises(ValueError, match="space first"):
        shapes_from_masks("bad", CODES[[1, 0]], MASKS[[1, 0]], 1, 2)
    with pytest.raises(ValueError, match="do not fit"):
        shapes_from_masks("bad", CODES, MASKS, 1, 3)


def test_fitting_in_chunks_equals_fitting_each_cell():
    rng = np.random.default_rng(3)
    samples = rng.random((2 * CHUNK + 5, 32, 3), dtype=np.float32)
    sh = ascii_shapes()
    index, fg, bg = fit_shapes(samples, sh)
    for i in (0, CHUNK - 1, CHUNK, 2 * CHUNK + 4):
        one = fit_shapes(samples[i : i + 1], sh)
        # the same glyph; colours to float rounding (BLAS sums a batch in its own order)
        assert one[0][0] == index[i]
        assert one[1][0] == pytest.approx(fg[i], abs=1e-5)
        assert one[2][0] == pytest.approx(bg[i], abs=1e-5)


def test_coverage_picks_the_shape_of_the_covered_samples():
    sh = tiny()
    # fine error G0 - 2 sum a_i w_i: (1, 0): A 1.25 - 2 = -0.75, B 1 - 2 = -1: B;
    # (1, 0.6): A 1.25 - 2.6 = -1.35, B -1: A; nothing covered: the space
    assert fit_coverage(np.array([[1.0, 0.0], [0.0, 0.0], [1.0, 0.6]]), sh).tolist() == [2, 0, 1]


def test_tone_matches_each_samples_mean_ink():
    # C: ink on the left fine pixel of the top sample only, a = (0.5, 0): G0 = 0.5,
    # sum a^2 = 0.25. A grey of 0.5 on the top sample: fine error 0.5 - 2 * 0.25 = 0,
    # no better than the space; by tone 0.25 - 0.5 = -0.25: C
    masks = np.array([[[0.0, 0.0], [0.0, 0.0]], [[1.0, 0.0], [0.0, 0.0]]])
    sh = shapes_from_masks("c", CODES[:2], masks, 1, 2)
    w = np.array([[0.5, 0.0]])
    assert fit_coverage(w, sh).tolist() == [0]
    assert fit_coverage(w, sh, tone=True).tolist() == [1]


# -------------------------------------------------------------------- the tables


def test_ascii_table_is_printable_ascii_from_the_font():
    sh = ascii_shapes()
    assert sh.codes.tolist() == list(range(0x20, 0x7F))
    assert (sh.across, sh.down) == (4, 8) and sh.ink.shape == (95, 32)
    assert not sh.ink[0].any()  # the space
    ink = dict(zip(map(chr, sh.codes), sh.ink.mean(axis=1), strict=True))
    assert ink["@"] > ink["o"] > ink["."] > 0
    # '_' is ink at the bottom, '^' at the top
    under, caret = sh.ink[ord("_") - 32].reshape(8, 4), sh.ink[ord("^") - 32].reshape(8, 4)
    assert under[6:].sum() > 0.9 * under.sum() and caret[:4].sum() > 0.9 * caret.sum()
    # G0 + 2 G1 + G2 = n, the cell's area in samples
    assert (sh.gram.sum(axis=1) + sh.gram[:, 1]) == pytest.approx(np.full(95, 32.0))


def test_ascii_glyphs_drawn_from_their_own_shapes_are_recognised():
    sh = ascii_shapes()
    red, blue = np.array([1, 0, 0], np.float32), np.array([0, 0, 1], np.float32)
    picture = sh.ink[:, :, None] * red + (1 - sh.ink[:, :, None]) * blue
    index, fg, bg = fit_shapes(picture, sh)
    found = sh.codes[index] == sh.codes
    assert found.sum() >= 85  # all but a few near twins ('0' and 'O', 'n' and 'm')
    for ch in "@#AMW/\\_-=gx":
        assert found[ord(ch) - 32], ch
    at = ord("@") - 32  # ink red-ish, background blue-ish
    assert fg[at, 0] > bg[at, 0] and bg[at, 2] > fg[at, 2]


def test_braille_dots_are_discs_of_a_third_of_their_share():
    sh = braille_shapes()
    assert sh.codes[0] == SPACE and sh.codes[255] == BRAILLE_BASE + 255
    # pi r^2 of a unit share, r = 0.32: 0.3217 (anti-aliased on 8 x 8 pixels)
    assert sh.ink[255] == pytest.approx([np.pi * BRAILLE_DOT_RADIUS**2] * 8, abs=0.01)
    # dot 1 (bit 0x01) is the top left sample, dot 8 (0x80) the bottom right
    assert sh.ink[0x01].nonzero()[0].tolist() == [0]
    assert sh.ink[0x80].nonzero()[0].tolist() == [7]


# -------------------------------------------------------------------- frames


def frame(cols, rows, sh, color):
    h, w = rows * sh.down, cols * sh.across
    return np.broadcast_to(np.asarray(color, np.float32), (h, w, 3)).copy(), np.ones((h, w), bool)


def test_a_half_lit_ascii_cell_is_drawn_with_a_glyph_in_both_colours():
    sh = ascii_shapes()
    color, mask = frame(2, 1, sh, (0.25, 0.25, 0.25))
    color[:4, :4] = (0.9, 0.6, 0.2)  # the top half of the first cell
    cells = cells_shapes(color, mask, sh)
    assert cells.chars[0, 0] != SPACE and cells.has_fg[0, 0] and cells.has_bg[0, 0]
    assert cells.chars[0, 1] == SPACE and cells.has_bg[0, 1] and not cells.has_fg[0, 1]
    assert cells.bg[0, 1].tolist() == [64, 64, 64]  # floor(0.25 * 255 + 0.5)


def test_cells_partly_covered_keep_the_default_background():
    sh = ascii_shapes()
    color, mask = frame(3, 1, sh, (0.5, 0.5, 0.5))
    mask[:, 4:] = False
    mask[:, 4:6] = True  # the second cell: its left half covered (16 of 32 samples)
    mask[:2, 8:] = True  # the third: its top quarter (8 of 32)
    cells = cells_shapes(color, mask, sh)
    assert cells.has_bg.tolist() == [[True, True, False]]  # half or more: fitted whole
    assert cells.has_fg[0, 2] and cells.chars[0, 2] != SPACE  # a glyph over the default
    assert cells.fg[0, 2].tolist() == [128, 128, 128]


def test_without_colour_the_glyph_follows_the_luminance():
    sh = ascii_shapes()
    color, mask = frame(3, 1, sh, (0.0, 0.0, 0.0))
    color[:, 4:8] = 0.3
    color[:, 8:] = 1.0
    cells = cells_shapes(color, mask, sh, use_color=False)
    assert not cells.has_fg.any() and not cells.has_bg.any()
    ink = {int(c): v for c, v in zip(sh.codes, sh.ink.mean(axis=1), strict=True)}
    dark, mid, light = (int(c) for c in cells.chars[0])
    assert dark == SPACE and ink[light] > ink[mid] > 0


@pytest.mark.parametrize("shapes", [braille_shapes, ascii_shapes])
def test_in_256_colours_a_dark_warm_region_is_not_the_background(shapes):
    # #1f1308 has no near colour in the cube (its nearest is grey 233, the background of
    # dark terminals): it is drawn above the palette's floor, in grey 234, 0.039 away
    sh = shapes()
    pal = for_depth(256)
    want = np.array([0x1F, 0x13, 0x08])
    color, mask = frame(16, 8, sh, want / 255)
    cells = cells_shapes(color, mask, sh, palette=pal)
    palette_colours = {tuple(c) for c in pal.rgb.tolist()}
    assert {tuple(c) for c in cells.bg.reshape(-1, 3).tolist()} <= palette_colours
    assert {tuple(c) for c in cells.fg[cells.has_fg].tolist()} <= palette_colours
    ink = sh.ink.mean(axis=1)[np.searchsorted(sh.codes, cells.chars)]  # (rows, cols)
    painted = ink[..., None] * cells.fg + (1 - ink[..., None]) * cells.bg
    lab = oklab_float(painted.reshape(-1, 3).mean(axis=0)[None])  # from bytes
    target = oklab_float(want[None])
    assert np.linalg.norm(lab - target) < 0.040
    band = {(0, 0, 0), (8, 8, 8), (18, 18, 18)}
    drawn = {tuple(c) for c in cells.bg.reshape(-1, 3).tolist()}
    drawn |= {tuple(c) for c in cells.fg[cells.has_fg].tolist()}
    assert not drawn & band
    again = cells_shapes(color, mask, sh, palette=pal)
    assert (again.chars == cells.chars).all() and (again.bg == cells.bg).all()  # stable


def test_the_twin_keeps_the_kernels_shortlist():
    from termshade.output import shapes
    from termshade.plain import shapes as twin

    assert twin.SHORTLIST == shapes.SHORTLIST == 2


def test_a_foreground_beyond_white_is_clamped_and_measured_there():
    # G inks half of the top sample's area, alpha 0.5 on both its fine pixels:
    # G0 = 0.25, G1 = 0.25, G2 = 1.25, M+ = [[5, -1], [-1, 1]]. White over black:
    # RA = 0.5, RB = 0.5: f = 2, b = 0 unclamped; f clamps to 1 and b is solved again:
    # b = (RB - G1 f) / G2 = 0.25 / 1.25 = 0.2, E = 1 - 2 (0.5 + 0.1) + 0.25 + 0.1 +
    # 0.05 = 0.2 (0.25 with b left at 0), below the space's 0.5
    masks = np.array([[[0.0, 0.0], [0.0, 0.0]], [[0.5, 0.5], [0.0, 0.0]]])
    sh = shapes_from_masks("g", CODES[:2], masks, 1, 2)
    assert sh.inverse[1] == pytest.approx([5.0, -1.0, 1.0])
    index, fg, bg = fit_shapes(grey(1.0, 0.0), sh)
    assert index.tolist() == [1]
    assert fg[0].tolist() == [1.0] * 3 and bg[0] == pytest.approx([0.2] * 3)


def test_a_whole_cell_with_holes_takes_the_covered_mean_there():
    # 20 of 32 ascii samples covered in one grey (at least half: fitted whole); the
    # uncovered ones take that grey, so the cell is one colour: a space in it
    sh = ascii_shapes()
    color = np.zeros((8, 4, 3), np.float32)
    mask = np.zeros((8, 4), bool)
    mask[:5] = True
    color[mask] = 0.5
    cells = cells_shapes(color, mask, sh)
    assert cells.chars[0, 0] == SPACE and cells.has_bg[0, 0]
    assert cells.bg[0, 0].tolist() == [128, 128, 128]


def test_in_a_palette_uncovered_samples_lend_no_colour():
    # a braille cell: rows 0-1 white, row 2 grey 0.2, row 3 not covered (its colour 0):
    # the glyph's colours come from the covered samples only
    sh = braille_shapes()
    pal = for_depth(256)
    color = np.zeros((4, 2, 3), np.float32)
    color[:2], color[2] = 1.0, 0.2
    mask = np.ones((4, 2), bool)
    mask[3] = False
    cells = cells_shapes(color, mask, sh, palette=pal)
    drawn = [tuple(cells.bg[0, 0])] + ([tuple(cells.fg[0, 0])] if cells.has_fg[0, 0] else [])
    assert (0, 0, 0) not in drawn
    # a flat cell of 0.45 with 6 of 8 covered: a space in the covered mean's colours
    color = np.full((4, 2, 3), 0.45, np.float32)
    color[3] = 0.0
    cells = cells_shapes(color, mask, sh, palette=pal)
    assert cells.chars[0, 0] == SPACE
    assert abs(int(cells.bg[0, 0, 0]) - 115) <= 20  # 0.45 * 255, not 88 (with the 0s)


@pytest.mark.parametrize("shapes", [braille_shapes, ascii_shapes])
def test_a_flat_dithered_region_keeps_its_mean(shapes):
    # palette black and #640000, the region 25/100 of the way: its cells' dither has a
    # share of 1/4 in red. Drawn as dots where the red samples are, braille painted a
    # mean of 8 (a dot covers a third of its sample); drawn by density, 25
    from termshade.output.palette import Palette

    sh = shapes()
    pal = Palette.from_rgb(np.array([[0, 0, 0], [100, 0, 0]]))
    color = np.broadcast_to(np.array([25 / 255, 0, 0], np.float32), (64, 64, 3)).copy()
    cells = cells_shapes(color, np.ones((64, 64), bool), sh, palette=pal)
    ink = sh.ink.mean(axis=1)[np.searchsorted(sh.codes, cells.chars)]
    painted = ink[..., None] * cells.fg + (1 - ink[..., None]) * cells.bg
    assert painted[..., 0].mean() == pytest.approx(25, abs=2)
    assert (cells.bg[..., 0] == 0).mean() > 0.9  # black the ground, red the ink
    if shapes is ascii_shapes:  # by the lecture's ramp, not letters (a trial saw NNNN, WWW)
        from termshade.output.cells import RAMP_10

        assert {chr(c) for c in cells.chars.ravel()} <= set(" " + RAMP_10)
        assert "@" in {chr(c) for c in cells.chars.ravel()}  # ink 0.26 for the share 1/4
