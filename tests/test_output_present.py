"""The one presentation path (termshade.output.present)."""

import io

import numpy as np
import pytest
from PIL import Image

import termshade
from termshade.errors import UsageError
from termshade.output.present import (
    Target,
    file_kind,
    present,
    present_cells,
    render_for,
    rgba8,
    save,
    to_cells,
)


def test_rgba8_rounds_halves_up_as_to_rgb8_does():
    # 255 * c: 0.5 -> 1 (half up; half to even would give 0), 127.5 -> 128,
    # 0.7071 (the lecture's worked example) -> 180.31 -> 180; clamped outside [0, 1]
    c = np.array([[[np.float32(0.5 / 255), 0.5, 0.7071], [-1.0, 2.0, np.nan]]], np.float32)
    mask = np.array([[True, False]])
    out = rgba8(c, mask)
    assert out.dtype == np.uint8 and out.shape == (1, 2, 4)
    assert out[0, 0].tolist() == [1, 128, 180, 255]
    assert out[0, 1].tolist() == [0, 255, 0, 0]


@pytest.mark.parametrize(
    "target, expected",
    [
        (Target(kind="png", width=64, height=48), (64, 48, 1.0)),
        (Target(kind="lines", glyphs="half", cols=20, rows=5), (20, 10, 1.0)),
        (Target(kind="lines", glyphs="braille", cols=20, rows=5, cell_aspect=2.4), (40, 20, 1.2)),
        (Target(kind="txt", glyphs="half", cols=20, rows=5), (20, 5, 2.0)),  # txt: one per cell
    ],
)
def test_pixels_follow_the_kind_and_glyph_set(target, expected):
    w, h, aspect = target.pixels()
    assert (w, h) == expected[:2] and aspect == pytest.approx(expected[2])


def test_line_modes_render_quadrants_for_half():
    t = Target(kind="lines", glyphs="half", cols=20, rows=5)
    assert t.pixels("wire")[:2] == (40, 10)


def test_unknown_kind_and_glyphs_are_refused():
    with pytest.raises(ValueError):
        Target(kind="mp4")
    with pytest.raises(ValueError):
        Target(glyphs="sextant-someday")


def test_file_kind_is_the_one_format_check(tmp_path):
    assert file_kind("a/B.PNG", (".png", ".txt")) == "png"
    with pytest.raises(UsageError, match=r"unknown output format '\.mp4' \(known: \.png, \.txt\)"):
        file_kind("x.mp4", (".png", ".txt"))
    with pytest.raises(UsageError, match=r"unknown output format \(none\)"):
        file_kind("x", (".png",))


@pytest.fixture(scope="module")
def cube():
    return termshade.make_scene("cube")


def test_png_is_the_frame_rgba(cube):
    target = Target(kind="png", width=40, height=30)
    frame = render_for(cube, target)
    img = np.asarray(Image.open(io.BytesIO(present(frame, target))))
    assert img.shape == (30, 40, 4)
    assert np.array_equal(img, rgba8(frame.color, frame.mask))


def test_lines_are_the_cells_encoded_and_plain_without_colour(cube):
    colour = Target(kind="lines", glyphs="half", depth=256, cols=24, rows=8)
    frame = render_for(cube, colour)
    data = present(frame, colour)
    assert data.startswith(b"\x1b[0m") and b"38;5;" in data and data.endswith(b"\n")
    plain = Target(kind="lines", glyphs="half", depth=0, cols=24, rows=8)
    text = present(frame, plain).decode()
    assert "\x1b" not in text and "\u2580" in text + "\u2584"
    assert text == present_cells(to_cells(frame, plain), plain).decode()


def test_txt_is_ascii_without_escapes_even_with_a_depth(cube):
    target = Target(kind="txt", glyphs="half", depth=16777216, cols=30, rows=10)
    text = present(render_for(cube, target), target).decode()
    assert "\x1b" not in text and len(text.splitlines()) == 10
    assert set(text) <= set(".,:-=+*#%@ \n")


def test_streams_are_not_single_frames(cube):
    frame = render_for(cube, Target(kind="png", width=8, height=8))
    with pytest.raises(ValueError):
        present(frame, Target(kind="cast"))


def test_overlays_are_part_of_the_target(cube):
    plain = render_for(cube, Target(kind="png", width=40, height=30))
    depth = render_for(cube, Target(kind="png", width=40, height=30, shows=("depth",)))
    assert not np.array_equal(plain.color, depth.color)
    assert np.array_equal(plain.mask, depth.mask)


def test_save_writes_by_suffix_and_refuses_others(tmp_path, cube):
    frame = render_for(cube, Target(kind="png", width=20, height=10))
    save(frame, tmp_path / "a.npy")
    assert np.array_equal(np.load(tmp_path / "a.npy"), frame.color)
    with pytest.raises(UsageError, match="unknown output format"):
        save(frame, tmp_path / "a.gif")


