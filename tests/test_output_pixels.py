"""Pixel protocols: kitty, sixel and iTerm2 encodings, decoded again."""

from __future__ import annotations

import io
import zlib

import numpy as np
import pytest
from PIL import Image

from sixel_decode import decode as decode_sixel
from termshade import kernels
from termshade.output import iterm, kitty, pixels, sixel
from termshade.plain import sixel as plain_sixel


def _image(h: int = 37, w: int = 53, seed: int = 1, holes: bool = True) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rgba = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    rgba[..., 3] = np.where(rng.random((h, w)) < 0.3, 0, 255) if holes else 255
    return rgba


# --- kitty ---------------------------------------------------------------------------


def test_kitty_command_small_is_one_chunk():
    assert kitty.command({"a": "d", "d": "I", "i": 7}) == b"\x1b_Ga=d,d=I,i=7\x1b\\"
    assert kitty.command({"a": "q"}, b"\0\0\0") == b"\x1b_Ga=q;AAAA\x1b\\"


def test_kitty_command_chunks_of_4096_keys_first():
    payload = bytes(range(256)) * 40  # 10240 bytes -> 13656 base64 bytes: 4 chunks
    data = kitty.command({"a": "T", "f": 24}, payload)
    chunks = data.split(b"\x1b\\")[:-1]
    assert len(chunks) == 4
    assert chunks[0].startswith(b"\x1b_Ga=T,f=24,m=1;")
    assert chunks[1].startswith(b"\x1b_Gm=1;") and chunks[2].startswith(b"\x1b_Gm=1;")
    assert chunks[3].startswith(b"\x1b_Gm=0;")
    assert all(len(c.partition(b";")[2]) == 4096 for c in chunks[:3])
    assert kitty.decode(data) == [({"a": "T", "f": "24"}, payload)]


@pytest.mark.parametrize("holes", [True, False])
def test_kitty_image_pixels_exact(holes):
    rgba = _image(holes=holes)
    (keys, raw), *rest = kitty.decode(kitty.image(rgba, cols=5, rows=3, image_id=9))
    assert rest == []
    assert (keys["a"], keys["s"], keys["v"], keys["c"], keys["r"]) == ("T", "53", "37", "5", "3")
    assert keys["o"] == "z" and keys["i"] == "9" and keys["q"] == "2"
    channels = 4 if holes else 3
    assert keys["f"] == str(8 * channels)
    got = np.frombuffer(zlib.decompress(raw), np.uint8).reshape(37, 53, channels)
    assert np.array_equal(got, rgba[..., :channels])


def test_kitty_frames_alternate_ids_and_delete_the_last():
    rgba = _image(8, 8)
    first = kitty.decode(kitty.frame(rgba, 2, 1, 0))
    second = kitty.decode(kitty.frame(rgba, 2, 1, 1, z=-1))
    a, b = kitty.IMAGE_IDS
    assert [k["i"] for k, _ in first] == [str(a)] and first[0][0]["C"] == "1"
    assert [(k["a"], k["i"]) for k, _ in second] == [("T", str(b)), ("d", str(a))]
    assert second[1][0]["d"] == "I"  # upper case: the data is freed too
    assert second[0][0]["z"] == "-1"


def test_kitty_shared_image_names_the_object():
    data = kitty.shared_image(
        "/termshade-1", 12, width=2, height=2, fmt=24, cols=1, rows=1, image_id=5, placement_id=1
    )
    ((keys, payload),) = kitty.decode(data)
    assert keys["t"] == "s" and keys["S"] == "12" and payload == b"/termshade-1"


# --- iTerm2 --------------------------------------------------------------------------


def test_iterm_image_is_the_png():
    rgba = _image()
    data = pixels.encode(rgba, "iterm", 6, 4)
    assert data.startswith(b"\x1b]1337;File=inline=1;") and data.endswith(b"\x07")
    ((args, png),) = iterm.decode(data)
    assert args["width"] == "6" and args["height"] == "4" and args["preserveAspectRatio"] == "0"
    assert int(args["size"]) == len(png)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(png))), rgba)


def test_iterm_natural_size_in_pixels():
    ((args, _),) = iterm.decode(pixels.encode(_image(5, 7), "iterm"))
    assert (args["width"], args["height"]) == ("7px", "5px")


# --- sixel ---------------------------------------------------------------------------


def test_sixel_bands_by_hand():
    # 7 rows x 2 columns: column 0 colour 0, column 1 colour 1. Band 0 (rows 0-5):
    # colour 0 has all six bits in column 0 ('~' = 63 + 63); colour 1 none in column
    # 0 ('?') and all in column 1. Band 1 (row 6): bit 0 only ('@' = 63 + 1).
    index = np.array([[0, 1]] * 7, np.uint8)
    assert sixel.bands(index, np.ones((7, 2), bool), 2) == b"#0~$#1?~-#0@$#1?@-"


