"""The numpy twins of the output kernels give the kernels' cells and bytes exactly."""

from __future__ import annotations

import ast
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

try:
    import termshade
except ImportError:  # not installed: use the checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import termshade
from termshade.output import ansi, cells, color, fit, shapes
from termshade.output.cells import RAMP_10, RAMP_70
from termshade.output.color import TRUECOLOR
from termshade.output.glyphs import CHOICES as GLYPH_SETS
from termshade.output.glyphs import cells_for, pixel_grid
from termshade.plain import ansi as pansi
from termshade.plain import cells as pcells
from termshade.plain import color as pcolor
from termshade.plain import fit as pfit
from termshade.plain import shapes as pshapes

DEPTHS = [0, 16, 256, TRUECOLOR]

#: (module, kernel name, twin): the call-site swaps the lead wires.
TWINS = [
    (cells, "_rgb8_kernel", pcells.rgb8_kernel),
    (cells, "_half_kernel", pcells.half_kernel),
    (fit, "_fit_kernel", pfit.fit_kernel),
    (shapes, "_pick_kernel", pshapes.pick_kernel),
    (color, "_to_256_kernel", pcolor.to_256_kernel),
    (color, "_to_16_kernel", pcolor.to_16_kernel),
    (ansi, "_pack_kernel", pansi.pack_kernel),
    (ansi, "_encode_kernel", pansi.encode_kernel),
]


@contextmanager
def plain():
    """Every output kernel replaced by its twin, where it is called."""
    saved = [getattr(m, name) for m, name, _ in TWINS]
    for m, name, twin in TWINS:
        setattr(m, name, twin)
    try:
        yield
    finally:
        for (m, name, _), kernel in zip(TWINS, saved, strict=True):
            setattr(m, name, kernel)


def both(fn, *args, **kwargs):
    """``fn`` with the kernels, then with the twins."""
    kernel = fn(*args, **kwargs)
    with plain():
        twin = fn(*args, **kwargs)
    return kernel, twin


def assert_same_cells(a: cells.Cells, b: cells.Cells) -> None:
    for name in ("chars", "fg", "bg", "has_fg", "has_bg"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        np.testing.assert_array_equal(x, y, err_msg=name)


def check_frame(color_px: np.ndarray, mask: np.ndarray, glyphs: str, prev=None) -> None:
    """Cells and every encoding of a frame agree, kernels against twins."""
    for use_color in (True, False):
        for ramp in (RAMP_10, RAMP_70) if glyphs == "ramp" else (RAMP_10,):
            k, t = both(cells_for, glyphs, color_px, mask, use_color=use_color, ramp=ramp)
            assert_same_cells(k, t)
    frame = cells_for(glyphs, color_px, mask)
    for depth in DEPTHS:
        for fn, args in (
            (ansi.encode_full, (frame, depth)),
            (ansi.encode_lines, (frame, depth)),
            (ansi.encode_diff, (prev, frame, depth)),
        ):
            k, t = both(fn, *args)
            assert k == t, (fn.__name__, depth)


# ------------------------------------------------------------------ kernels one by one


def test_rgb8_kernel_edge_values():
    special = np.array(
        [
            np.nan,
            -np.nan,
            np.inf,
            -np.inf,
            -0.0,
            0.0,
            1.0,
            -1.0,
            2.0,
            1e30,
            np.nextafter(np.float32(1), np.float32(0)),
            0.5 / 255,
            1.5 / 255,
            254.5 / 255,
            np.float32(1e-45),
        ],
        np.float32,
    )
    grid = np.linspace(-0.01, 1.01, 200_001, dtype=np.float32)
    flat = np.concatenate([special, grid])
    a, b = np.empty(flat.size, np.uint8), np.zeros(flat.size, np.uint8)
    cells._rgb8_kernel(flat, a)
    pcells.rgb8_kernel(flat, b)
    np.testing.assert_array_equal(a, b)


def test_palette_kernels_on_a_colour_grid():
    levels = np.arange(0, 256, 3, dtype=np.int32)
    rgb = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), -1).reshape(-1, 3)
    for kernel, twin, args in (
        (color._to_256_kernel, pcolor.to_256_kernel, (color._CUBE_LUT, color.CUBE_LEVELS)),
        (color._to_16_kernel, pcolor.to_16_kernel, (color.XTERM16,)),
    ):
        a, b = np.empty(len(rgb), np.uint8), np.zeros(len(rgb), np.uint8)
        kernel(rgb, *args, a)
        twin(rgb, *args, b)
        np.testing.assert_array_equal(a, b)


