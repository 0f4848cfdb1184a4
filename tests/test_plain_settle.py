"""The numpy/Python colour tolerance gives the viewer kernel's frames."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import termshade
from termshade import kernels
from termshade.output import screen as kernel
from termshade.output.cells import Cells
from termshade.output.color import TRUECOLOR
from termshade.plain import settle as plain
from termshade.viewer import Display, advance, compose, initial_state


def on(backend, function, *args):
    """``function(*args)`` with the kernels of ``backend`` ("numba" or "plain")."""
    with kernels.forced(backend):
        return function(*args)


def fields(c: Cells):
    return c.chars, c.fg, c.bg, c.has_fg, c.has_bg


def both(shown: Cells, new: Cells, tol: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Run kernel and twin on copies; assert the same colours and count."""
    fk, bk, fp, bp = new.fg.copy(), new.bg.copy(), new.fg.copy(), new.bg.copy()
    ch, _, _, hf, hb = fields(new)
    nk = kernel._settle_kernel(*fields(shown), ch, fk, bk, hf, hb, tol)
    npl = plain.settle_kernel(*fields(shown), ch, fp, bp, hf, hb, tol)
    assert npl == nk
    assert np.array_equal(fp, fk) and np.array_equal(bp, bk)
    return fp, bp, npl


def random_cells(rng, rows, cols, base=None, spread=3):
    """Cells with few glyphs and colours near ``base`` (or random)."""
    chars = rng.choice(np.array([32, 0x2580, 0x2584, 65], np.uint32), (rows, cols))
    if base is None:
        fg = rng.integers(0, 256, (rows, cols, 3))
        bg = rng.integers(0, 256, (rows, cols, 3))
    else:
        fg = np.clip(
            base.fg.astype(int) + rng.integers(-spread, spread + 1, (rows, cols, 3)), 0, 255
        )
        bg = np.clip(
            base.bg.astype(int) + rng.integers(-spread, spread + 1, (rows, cols, 3)), 0, 255
        )
        chars = np.where(rng.random((rows, cols)) < 0.8, base.chars, chars)
    return Cells(
        chars,
        fg.astype(np.uint8),
        bg.astype(np.uint8),
        rng.random((rows, cols)) < 0.9,
        rng.random((rows, cols)) < 0.8,
    )


def test_a_row_by_hand():
    """Screen shows grey 100; new frame 101, 103, 99 on one row, tolerance 2."""
    fg = np.array([[[101] * 3, [103] * 3, [99] * 3, [101] * 3]], np.uint8)
    new = Cells(
        np.full((1, 4), 65, np.uint32),
        fg,
        np.zeros_like(fg),
        np.ones((1, 4), bool),
        np.zeros((1, 4), bool),
    )
    shown = Cells(
        new.chars.copy(),
        np.full_like(fg, 100),
        np.zeros_like(fg),
        new.has_fg.copy(),
        new.has_bg.copy(),
    )
    shown.chars[0, 2] = 66  # cell 2 shows another glyph: re-sent
    f, _, sent = both(shown, new, 2)
    # 0: kept (100); 1: 103 is 3 away: re-sent, pen empty -> 103; 2: re-sent, pen 103 is
    # 4 away -> 99; 3: kept
    assert sent == 2 and f[0, :, 0].tolist() == [100, 103, 99, 100]
    f, _, sent = both(shown, new, 4)  # 1 is kept too; 2 is the first cell sent
    assert sent == 1 and f[0, :, 0].tolist() == [100, 100, 99, 100]


def test_pen_carries_along_a_row_and_resets_at_default_colours():
    rows, cols = 1, 6
    fg = np.array([[[10] * 3, [11] * 3, [12] * 3, [13] * 3, [12] * 3, [11] * 3]], np.uint8)
    hf = np.array([[True, True, True, False, True, True]])
    new = Cells(
        np.full((rows, cols), 65, np.uint32),
        fg,
        np.zeros_like(fg),
        hf,
        np.zeros((rows, cols), bool),
    )
    shown = Cells.blank(rows, cols)
    shown.chars[:] = 0
    f, _, sent = both(shown, new, 2)
    assert sent == 6 and f[0, :, 0].tolist() == [10, 10, 10, 13, 12, 12]


@pytest.mark.parametrize("tol", [-1, 0, 1, 2, 5, 40, 255])
def test_random_frames(tol):
    rng = np.random.default_rng(tol + 10)
    for _ in range(20):
        shown = random_cells(rng, 7, 13)
        both(shown, random_cells(rng, 7, 13, shown, spread=tol + 2), tol)
        both(shown, random_cells(rng, 7, 13), tol)


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 6), st.integers(1, 9), st.integers(0, 8), st.integers(0, 2**32 - 1))
def test_random_frames_hypothesis(rows, cols, tol, seed):
    rng = np.random.default_rng(seed)
    shown = random_cells(rng, rows, cols)
    both(shown, random_cells(rng, rows, cols, shown, spread=int(rng.integers(0, 12))), tol)


def test_settle_of_viewer_frames():
    """A sphere under an orbiting light at 160 x 48 cells: the first frame (nothing
    kept) and the next ones, through settle() as the Screen calls it."""
    scene = termshade.make_scene("sphere")
    state = initial_state(scene, "half", ("half", "ascii", "braille"))
    shown = None
    for _ in range(4):
        cells = compose(scene, state, 160, 48, Display(depth=TRUECOLOR), animated=False)
        for tol in (1, 3):
            want, got = (
                on("numba", kernel.settle, shown, cells, tol),
                on("plain", kernel.settle, shown, cells, tol),
            )
            for a, b in zip(fields(want), fields(got), strict=True):
                assert np.array_equal(a, b)
        shown = kernel.settle(shown, cells, 2)
        state = advance(state, 1 / 30, scene)
    assert on("plain", kernel.settle, shown, cells, 0) is cells


def test_colours_that_are_not_contiguous_are_modified_too():
    rng = np.random.default_rng(3)
    shown = random_cells(rng, 5, 8)
    new = random_cells(rng, 5, 8, shown, spread=4)
    fk = new.fg.copy()
    fp = np.asfortranarray(new.fg)
    bk, bp = new.bg.copy(), new.bg.copy()[:, ::-1][:, ::-1]
    ch, _, _, hf, hb = fields(new)
    assert kernel._settle_kernel(*fields(shown), ch, fk, bk, hf, hb, 3) == plain.settle_kernel(
        *fields(shown), ch, fp, bp, hf, hb, 3
    )
    assert np.array_equal(fp, fk) and np.array_equal(bp, bk)


def test_imports_only_numpy_and_modules_that_need_no_compiling():
    """No numba and no kernel module: numpy only."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(plain))
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert names - {"__future__"} == {"numpy"}
