"""The fidelity measurement of benchmarks/fidelity.py: pyte painting and RMSE on a built-in."""

import shutil
import sys
from pathlib import Path

import pytest

pytest.importorskip("pyte")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from fidelity import (
    CELL_H,
    CELL_W,
    TERMINAL_BG,
    chafa_bytes,
    paint,
    reference,
    rmse,
    termshade_bytes,
)

import termshade


def test_painting_a_left_half_and_a_sextant():
    data = "\x1b[38;2;255;0;0;48;2;0;0;255m\u258c\U0001fb00\x1b[0m\n".encode()
    pic = paint(data, 2, 1)
    assert pic.shape == (CELL_H, 2 * CELL_W, 3)
    assert (pic[:, :6] == (255, 0, 0)).all() and (pic[:, 6:12] == (0, 0, 255)).all()
    # BLOCK SEXTANT-1: the top left third of the second cell
    assert (pic[:8, 12:18] == (255, 0, 0)).all() and (pic[8:, 12:18] == (0, 0, 255)).all()
    assert (pic[:, 18:] == (0, 0, 255)).all()


def test_sextant_beats_half_beats_the_ramp_on_the_teapot():
    scene = termshade.make_scene("teapot")
    cols, rows = 32, 10
    ref = reference(scene, cols, rows, samples=1)
    err = {
        g: rmse(paint(termshade_bytes(scene, g, cols, rows), cols, rows), ref)
        for g in ("ramp", "half", "sextant", "mosaic")
    }
    assert err["mosaic"] < err["sextant"] < err["half"] < err["ramp"], err
    # a known background lowers the error at the silhouette
    dark = termshade_bytes(scene, "sextant", cols, rows, background=TERMINAL_BG)
    assert rmse(paint(dark, cols, rows), ref) < err["sextant"]


@pytest.mark.skipif(shutil.which("chafa") is None, reason="chafa is not installed")
def test_each_fitted_set_is_at_or_below_chafa_with_its_symbol_class():
    # teapot 80x24, truecolor, 3x3 samples, the terminal's background known (chafa's
    # input is opaque over it), measured: ascii 12.31 / 12.98, half 10.01 / 12.83
    # (chafa hhalf, the same two glyphs), quadrant 9.44 / 11.29, sextant 8.22 / 8.27,
    # braille 12.10 / 12.28, mosaic 7.14 / 7.32 (chafa block+sextant), wedge 6.68 / 6.94
    # (block+sextant+wedge); the ramp (luminance alone) 63 against ascii's 12
    scene = termshade.make_scene("teapot")
    cols, rows = 80, 24
    ref = reference(scene, cols, rows)
    classes = {"ascii": "ascii", "half": "hhalf", "quadrant": "quad", "sextant": "sextant"}
    classes.update(braille="braille", mosaic="block+sextant", wedge="block+sextant+wedge")
    err = {}
    for glyphs in (*classes, "ramp"):
        ours = termshade_bytes(scene, glyphs, cols, rows, samples=3, background=TERMINAL_BG)
        err[glyphs] = rmse(paint(ours, cols, rows), ref)
    for glyphs, symbols in classes.items():
        theirs = chafa_bytes(ref, symbols, cols, rows, ("-w", "9"))
        assert theirs is not None
        chafa = rmse(paint(theirs, cols, rows), ref)
        assert err[glyphs] <= chafa, (glyphs, err[glyphs], chafa)
    assert err["ramp"] > 3 * err["ascii"]
    assert err["wedge"] < err["mosaic"] < err["sextant"]


def test_palette_cells_keep_the_colour_of_cells_better_than_nearest_rgb():
    # the cells' mean OKLab distance (x 100), dithered in OKLab against each cell's colour
    # as nearest RGB drew it before (truecolor cells reduced by the encoder); measured at
    # 32x10: 16 colours, time 2: 6.2 against 14.8; 256 colours, time 0: 3.6 against 3.9
    from fidelity import cell_delta_e

    from termshade.output.ansi import encode_lines
    from termshade.output.present import Target, render_for, to_cells

    scene = termshade.make_scene("teapot")
    cols, rows = 32, 10
    for depth, t, factor in ((16, 2.0, 0.6), (256, 0.0, 1.0)):
        ref = reference(scene, cols, rows, time=t, samples=1)
        new = paint(termshade_bytes(scene, "sextant", cols, rows, t, depth), cols, rows)
        true = Target(kind="lines", glyphs="sextant", cols=cols, rows=rows)
        old_bytes = encode_lines(to_cells(render_for(scene, true, t), true), depth) + b"\n"
        old = paint(old_bytes, cols, rows)
        assert cell_delta_e(new, ref, cols, rows) < factor * cell_delta_e(old, ref, cols, rows)
