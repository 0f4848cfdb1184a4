"""The ANSI encoders: exact bytes for small frames, and replays through pyte."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pyte
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

try:
    import termshade  # noqa: F401
except ImportError:  # not installed: use the checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from conftest import frame_from_pixels as frame
from termshade.output import ansi
from termshade.output.ansi import encode_diff, encode_full, encode_text, wrap_frame
from termshade.output.cells import Cells, cells_ascii, cells_braille, cells_half
from termshade.output.color import TRUECOLOR, rgb_to_16, rgb_to_256

E = "\x1b["
RED, GREEN, BLUE, WHITE = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0, 1.0)
DEPTHS = [0, 16, 256, TRUECOLOR]


def ascii_2x2() -> Cells:
    """':' red, '#' green / '+' grey 140, background."""
    return cells_ascii(*frame(2, 2, {(0, 0): RED, (0, 1): GREEN, (1, 0): (0.55, 0.55, 0.55)}))


def half_2x2() -> Cells:
    """red over blue, white over nothing / nothing over green, empty."""
    return cells_half(*frame(4, 2, {(0, 0): RED, (1, 0): BLUE, (0, 1): WHITE, (3, 0): GREEN}))


def braille_2x2() -> Cells:
    """dots red+blue (mean purple), one white dot / eight green dots, empty."""
    pixels = {(0, 0): RED, (3, 1): BLUE, (1, 2): WHITE}
    pixels.update({(4 + y, x): GREEN for y in range(4) for x in range(2)})
    return cells_braille(*frame(8, 4, pixels))


# ------------------------------------------------------------- exact strings

EXPECTED = {
    ("ascii", TRUECOLOR): f"{E}0m{E}1;1H{E}38;2;255;0;0m:{E}38;2;0;255;0m#"
    f"{E}2;1H{E}38;2;140;140;140m+{E}39m {E}0m",
    ("ascii", 256): f"{E}0m{E}1;1H{E}38;5;196m:{E}38;5;46m#{E}2;1H{E}38;5;245m+{E}39m {E}0m",
    ("ascii", 16): f"{E}0m{E}1;1H{E}91m:{E}92m#{E}2;1H{E}90m+{E}39m {E}0m",
    ("ascii", 0): f"{E}0m{E}1;1H:#{E}2;1H+ {E}0m",
    ("half", TRUECOLOR): f"{E}0m{E}1;1H{E}38;2;255;0;0;48;2;0;0;255m▀{E}38;2;255;255;255;49m▀"
    f"{E}2;1H{E}38;2;0;255;0m▄{E}39m {E}0m",
    ("half", 256): f"{E}0m{E}1;1H{E}38;5;196;48;5;21m▀{E}38;5;231;49m▀"
    f"{E}2;1H{E}38;5;46m▄{E}39m {E}0m",
    ("half", 16): f"{E}0m{E}1;1H{E}91;44m▀{E}97;49m▀{E}2;1H{E}92m▄{E}39m {E}0m",
    ("half", 0): f"{E}0m{E}1;1H▀▀{E}2;1H▄ {E}0m",
    ("braille", TRUECOLOR): f"{E}0m{E}1;1H{E}38;2;128;0;128m⢁{E}38;2;255;255;255m⠂"
    f"{E}2;1H{E}38;2;0;255;0m⣿{E}39m {E}0m",
    ("braille", 256): f"{E}0m{E}1;1H{E}38;5;90m⢁{E}38;5;231m⠂{E}2;1H{E}38;5;46m⣿{E}39m {E}0m",
    ("braille", 16): f"{E}0m{E}1;1H{E}35m⢁{E}97m⠂{E}2;1H{E}92m⣿{E}39m {E}0m",
    ("braille", 0): f"{E}0m{E}1;1H⢁⠂{E}2;1H⣿ {E}0m",
}
BUILDERS = {"ascii": ascii_2x2, "half": half_2x2, "braille": braille_2x2}


@pytest.mark.parametrize("glyphs, depth", sorted(EXPECTED, key=str))
def test_encode_full_exact(glyphs, depth):
    assert encode_full(BUILDERS[glyphs](), depth) == EXPECTED[glyphs, depth].encode()


def test_encode_full_depth_names():
    cells = half_2x2()
    assert encode_full(cells, "truecolor") == encode_full(cells, TRUECOLOR)
    with pytest.raises(ValueError):
        encode_full(cells, 8)


def test_encode_full_runs_not_repeated():
    cells = cells_ascii(*frame(1, 4, {(0, x): RED for x in range(4)}))
    assert encode_full(cells, TRUECOLOR) == f"{E}0m{E}1;1H{E}38;2;255;0;0m::::{E}0m".encode()


def test_encode_full_empty_grid():
    assert encode_full(Cells.blank(0, 0), TRUECOLOR) == b""


def test_encode_full_wide_code_points():
    """UTF-8 of 1-, 2-, 3- and 4-byte code points."""
    chars = np.array([[ord("a"), 0xE9, 0x2580, 0x10348]], np.uint32)
    cells = Cells(
        chars,
        np.zeros((1, 4, 3), np.uint8),
        np.zeros((1, 4, 3), np.uint8),
        np.zeros((1, 4), bool),
        np.zeros((1, 4), bool),
    )
    assert encode_full(cells, 0) == f"{E}0m{E}1;1Ha\u00e9\u2580\U00010348{E}0m".encode()


def test_encode_full_large_coordinates():
    cells = Cells.blank(120, 1100)
    out = encode_full(cells, TRUECOLOR)
    assert f"{E}120;1H".encode() in out and out.count(b"H") == 120


# ------------------------------------------------------------------ diffs


def test_encode_diff_none_and_shape_change_is_full():
    cells = half_2x2()
    assert encode_diff(None, cells, TRUECOLOR) == encode_full(cells, TRUECOLOR)
    assert encode_diff(Cells.blank(3, 2), cells, 256) == encode_full(cells, 256)


def test_encode_diff_unchanged_is_empty():
    assert encode_diff(half_2x2(), half_2x2(), TRUECOLOR) == b""


def test_encode_diff_exact_with_cursor_forward():
    color, mask = frame(1, 6, {(0, x): RED for x in range(6)})
    prev = cells_ascii(color, mask)
    color[0, 1] = GREEN
    color[0, 4] = GREEN
    mask[0, 5] = False
    cells = cells_ascii(color, mask)
    expected = f"{E}0m{E}1;2H{E}38;2;0;255;0m#{E}2C#{E}39m {E}0m"
    assert encode_diff(prev, cells, TRUECOLOR) == expected.encode()


def test_encode_diff_adjacent_gap_of_one():
    color, mask = frame(1, 4, {(0, x): RED for x in range(4)})
    prev = cells_ascii(color, mask)
    color[0, 0] = GREEN
    color[0, 2] = GREEN
    expected = f"{E}0m{E}1;1H{E}38;2;0;255;0m#{E}C#{E}0m"
    assert encode_diff(prev, cells_ascii(color, mask), TRUECOLOR) == expected.encode()


def test_encode_diff_positions_with_cup_across_rows():
    color, mask = frame(3, 3, {(y, x): RED for y in range(3) for x in range(3)})
    prev = cells_ascii(color, mask)
    color[0, 2] = GREEN  # last column: next change needs CUP
    color[2, 1] = GREEN
    expected = f"{E}0m{E}1;3H{E}38;2;0;255;0m#{E}3;2H#{E}0m"
    assert encode_diff(prev, cells_ascii(color, mask), TRUECOLOR) == expected.encode()


def test_encode_diff_compares_at_depth():
    """Colours that reduce to the same palette entry are not re-sent."""
    prev = cells_ascii(*frame(1, 1, {(0, 0): (0.60, 0.60, 0.60)}))  # 153
    cells = cells_ascii(*frame(1, 1, {(0, 0): (0.61, 0.61, 0.61)}))  # 156
    assert encode_diff(prev, cells, 16) == b""
    assert encode_diff(prev, cells, TRUECOLOR) != b""


def test_encode_diff_ignores_colour_where_default():
    prev = Cells.blank(1, 2)
    fg = np.full((1, 2, 3), 77, np.uint8)
    cells = Cells(prev.chars.copy(), fg, fg.copy(), prev.has_fg, prev.has_bg)
    assert encode_diff(prev, cells, TRUECOLOR) == b""


# ------------------------------------------------------------------- text


def test_encode_text_strips_trailing_spaces_keeps_rows():
    cells = ascii_2x2()
    assert encode_text(cells) == ":#\n+"
    assert encode_text(cells_ascii(*frame(3, 3, {(1, 1): WHITE}))) == "\n @\n"
    assert encode_text(half_2x2()) == "▀▀\n▄"


def test_encode_text_has_no_escapes():
    assert "\x1b" not in encode_text(braille_2x2())


def test_wrap_helpers():
    assert ansi.sync_begin == b"\x1b[?2026h" and ansi.sync_end == b"\x1b[?2026l"
    assert ansi.ALT_SCREEN_ON == b"\x1b[?1049h" and ansi.ALT_SCREEN_OFF == b"\x1b[?1049l"
    assert ansi.CURSOR_HIDE == b"\x1b[?25l" and ansi.CURSOR_SHOW == b"\x1b[?25h"
    assert wrap_frame(b"x") == b"\x1b[?2026hx\x1b[?2026l"
    assert wrap_frame(b"") == b""


# --------------------------------------------------------------- pyte replay

# pyte 0.8.2 reports colours as: "default"; a name for SGR 30-37/40-47
# ("brown" for 3) and 90-97/100-107 ("bright..."; its bg table spells bright
# magenta "bfightmagenta"); a 6-digit hex string of its palette entry for
# 38;5;n; and a 6-digit hex of r, g, b for 38;2;r;g;b.
NAMES = ["black", "red", "green", "brown", "blue", "magenta", "cyan", "white"]
FG16 = NAMES + ["bright" + n for n in NAMES]
BG16 = [n if n != "brightmagenta" else "bfightmagenta" for n in FG16]


def pyte_palette_256() -> list[str]:
    base16 = [
        "000000",
        "cd0000",
        "00cd00",
        "cdcd00",
        "0000ee",
        "cd00cd",
        "00cdcd",
        "e5e5e5",
        "7f7f7f",
        "ff0000",
        "00ff00",
        "ffff00",
        "5c5cff",
        "ff00ff",
        "00ffff",
        "ffffff",
    ]
    levels = [0x00, 0x5F, 0x87, 0xAF, 0xD7, 0xFF]
    cube = [
        f"{levels[i // 36]:02x}{levels[(i // 6) % 6]:02x}{levels[i % 6]:02x}" for i in range(216)
    ]
    greys = [f"{8 + 10 * k:02x}" * 3 for k in range(24)]
    return base16 + cube + greys


PAL256 = pyte_palette_256()


def expected_attr(rgb: np.ndarray, present: bool, depth: int, bg: bool) -> str:
    """How pyte should report one cell colour after our encoding."""
    if not present or depth == 0:
        return "default"
    if depth == TRUECOLOR:
        return "{:02x}{:02x}{:02x}".format(*(int(v) for v in rgb))
    if depth == 256:
        return PAL256[int(rgb_to_256(rgb))]
    return (BG16 if bg else FG16)[int(rgb_to_16(rgb))]


def assert_screen_shows(screen: pyte.Screen, cells: Cells, depth: int) -> None:
    rows, cols = cells.shape
    for r in range(rows):
        for c in range(cols):
            ch = screen.buffer[r][c]
            where = f"cell ({r}, {c})"
            assert ch.data == chr(cells.chars[r, c]), where
            assert ch.fg == expected_attr(cells.fg[r, c], cells.has_fg[r, c], depth, False), where
            assert ch.bg == expected_attr(cells.bg[r, c], cells.has_bg[r, c], depth, True), where
    # every encoding ends with a reset
    assert screen.cursor.attrs.fg == "default" and screen.cursor.attrs.bg == "default"


def new_screen(cells: Cells) -> tuple[pyte.Screen, pyte.ByteStream]:
    rows, cols = cells.shape
    screen = pyte.Screen(cols, rows)
    return screen, pyte.ByteStream(screen)


@pytest.mark.parametrize("depth", DEPTHS)
@pytest.mark.parametrize("glyphs", sorted(BUILDERS))
def test_pyte_full_small(glyphs, depth):
    cells = BUILDERS[glyphs]()
    screen, stream = new_screen(cells)
    stream.feed(wrap_frame(encode_full(cells, depth)))
    assert_screen_shows(screen, cells, depth)


PALETTE = np.array(
    [
        [0, 0, 0],
        [255, 0, 0],
        [0, 255, 0],
        [0, 0, 255],
        [255, 255, 255],
        [128, 128, 128],
        [200, 120, 40],
        [17, 99, 201],
    ],
    np.uint8,
)
GLYPHS = np.array([0x20, ord("#"), ord("."), 0x2580, 0x2584, 0x2588, 0x2881, 0x28FF], np.uint32)


def random_cells(rng: np.random.Generator, rows: int, cols: int) -> Cells:
    """Random cells from small palettes, so that style runs happen."""
    return Cells(
        GLYPHS[rng.integers(0, len(GLYPHS), (rows, cols))],
        PALETTE[rng.integers(0, len(PALETTE), (rows, cols))],
        PALETTE[rng.integers(0, len(PALETTE), (rows, cols))],
        rng.random((rows, cols)) < 0.7,
        rng.random((rows, cols)) < 0.5,
    )


def mutate(rng: np.random.Generator, cells: Cells, fraction: float) -> Cells:
    """Replace a random subset of the cells by random ones."""
    rows, cols = cells.shape
    other = random_cells(rng, rows, cols)
    pick = rng.random((rows, cols)) < fraction
    return Cells(
        np.where(pick, other.chars, cells.chars),
        np.where(pick[..., None], other.fg, cells.fg),
        np.where(pick[..., None], other.bg, cells.bg),
        np.where(pick, other.has_fg, cells.has_fg),
        np.where(pick, other.has_bg, cells.has_bg),
    )


@settings(max_examples=80, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(1, 6),
    cols=st.integers(1, 9),
    depth=st.sampled_from(DEPTHS),
    steps=st.integers(1, 6),
    fraction=st.sampled_from([0.05, 0.2, 0.5, 1.0]),
)
def test_pyte_diff_sequence(seed, rows, cols, depth, steps, fraction):
    """Full frame then several diffs: the screen always equals the last frame."""
    rng = np.random.default_rng(seed)
    cells = random_cells(rng, rows, cols)
    screen, stream = new_screen(cells)
    stream.feed(encode_full(cells, depth))
    assert_screen_shows(screen, cells, depth)
    for _ in range(steps):
        new = mutate(rng, cells, fraction)
        stream.feed(encode_diff(cells, new, depth))
        assert_screen_shows(screen, new, depth)
        cells = new


@pytest.mark.parametrize("depth", DEPTHS)
def test_pyte_large_half_frames(depth):
    """A realistic half-block animation, 120x40 cells, a few diffs in a row."""
    rng = np.random.default_rng(7)
    h, w = 80, 120
    y, x = np.mgrid[0:h, 0:w]
    prev = None
    screen = pyte.Screen(w, h // 2)
    stream = pyte.ByteStream(screen)
    for step in range(4):
        r2 = ((x - 60 - 3 * step) / 35.0) ** 2 + ((y - 40) / 35.0) ** 2
        mask = r2 < 1
        color = np.stack([1 - r2, 0.5 * (1 - r2) + 0.01 * step, 0.2 + 0 * r2], -1)
        color = (color + 0.002 * rng.standard_normal(color.shape)).astype(np.float32)
        cells = cells_half(color, mask)
        stream.feed(wrap_frame(encode_diff(prev, cells, depth)))
        assert_screen_shows(screen, cells, depth)
        prev = cells


def encode_lines_cell_by_cell(cells: Cells, depth) -> bytes:
    """encode_lines written plainly, a cell at a time (how it was before runs were
    found with numpy): the reference its output must equal byte for byte."""
    kind = ansi._depth_kind(depth)
    fgc, bgc = ansi._codes(cells, kind)
    rows = []
    for r in range(cells.shape[0]):
        end = ansi._line_end(cells.chars[r], fgc[r], bgc[r])
        parts: list[bytes] = []
        cur_f, cur_b = ansi._DEFAULT, ansi._DEFAULT
        for c in range(end):
            f, b = int(fgc[r, c]), int(bgc[r, c])
            if kind != ansi._KIND_NONE and (f != cur_f or b != cur_b):
                sgr = [ansi.sgr_part(f, False, kind)] if f != cur_f else []
                if b != cur_b:
                    sgr.append(ansi.sgr_part(b, True, kind))
                parts.append(ansi.CSI + b";".join(sgr) + b"m")
                cur_f, cur_b = f, b
            parts.append(chr(cells.chars[r, c]).encode("utf-8"))
        if (cur_f, cur_b) != (ansi._DEFAULT, ansi._DEFAULT):
            parts.append(ansi.RESET)
        rows.append(b"".join(parts))
    return ansi.RESET + b"\n".join(rows)


@settings(max_examples=150, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    rows=st.integers(1, 5),
    cols=st.integers(0, 12),
    depth=st.sampled_from(DEPTHS),
)
def test_encode_lines_equals_the_cell_by_cell_encoding(seed, rows, cols, depth):
    cells = random_cells(np.random.default_rng(seed), rows, cols)
    assert ansi.encode_lines(cells, depth) == encode_lines_cell_by_cell(cells, depth)


@pytest.mark.parametrize("depth", DEPTHS)
def test_encode_lines_of_a_dithered_frame_equals_the_cell_by_cell_encoding(depth):
    import termshade
    from termshade.output.present import Target, render_for, to_cells

    scene = termshade.make_scene("teapot")
    target = Target(kind="lines", glyphs="half", depth=depth or 256, cols=60, rows=20)
    cells = to_cells(render_for(scene, target), target)
    assert ansi.encode_lines(cells, depth) == encode_lines_cell_by_cell(cells, depth)