def test_sixel_runs_longer_than_three_are_counted():
    index = np.zeros((1, 10), np.uint8)
    drawn = np.ones((1, 10), bool)
    assert sixel.bands(index, drawn, 1) == b"#0!10@-"
    assert sixel.bands(index[:, :3], drawn[:, :3], 1) == b"#0@@@-"
    drawn[0, 4:] = False  # a colour ends at its last drawn column
    assert sixel.bands(index, drawn, 1) == b"#0!4@-"
    drawn[0, :2] = False  # leading blanks are '?'
    assert sixel.bands(index, drawn, 1) == b"#0??@@-"


def test_sixel_registers_in_percent():
    palette = np.array([[255, 0, 128], [2, 1, 254]], np.uint8)
    # 255 -> 100, 128 -> 50.2 -> 50, 2 -> 0.78 -> 1, 1 -> 0.39 -> 0, 254 -> 99.6 -> 100
    assert sixel.registers(palette) == b"#0;2;100;0;50#1;2;1;0;100"


@pytest.mark.parametrize(("h", "w", "colors"), [(1, 1, 1), (6, 5, 3), (13, 40, 256), (64, 31, 17)])
def test_sixel_kernel_and_twin_agree(h, w, colors):
    rng = np.random.default_rng(h * w)
    index = rng.integers(0, colors, (h, w), dtype=np.uint8)
    drawn = rng.random((h, w)) < 0.7
    for runs in (False, True):
        if runs:  # long runs of one colour
            index = np.repeat(index[:, :1], w, axis=1)
        out = np.empty(sixel.data_bound(h, w, colors), np.uint8)
        n = sixel._bands_kernel(index, drawn, colors, out)
        twin = np.empty_like(out)
        m = plain_sixel.bands_kernel(index, drawn, colors, twin)
        assert out[:n].tobytes() == twin[:m].tobytes()


def test_sixel_image_decodes_to_its_palette_within_rounding():
    rgba = _image(30, 41, seed=3)
    data = sixel.image(rgba, colors=256)
    assert data.startswith(b'\x1bP0;1;0q"1;1;41;30') and data.endswith(b"\x1b\\")
    got, registers = decode_sixel(data)
    assert len(registers) <= 256
    covered = rgba[..., 3] > 0
    assert np.array_equal(got[..., 3] > 0, covered)  # uncovered pixels are left out
    # 8-bit -> percent -> 8-bit loses at most 255 / 200 < 1.3 levels; the palette
    # (median cut of random colours: the worst case) costs the rest
    err = np.abs(got[..., :3].astype(int) - rgba[..., :3])[covered]
    assert np.sqrt((err**2).mean()) < 40


def test_sixel_image_of_a_render_is_close(tmp_path):
    from termshade.api import make_scene
    from termshade.output.present import Target, present, render_for

    target = Target(kind="sixel", width=96, height=64, cols=0, rows=0)
    frame = render_for(make_scene("teapot"), target)
    got, registers = decode_sixel(present(frame, target))
    png = Target(kind="png", width=96, height=64)
    want = np.asarray(Image.open(io.BytesIO(present(frame, png))))
    assert np.array_equal(got[..., 3] > 0, want[..., 3] > 0)
    diff = got[..., :3].astype(float) - want[..., :3]
    # 256 registers from the frame's own colours: RMSE about 2 levels
    assert np.sqrt((diff**2)[frame.mask].mean()) < 4.0
    assert len(registers) <= 256


def test_sixel_few_registers_and_an_opaque_background():
    rgba = _image(12, 12, seed=5)
    got, registers = decode_sixel(sixel.image(rgba, colors=16, background=(10, 20, 30)))
    assert len(registers) <= 16
    assert np.all(got[..., 3] == 255)  # every pixel painted: the frame covers the last
    uncovered = rgba[..., 3] == 0
    assert np.all(np.abs(got[uncovered, :3].astype(int) - (10, 20, 30)) <= 2)


def test_sixel_numba_and_plain_paths_agree():
    rgba = _image(20, 20, seed=8)
    with kernels.forced("plain"):
        plain = sixel.image(rgba)
    with kernels.forced("numba"):
        compiled = sixel.image(rgba)
    assert plain == compiled


# --- streams and tmux ----------------------------------------------------------------


def test_passthrough_doubles_escapes():
    assert pixels.passthrough(b"\x1b_Ga=d\x1b\\") == b"\x1bPtmux;\x1b\x1b_Ga=d\x1b\x1b\\\x1b\\"
    two = pixels.passthrough(b"\x1b_Ga=d\x1b\\\x1b_Gi=2\x1b\\")
    assert two.count(b"\x1bPtmux;") == 2


def test_stream_places_and_clears():
    stream = pixels.PixelStream("kitty")
    first = stream.frame(_image(16, 8), 2, 3, 4, 1)
    assert first.startswith(b"\x1b7\x1b[3;4H") and first.endswith(b"\x1b8")
    assert stream.serial == 1 and stream.bytes_sent == len(first)
    cleared = kitty.decode(stream.clear())
    assert [(k["a"], k["d"]) for k, _ in cleared] == [("d", "I"), ("d", "I")]
    assert stream.clear() == b""  # nothing shown any more