def test_supersampled_frames_have_the_target_size_and_line_modes_one_sample():
    scene = termshade.make_scene("sphere")
    target = Target(kind="lines", glyphs="sextant", cols=12, rows=4, samples=3)
    assert target.supersampling("shade") == 3 and target.supersampling("wire") == 1
    assert Target(kind="png", samples=3).supersampling() == 1
    frame = render_for(scene, target)
    assert frame.color.shape == (12, 24, 3) and frame.mask.shape == (12, 24)
    assert ((frame.face >= 0) == frame.mask).all()
    assert np.isinf(frame.depth[~frame.mask]).all() and np.isfinite(frame.depth[frame.mask]).all()
    with pytest.raises(ValueError, match="samples"):
        Target(samples=0)


def test_too_many_cells_for_their_glyphs_is_an_error_in_cells():
    # ascii draws 4x8 pixels a cell: 2100x1100 cells would be 8400x8800 pixels,
    # over 2**26 (67,108,864), refused before anything is allocated
    import termshade
    from termshade.errors import UsageError
    from termshade.output.present import Target, render_for

    target = Target(kind="lines", glyphs="ascii", depth=16777216, cols=2100, rows=1100)
    with pytest.raises(UsageError, match="2100x1100 cells of ascii glyphs are a 8400x8800"):
        render_for(termshade.make_scene("cube"), target)


def test_line_colours_too_dark_to_see_are_left_to_the_terminal():
    from termshade.output.cells import Cells
    from termshade.output.present import DARK_LINE, readable_lines

    fg = np.array([[[5, 5, 5], [204, 52, 1], [70, 70, 70], [0, 0, 0]]], np.uint8)
    has = np.array([[True, True, True, False]])
    bg = fg[:, ::-1].copy()  # 0 0 0 (unset), #464646, orange, #050505
    has_bg = has[:, ::-1].copy()
    cells = Cells(np.full((1, 4), 0x2580, np.uint32), fg, bg, has, has_bg)
    out = readable_lines(cells)
    # #050505 (OKLab L 0.07) goes, as a foreground and as a background (no black block
    # where a dark line shares a cell with a light one); orange (0.58), #464646 (0.41) stay
    assert out.has_fg.tolist() == [[False, True, True, False]]
    assert out.has_bg.tolist() == [[False, True, True, False]]
    assert np.array_equal(out.fg, fg) and np.array_equal(out.bg, bg) and DARK_LINE == 0.3
    assert readable_lines(out) is out  # nothing left to change


def test_a_black_material_wireframe_is_drawn_in_the_default_foreground():
    from termshade.output.palette import oklab

    for glyphs, depth, mode in [
        (glyphs, depth, mode)
        for glyphs, depth in (("sextant", 2**24), ("half", 256))  # half: tmux's default
        for mode in ("wire", "cull", "shade")
    ]:
        scene = termshade.make_scene("tux", settings={"mode": mode})
        target = Target(kind="lines", glyphs=glyphs, depth=depth, cols=60, rows=20)
        cells = to_cells(render_for(scene, target), target, mode)
        shown = oklab(cells.fg[cells.has_fg])[:, 0]
        if mode == "shade":  # lit faces keep their dark colours
            assert shown.min() < 0.3
        else:
            assert len(shown) and shown.min() >= 0.3
            assert (~cells.has_fg & (cells.chars != 0x20)).sum() > 50  # the black body's lines
            behind = oklab(cells.bg[cells.has_bg])[:, 0]
            assert not len(behind) or behind.min() >= 0.3  # no black blocks


@pytest.mark.parametrize("depth", [256, 16])
@pytest.mark.parametrize("mode", ["wire", "cull", "fill"])
def test_unlit_modes_in_a_palette_are_one_colour_not_a_pattern(mode, depth):
    from termshade.output.palette import for_depth

    scene = termshade.make_scene("teapot", settings={"mode": mode})  # one material
    target = Target(kind="lines", glyphs="half", depth=depth, cols=60, rows=20)
    cells = to_cells(render_for(scene, target), target, mode)
    shown = {tuple(c) for c in cells.fg[cells.has_fg].tolist()}
    shown |= {tuple(c) for c in cells.bg[cells.has_bg].tolist()}
    palette = for_depth(depth)
    assert palette is not None and len(shown) == 1  # the copper's nearest: no dashes, no
    # checkerboard
    assert shown <= {tuple(c) for c in palette.rgb.tolist()}


@pytest.mark.parametrize(
    "name, suffix",
    [
        ("x.png", ".png"),
        ("x.PNG", ".PNG"),
        ("a/b.c/d", ""),
        ("a/b.c/d.ans", ".ans"),
        (".png", ""),
        ("a.", ""),  # (Python 3.14's pathlib says ".")
        ("a..png", ".png"),
        ("dir/x.png/", ".png"),
        ("x.png/.", ".png"),
        ("x.tar.gz", ".gz"),
        ("/", ""),
        ("", ""),
        ("./x.npy", ".npy"),
        ("a//b.six", ".six"),
        ("..", ""),
        ("x/..", ""),
        (".hidden.txt", ".txt"),
        ("a.b/", ".b"),
    ],
)
def test_suffix_of_is_pathlibs_suffix(name, suffix):
    """PurePath(name).suffix of Python 3.11-3.13, without importing pathlib."""
    from termshade.output.present import suffix_of

    assert suffix_of(name) == suffix