@given(
    st.lists(
        st.tuples(st.integers(0, 255), st.integers(0, 255), st.integers(0, 255), st.booleans()),
        min_size=0,
        max_size=40,
    )
)
@settings(max_examples=100, deadline=None)
def test_pack_kernel(rows):
    rgb = np.array([r[:3] for r in rows], np.uint8).reshape(-1, 3)
    present = np.array([r[3] for r in rows], bool)
    a, b = np.zeros(len(rows), np.int32), np.ones(len(rows), np.int32)
    ansi._pack_kernel(rgb, present, a)
    pansi.pack_kernel(rgb, present, b)
    np.testing.assert_array_equal(a, b)


@given(
    st.integers(0, 2**62),
    st.integers(0, 0x10FFFF),
    st.integers(-1, 0xFFFFFF),
    st.booleans(),
    st.integers(1, 3),
)
@settings(max_examples=300, deadline=None)
def test_byte_writers(v, cp, code, is_bg, kind):
    if kind == 2:
        code = min(code, 255)
    elif kind == 1:
        code = min(code, 15)
    calls = [
        ("_put_int", "put_int", (v,)),
        ("_put_utf8", "put_utf8", (cp,)),
        ("_put_u8", "put_u8", (v % 256, ansi._DIGITS, ansi._NDIGITS)),
        ("_put_color", "put_color", (code, is_bg, kind, ansi._DIGITS, ansi._NDIGITS)),
    ]
    for kernel, twin, args in calls:
        a, b = np.zeros(40, np.uint8), np.zeros(40, np.uint8)
        na = getattr(ansi, kernel)(a, 3, *args)
        nb = getattr(pansi, twin)(b, 3, *args)
        assert na == nb and a[:na].tobytes() == b[:nb].tobytes(), kernel


@given(
    st.integers(1, 9),
    st.integers(1, 40),
    st.integers(0, 3),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 1.0),
)
@settings(max_examples=200, deadline=None)
def test_encode_kernel_random_codes(rows, cols, kind, seed, share):
    rng = np.random.default_rng(seed)
    top = {0: 2, 1: 16, 2: 256, 3: 1 << 24}[kind]
    fgc = rng.integers(-1, top, (rows, cols)).astype(np.int32)
    bgc = np.where(rng.random((rows, cols)) < 0.5, -1, fgc[::-1]).astype(np.int32)
    fgc[rng.random((rows, cols)) < 0.5] = fgc.flat[0]  # runs of one style
    chars = rng.choice(
        np.array([0x20, 0x41, 0xE9, 0x2580, 0x28FF, 0x1F600], np.uint32), (rows, cols)
    )
    changed = rng.random((rows, cols)) < share
    a = np.zeros(64 * rows * cols + 64, np.uint8)
    b = np.zeros_like(a)
    na = ansi._encode_kernel(chars, fgc, bgc, changed, kind, ansi._DIGITS, ansi._NDIGITS, a)
    nb = pansi.encode_kernel(chars, fgc, bgc, changed, kind, ansi._DIGITS, ansi._NDIGITS, b)
    assert na == nb and a[:na].tobytes() == b[:nb].tobytes()


def test_encode_kernel_large_positions():
    """CUP and CUF numbers of several digits (a 2 x 12000 grid)."""
    chars = np.full((2, 12000), 0x41, np.uint32)
    codes = np.full((2, 12000), -1, np.int32)
    changed = np.zeros((2, 12000), bool)
    changed[1, [0, 1, 9, 10, 11, 9999, 11999]] = True
    a, b = np.zeros(2000, np.uint8), np.zeros(2000, np.uint8)
    na = ansi._encode_kernel(chars, codes, codes, changed, 3, ansi._DIGITS, ansi._NDIGITS, a)
    nb = pansi.encode_kernel(chars, codes, codes, changed, 3, ansi._DIGITS, ansi._NDIGITS, b)
    assert na == nb and a[:na].tobytes() == b[:nb].tobytes()
    assert b"\x1b[9987C" in b[:nb].tobytes()


# ------------------------------------------------------------------ whole frames