def test_stream_sixel_frames_are_opaque():
    stream = pixels.PixelStream("sixel", background=(1, 2, 3))
    got, _ = decode_sixel(stream.frame(_image(12, 6), 0, 0, 1, 1))
    assert np.all(got[..., 3] == 255)
    assert stream.clear() == b"" and stream.serial == 0


def test_unknown_protocol():
    with pytest.raises(ValueError, match="unknown pixel protocol"):
        pixels.encode(_image(2, 2), "vt100")


def test_sixel_spacing_by_hand():
    # nearest neighbours: 0-3 (dist 3), 3-0 (3), 10-3 (7): median 3
    palette = np.array([[0, 0, 0], [3, 0, 0], [10, 0, 0]], np.uint8)
    assert sixel.spacing(palette) == pytest.approx(3.0)
    assert sixel.spacing(palette[:1]) == 0.0


def test_sixel_nearest_without_dither_is_the_nearest_colour():
    palette = np.array([[0, 0, 0], [100, 100, 100], [250, 0, 0]], np.uint8)
    rgb = np.array([[[10, 10, 10], [60, 60, 60], [200, 20, 20]]], np.uint8)
    assert sixel.nearest(rgb, palette, dither=False).tolist() == [[0, 1, 2]]


def test_sixel_dither_mixes_to_the_colour_and_is_fixed_in_screen_space():
    palette = np.array([[v, v, v] for v in range(0, 256, 4)], np.uint8)  # spacing 4
    flat = np.full((16, 16, 3), 102, np.uint8)  # between 100 and 104: half of each
    index = sixel.nearest(flat, palette)
    assert set(palette[index][..., 0].ravel().tolist()) == {100, 104}
    assert abs(palette[index][..., 0].mean() - 102) < 0.6
    wider = np.full((16, 40, 3), 102, np.uint8)
    wider[:, 20:] = 7  # something else changes elsewhere: the still region keeps its pattern
    assert np.array_equal(sixel.nearest(wider, palette)[:, :16], index)


@pytest.mark.parametrize("colors", [17, 256])
def test_sixel_nearest_kernel_and_twin_agree(colors):
    rng = np.random.default_rng(colors)
    rgb = rng.integers(0, 256, (21, 34, 3), dtype=np.uint8)
    palette = rng.integers(0, 256, (colors, 3), dtype=np.uint8)
    args = (np.ascontiguousarray(palette, np.int32), sixel.THRESHOLDS, 5.5, 1)
    out = np.empty((21, 34), np.uint8)
    twin = np.empty_like(out)
    sixel._nearest_kernel(rgb, *args, np.full(1 << 21, -1, np.int32), out)
    plain_sixel.nearest_kernel(rgb, *args, np.full(1 << 21, -1, np.int32), twin)
    assert np.array_equal(out, twin)


def test_stream_through_a_writer_names_the_frames_data():
    handed: dict[str, bytes] = {}

    def writer(raw: bytes) -> str:
        name = f"/frame-{len(handed)}"
        handed[name] = raw
        return name

    stream = pixels.PixelStream("kitty", writer=writer)
    rgba = _image(6, 5, holes=False)
    first = kitty.decode(stream.frame(rgba, 0, 0, 5, 1))
    second = kitty.decode(stream.frame(rgba, 0, 0, 5, 1))
    ((keys, name),) = first
    assert (keys["t"], keys["f"], keys["S"], keys["i"]) == (
        "s",
        "24",
        "90",
        str(kitty.IMAGE_IDS[0]),
    )
    assert handed[name.decode()] == rgba[..., :3].tobytes()
    assert [(k["a"], k["i"]) for k, _ in second] == [
        ("T", str(kitty.IMAGE_IDS[1])),
        ("d", str(kitty.IMAGE_IDS[0])),
    ]


def test_sixel_stream_keeps_its_palette_while_it_fits():
    stream = pixels.PixelStream("sixel", colors=64)
    rgba = np.zeros((24, 24, 4), np.uint8)
    rgba[..., 0] = np.arange(24)[None, :] * 10  # a red gradient
    rgba[..., 3] = 255
    first, _ = decode_sixel(stream.frame(rgba, 0, 0, 3, 2))
    assert stream.palettes_cut == 1
    again, _ = decode_sixel(stream.frame(rgba, 0, 0, 3, 2))
    assert stream.palettes_cut == 1 and np.array_equal(first, again)  # a still picture
    other = rgba[..., [2, 1, 0, 3]]  # blue: a new cut
    stream.frame(other, 0, 0, 3, 2)
    assert stream.palettes_cut == 2


def test_palette_error_by_hand():
    rgb = np.zeros((1, 9, 3), np.uint8)
    rgb[0, 8] = (3, 4, 0)  # every 8th pixel is measured: columns 0 and 8
    rgb[0, 4] = (200, 0, 0)  # not measured
    # nearest distances 0 and 5: RMS sqrt(25 / 2)
    err = sixel.palette_error(rgb, np.ones((1, 9), bool), np.array([[0, 0, 0]], np.uint8))
    assert err == pytest.approx(np.sqrt(12.5))
