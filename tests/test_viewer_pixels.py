"""The viewer in real pixels: images over blank cells, replaced, removed, decoded."""

from __future__ import annotations

import zlib
from dataclasses import replace

import numpy as np
import pytest

import termshade
from sixel_decode import decode as decode_sixel
from termshade.graphics import Pixels
from termshade.output import kitty
from termshade.output.present import render_for, rgba8
from termshade.viewer import Display, Viewer, initial_state, with_pixels
from termshade.viewer.frames import PIXELS, compose_screen, status_text
from termshade.viewer.state import scene_for

CELL = (4, 8)


@pytest.fixture(scope="module")
def scene():
    return termshade.make_scene("sphere")


def viewer(scene, protocol: str = "kitty", **start) -> Viewer:
    state = replace(initial_state(scene, PIXELS, (PIXELS, "half")), **start)
    display = Display(pixels=Pixels(protocol=protocol, cell=CELL))
    return Viewer(scene, state, display)


def images(data: bytes) -> list[tuple[dict[str, str], bytes]]:
    return kitty.decode(data)


def test_kitty_frames_are_the_rendered_picture_at_the_cells_pixel_size(scene):
    v = viewer(scene, light_time=1.5)
    data = v.frame((40, 12), 0.0)
    ((keys, raw),) = images(data)
    assert (keys["s"], keys["v"], keys["c"], keys["r"]) == ("160", "88", "40", "11")
    assert keys["C"] == "1" and keys["i"] == str(kitty.IMAGE_IDS[0])
    assert data.index(b"\x1b_G") > data.index(b"\x1b[?2026l")  # after the cells' update
    target = v.display.target(v.state, 40, 11)
    frame = render_for(scene_for(scene, v.state), target, v.state.light_time)
    channels = int(keys["f"]) // 8
    got = np.frombuffer(zlib.decompress(raw), np.uint8).reshape(88, 160, channels)
    assert np.array_equal(got, rgba8(frame.color, frame.mask)[..., :channels])


def test_each_kitty_frame_replaces_the_last(scene):
    v = viewer(scene)
    v.frame((40, 12), 0.0)
    second = images(v.frame((40, 12), 0.1))
    assert [(k["a"], k["i"]) for k, _ in second] == [
        ("T", str(kitty.IMAGE_IDS[1])),
        ("d", str(kitty.IMAGE_IDS[0])),
    ]


def test_glyphs_help_and_exit_remove_the_images(scene):
    v = viewer(scene)
    v.frame((40, 12), 0.0)
    v.keys(["g"])  # to half blocks: the image goes, glyphs come
    assert v.state.glyphs == "half"
    data = v.frame((40, 12), 0.1)
    assert [k["a"] for k, _ in images(data)] == ["d", "d"]
    assert "▀".encode() in data or "▄".encode() in data
    v.keys(["g"])
    assert images(v.frame((40, 12), 0.2))[0][0]["a"] == "T"
    v.keys(["h"])  # help: no image over it
    assert [k["a"] for k, _ in images(v.frame((40, 12), 0.3))] == ["d", "d"]
    v.keys(["h"])
    v.frame((40, 12), 0.4)
    assert [k["a"] for k, _ in images(v.close())] == ["d", "d"]
    assert v.close() == b""


def test_sixel_frames_cover_the_picture_and_glyphs_redraw_every_cell(scene):
    v = viewer(scene, "sixel")
    data = v.frame((30, 10), 0.0)
    got, registers = decode_sixel(data)
    assert got.shape == (72, 120, 4) and np.all(got[..., 3] == 255)  # opaque
    assert 1 < len(registers) <= 256
    v.frame((30, 10), 0.1)
    v.keys(["g"])
    full = v.frame((30, 10), 0.2)  # every cell drawn again covers the sixel pixels
    assert b"\x1bP" not in full
    assert v.screen.shown is not None and v.screen.shown.shape == (10, 30)
    assert len(full) > 30 * 9


def test_status_line_says_pixels(scene):
    state = initial_state(scene, PIXELS, (PIXELS, "half"))
    line = status_text(scene, state, 30.0, True, pixels="kitty")
    assert "pixels kitty" in line and "glyphs" not in line


def test_compare_in_pixels_keeps_labels_as_text(scene):
    v = viewer(scene, compare="shading")
    shown = compose_screen(scene, v.state, 62, 12, v.display)
    assert shown.image is not None and shown.image.shape == (11 * 8, 62 * 4, 4)
    rows = ["".join(chr(c) for c in row).lower() for row in shown.cells.chars]
    assert "flat" in rows[0] and "gouraud" in rows[0]  # 62 x 11 cells: two bands
    second = next(k for k, row in enumerate(rows) if "phong" in row)  # (then the status)
    assert 0 < second < len(rows) - 1
    for k in (0, second):  # the labels' rows are transparent
        assert not shown.image[8 * k : 8 * (k + 1)].any()
    assert shown.image[8:, :, 3].any()


def test_explain_marks_the_pixel_in_the_image(scene):
    v = viewer(scene, explain=True)
    shown = compose_screen(scene, v.state, 120, 30, v.display)
    h, w = shown.image.shape[:2]
    assert tuple(shown.image[h // 2, w // 2]) == (255, 40, 40, 255)
    assert w == shown.cols * CELL[0] < 120 * CELL[0]  # the panel's text is beside it


def test_with_pixels():
    sets = ("half", "braille")
    assert with_pixels("half", sets, "", None, False) == ("half", sets)
    assert with_pixels("half", sets, "kitty", None, False) == (PIXELS, (PIXELS, *sets))
    assert with_pixels("braille", sets, "kitty", "braille", False)[0] == "braille"
    assert with_pixels("braille", sets, "sixel", "braille", True)[0] == PIXELS


def test_a_resize_lays_the_image_out_again(scene):
    v = viewer(scene)
    v.frame((40, 12), 0.0)
    v.invalidate()  # SIGWINCH
    ((keys, _), (old, _)) = images(v.frame((30, 9), 0.1))
    assert (keys["s"], keys["v"], keys["c"], keys["r"]) == ("120", "64", "30", "8")
    assert old["a"] == "d"  # the image at the old size goes
    too_small = v.frame((10, 3), 0.2)  # "terminal too small": no image
    assert [k["a"] for k, _ in images(too_small)] == ["d", "d"]


def test_while_numpy_draws_kitty_frames_are_half_resolution(scene):
    v = viewer(scene)
    full = compose_screen(scene, v.state, 40, 12, v.display, engine="")
    coarse = compose_screen(scene, v.state, 40, 12, v.display, engine="numpy, compiling 40%")
    assert full.image.shape == (88, 160, 4) and coarse.image.shape == (44, 80, 4)
    assert (coarse.cols, coarse.rows) == (40, 11)  # the terminal scales it to the cells
    sixel = viewer(scene, "sixel")  # sixel pixels are the screen's: never scaled
    assert compose_screen(
        scene, sixel.state, 40, 12, sixel.display, engine="numpy"
    ).image.shape == (
        88,
        160,
        4,
    )