finite = st.floats(-0.5, 1.5, width=32)
special = st.sampled_from([np.nan, np.inf, -np.inf, 0.0, 1.0, 1e-8, 0.999999])


@given(
    st.sampled_from(GLYPH_SETS),
    st.integers(1, 7),
    st.integers(1, 9),
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 1.0),
    st.floats(0.0, 0.5),
)
@settings(max_examples=150, deadline=None)
def test_random_frames(glyphs, rows, cols, seed, coverage, change):
    rng = np.random.default_rng(seed)
    w, h, _ = pixel_grid(glyphs, cols, rows)
    px = rng.uniform(-0.3, 1.3, (h, w, 3)).astype(np.float32)
    px[rng.random((h, w, 3)) < 0.05] = np.nan
    px[rng.random((h, w, 3)) < 0.05] = np.inf
    px[rng.random((h, w)) < 0.3] = px[0, 0]  # repeated colours: runs of one style
    mask = rng.random((h, w)) < coverage
    prev_px = np.where(rng.random((h, w, 1)) < change, px[::-1, ::-1], px)
    prev_mask = np.where(rng.random((h, w)) < change, ~mask, mask)
    check_frame(px, mask, glyphs, cells_for(glyphs, prev_px, prev_mask))


def test_blank_and_empty_frames():
    for glyphs in GLYPH_SETS:
        w, h, _ = pixel_grid(glyphs, 5, 3)
        check_frame(np.zeros((h, w, 3), np.float32), np.zeros((h, w), bool), glyphs)
        check_frame(np.zeros((h, 0, 3), np.float32), np.zeros((h, 0), bool), glyphs)
    same = cells_for("half", np.ones((4, 4, 3), np.float32), np.ones((4, 4), bool))
    for depth in DEPTHS:
        assert both(ansi.encode_diff, same, same, depth) == (b"", b"")


@pytest.mark.parametrize("model", ["teapot", "torus", "sphere", "cube"])
def test_rendered_builtins(model):
    """Frames of the built-in models at two times (an orbiting light), all glyph sets."""
    for glyphs in GLYPH_SETS:
        mode = "wire" if glyphs == "braille" else "shade"
        scene = termshade.make_scene(
            model,
            settings={"mode": mode},
            lights=[{"type": "point", "position": [2, 2, 3], "orbit": True}],
        )
        w, h, aspect = pixel_grid(glyphs, 80, 24)
        frames = [termshade.render(scene, w, h, time=t, pixel_aspect=aspect) for t in (0.0, 0.4)]
        prev = cells_for(glyphs, frames[0].color, frames[0].mask)
        assert frames[1].mask.any()
        check_frame(frames[1].color, frames[1].mask, glyphs, prev)


# ------------------------------------------------------------------ imports

ALLOWED = {
    "numpy",
    "__future__",
    "math",
    "struct",
    "weakref",
    "functools",
    "dataclasses",
    "typing",
    "collections.abc",
    "termshade.output.cells",
    "termshade.output.fit",
    "termshade.output.palette",
    "termshade.io._objparse",
    "termshade.io._plyparse",
    "termshade.lighting",
    "termshade.shading",
    "termshade.geometry",
    "termshade.mesh",
    "termshade.facing",
    "termshade.speedups",
    "termshade.threads",
}
"""The termshade modules are imported for their constants and data types: they do
not import numba (``termshade.jit.njit`` is lazy; test_the_twins_import_no_numba)."""


def test_the_twins_import_no_numba():
    import subprocess
    import sys

    folder = Path(__file__).resolve().parents[1] / "src" / "termshade" / "plain"
    names = sorted(p.stem for p in folder.glob("*.py") if p.stem != "__init__")
    code = (
        "import sys\n"
        + "".join(f"import termshade.plain.{n}\n" for n in names)
        + "print('numba' in sys.modules)\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["False"]


def test_plain_modules_import_no_kernels():
    """The twins import numpy, the standard library and kernel-free modules only."""
    folder = Path(__file__).resolve().parents[1] / "src" / "termshade" / "plain"
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            else:
                continue
            for name in names:
                stdlib = name.split(".")[0] in sys.stdlib_module_names
                assert stdlib or name in ALLOWED or name.startswith("termshade.plain"), (
                    f"{path.name} imports {name}"
                )
