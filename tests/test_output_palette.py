"""Palettes and quantisation (termshade.output.palette): OKLab, the xterm palettes,
the ordered dither and the plain twin of its kernel."""

from __future__ import annotations

import numpy as np
import pytest

import termshade
from termshade import kernels
from termshade.output import palette as P
from termshade.output.cells import to_rgb8
from termshade.output.color import rgb_to_16, rgb_to_256
from termshade.output.palette import XTERM16, XTERM256, Palette, oklab, quantize


def fresh(pal: Palette) -> Palette:
    """The same colours with an empty pair cache."""
    return Palette.from_rgb(
        pal.rgb, pal.name, pal.weight, pal.light_weight, pal.floor, pal.lift, pal.hue_turn
    )


def patch(rgb: tuple[int, int, int], h: int = 16, w: int = 16) -> np.ndarray:
    return np.full((h, w, 3), rgb, np.uint8)


def delta_e(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(P.oklab_float(a) - P.oklab_float(b)))


def test_srgb_to_linear_by_hand():
    # 0.5: ((0.5 + 0.055) / 1.055) ** 2.4 = 0.526066 ** 2.4 = 0.214041
    # 0.04: 0.04 / 12.92 = 0.0030960
    assert P.srgb_to_linear(np.array([0.5, 0.04, 1.0])) == pytest.approx(
        [0.214041, 0.0030960, 1.0], abs=1e-6
    )


def test_node_tables_fill_only_what_a_frame_meets():
    tables = P.NodeTables()
    image = np.array([[[0, 0, 0], [115, 72, 29]], [[255, 255, 255], [115, 72, 30]]], np.uint8)
    tables.fill(P.node_of(image))
    met = np.unique(P.node_of(image))
    assert np.flatnonzero(tables.known).tolist() == met.tolist()
    # a node's row is its bytes' OKLab (float32 values), and the Jacobian of oklab_float
    node = int(P.node_of(np.array([115, 72, 29], np.uint8)))
    c = tables.rgb[node]
    assert tables.lab[node] == pytest.approx(oklab(c.astype(np.int32)).astype(np.float64), abs=0)
    hi, lo = c + [0, 2, 0], c - [0, 2, 0]
    slope = (P.oklab_float(hi) - P.oklab_float(lo)) / 4.0
    assert tables.jac[node][:, 1] == pytest.approx(slope, abs=1e-15)


def test_node_tables_in_any_batches_equal_the_whole_grid():
    whole = P.node_tables()
    parts = P.NodeTables()
    for part in np.array_split(np.random.default_rng(7).permutation(len(parts.known)), 13):
        parts.fill(part)
    for got, want in zip(parts.tables(), whole, strict=True):
        assert np.array_equal(got, want)


def test_oklab_white_black_red_by_hand():
    white, black, red = oklab(np.array([[255, 255, 255], [0, 0, 0], [255, 0, 0]]))
    assert white == pytest.approx([1.0, 0.0, 0.0], abs=1e-4)
    assert black == pytest.approx([0.0, 0.0, 0.0], abs=1e-7)
    # red: LMS = M1[:, 0] = (0.41222, 0.21190, 0.08830), cube roots (0.74434, 0.59617,
    # 0.44534); L = 0.21045*0.74434 + 0.79362*0.59617 - 0.00407*0.44534 = 0.62796
    assert red == pytest.approx([0.6280, 0.2249, 0.1258], abs=1e-4)
    assert oklab(np.zeros((2, 0, 3), np.uint8)).shape == (2, 0, 3)


def test_oklab_greys_have_no_chroma_and_lightness_cbrt_of_linear():
    grey = oklab(np.array([[128, 128, 128]]))[0]
    # linear(128/255) = 0.215861, cbrt = 0.59987
    assert grey == pytest.approx([0.59987, 0.0, 0.0], abs=1e-4)


def test_bayer_matrices():
    assert P.bayer(2).tolist() == [[0, 2], [3, 1]]
    assert sorted(P.BAYER.ravel().tolist()) == list(range(64))
    assert P.BAYER[0, :4].tolist() == [0, 32, 8, 40]


def test_xterm_palettes_map_back_to_their_terminal_numbers():
    assert len(XTERM256) == 240 and len(XTERM16) == 16
    assert (rgb_to_256(XTERM256.rgb) == np.arange(16, 256)).all()
    assert (rgb_to_16(XTERM16.rgb) == np.arange(16)).all()
    assert tuple(XTERM256.rgb[233 - 16]) == (18, 18, 18)
    assert tuple(XTERM256.rgb[58 - 16]) == (95, 95, 0)
    assert XTERM256.lab == pytest.approx(oklab(XTERM256.rgb))


def test_palette_checks():
    with pytest.raises(ValueError):
        Palette.from_rgb(np.zeros((0, 3)))
    with pytest.raises(ValueError):
        Palette.from_rgb(np.zeros((257, 3)))
    with pytest.raises(ValueError):
        Palette.from_rgb(np.full((2, 3), 256))
    with pytest.raises(ValueError):
        quantize(np.zeros((2, 3)), XTERM16)
    assert not XTERM16.rgb.flags.writeable
    with pytest.raises(ValueError):
        Palette.from_rgb(np.zeros((2, 3)), light_weight=1.5)
    assert Palette.from_rgb(np.zeros((2, 3)), weight=0.3).light_weight == 0.3  # one weight
    assert XTERM256.weight == XTERM16.weight == P.LAMBDA == 0.1
    assert (XTERM256.floor, XTERM256.lift) == (P.FLOOR_256, P.LIFT_256) == (0.185, 0.14)
    assert XTERM16.floor == XTERM16.lift == 0.0
    assert Palette.from_rgb(np.eye(3) * 255, floor=0.5).lift == 0.5  # the floor unless given
    for bad in ({"floor": 1.5}, {"floor": -0.1}, {"floor": 0.3, "lift": 0.4}, {"hue_turn": 2}):
        with pytest.raises(ValueError):
            Palette.from_rgb(np.eye(3) * 255, **bad)
    with pytest.raises(ValueError):  # above the lightest entry: no colour could be drawn
        Palette.from_rgb(np.zeros((2, 3)), floor=0.1)
    assert XTERM256.light_weight == P.LIGHT_WEIGHT == 0.6
    assert XTERM16.light_weight == P.LIGHT_WEIGHT_16 == 0.3


def test_weight_follows_lightness_by_hand():
    # 0.1 up to L 0.3, 0.6 from L 0.45, linear between: at 0.375, halfway, 0.35;
    # at 0.42, 0.8 of the way, 0.1 + 0.5 * 0.8 = 0.5
    got = P.weight_at(np.array([0.0, 0.2, 0.3, 0.375, 0.42, 0.45, 0.9]), 0.1, 0.6)
    assert got == pytest.approx([0.1, 0.1, 0.1, 0.35, 0.5, 0.6, 0.6], abs=1e-12)
    assert P.weight_at(0.5, 0.2, 0.2) == pytest.approx(0.2)


@pytest.mark.parametrize(("weight", "light"), [(None, None), (0.1, 0.1), (1.0, 1.0), (0.0, 0.6)])
def test_palette_colours_are_themselves(weight, light):
    # whatever the weight: a node that draws A alone (every node at weight 1) takes the
    # nearer of its two nearest entries, and a pixel of a palette colour is that colour;
    # but 233, lighter than XTERM256's lift, is drawn above its floor (as 234)
    for base in (XTERM256, XTERM16):
        pal = base if weight is None else Palette.from_rgb(base.rgb, base.name, weight, light)
        img = pal.rgb[None, :, :]
        own = np.arange(len(pal))
        if pal.floor:
            own[233 - 16] = 234 - 16
        assert (quantize(img, pal) == own).all()
        assert (quantize(img, pal, dither=False) == own).all()
        assert (quantize(img, pal, cell=(2, 3)) == own).all()


def test_band_lightness_by_hand():
    # L of a grey v is cbrt(linear(v / 255)): 232 (8): 8/255 = 0.031373 <= 0.04045, so
    # 0.031373 / 12.92 = 0.0024282, cbrt 0.13444; 233 (18): ((0.070588 + 0.055) / 1.055)
    # ** 2.4 = 0.119041 ** 2.4 = 0.0060486, cbrt 0.18220; 234 (28): 0.156212 ** 2.4 =
    # 0.011612, cbrt 0.22645
    lab = XTERM256.lab
    assert lab[232 - 16, 0] == pytest.approx(0.13444, abs=1e-4)
    assert lab[233 - 16, 0] == pytest.approx(0.18220, abs=1e-4)
    assert lab[234 - 16, 0] == pytest.approx(0.22645, abs=1e-4)
    band = np.flatnonzero(lab[:, 0] < XTERM256.floor) + 16
    assert band.tolist() == [16, 232, 233]  # black and the two darkest greys
    assert lab[232 - 16, 0] < XTERM256.lift < lab[233 - 16, 0]


def test_dark_brown_is_not_the_background():
    # #1f1308, the teapot's ambient (L 0.1995): its nearest xterm colour in OKLab is the
    # grey 233 (#121212, the background of many terminals), 0.033 from it; with the
    # floor it is 234 (#1c1c1c), 0.039 from it, one calm colour (no lattice of dots)
    colour = (0x1F, 0x13, 0x08)
    plain = Palette.from_rgb(XTERM256.rgb, "no floor", XTERM256.weight, XTERM256.light_weight)
    assert quantize(patch(colour, 1, 1), plain, dither=False)[0, 0] == 233 - 16
    assert delta_e(np.array([18, 18, 18]), np.array(colour)) == pytest.approx(0.0331, abs=5e-4)
    assert quantize(patch(colour, 1, 1), XTERM256, dither=False)[0, 0] == 234 - 16
    idx = quantize(patch(colour), XTERM256)
    assert (idx == 234 - 16).all()
    assert delta_e(np.array([28, 28, 28]), np.array(colour)) == pytest.approx(0.0390, abs=5e-4)


@pytest.mark.parametrize(
    ("colour", "in_band"),
    [
        ((0x1F, 0x08, 0x00), False),  # Tux's feet in the dark, L 0.171 (nearest: 233)
        ((0x14, 0x14, 0x14), False),  # a grey just lighter than 233
        ((0x0A, 0x0A, 0x0A), False),  # L cbrt(10 / 255 / 12.92) = 0.1448
        ((0x09, 0x09, 0x09), True),  # near black, L cbrt(9 / 255 / 12.92) = 0.1398
        ((0x04, 0x02, 0x00), True),
        ((0x12, 0x12, 0x12), False),  # 233 itself (L 0.182 > the lift)
        ((0x08, 0x08, 0x08), True),  # 232 itself (L 0.134)
    ],
)
def test_only_near_black_takes_the_band(colour, in_band):
    band = {16 - 16, 232 - 16, 233 - 16}
    idx = quantize(patch(colour), XTERM256)
    assert np.isin(idx, list(band)).all() == in_band
    assert np.isin(idx, list(band)).any() == in_band


def test_a_dither_keeps_to_the_hue():
    # #2a1e0c (the teapot's brown at a grazing light, OKLab hue 76 degrees) had been grey
    # 234 with dots of green 22 (#005f00, hue 142): an entry more than 30 degrees off the
    # hue of a chromatic colour is in no pair drawn for it
    assert XTERM256.hue_turn == P.HUE_TURN_256 == 0.866 and XTERM16.hue_turn == 0.5
    colour = (0x2A, 0x1E, 0x0C)
    used = set((quantize(patch(colour, 16, 16), XTERM256) + 16).ravel().tolist())
    assert 22 not in used and 234 in used
    q = P.oklab_float(np.array(colour))
    for b in used:
        e = XTERM256.lab[b - 16].astype(float)
        if np.hypot(e[1], e[2]) >= P.HUE_FROM:
            assert e[1:] @ q[1:] >= 0.866 * np.hypot(e[1], e[2]) * np.hypot(q[1], q[2])
    # the rule by hand: the colour at hue 0 (0.03, 0); an entry at (0.1, 0.05) is
    # atan(0.5) = 26.6 degrees off (allowed), (0.1, 0.1) 45 (off), (-0.1, 0.1) 135 (off);
    # an entry or a colour of chroma under 0.02: no rule
    off = P._off_hue.py_func
    assert not off(0.1, 0.05, 0.03, 0.0, 0.866)
    assert off(0.1, 0.1, 0.03, 0.0, 0.866)
    assert off(-0.1, 0.1, 0.03, 0.0, 0.866)
    assert not off(-0.1, 0.1, 0.019, 0.0, 0.866)
    assert not off(-0.014, 0.014, 0.03, 0.0, 0.866)
    assert not off(-0.1, 0.1, 0.03, 0.0, -1.0)  # no rule at all
    assert not off(-0.1, 0.0, 0.1, 0.0, -1.0)  # not even for opposite hues
    # the browns of the shadow's edge: grey 237, without the dots of dark red 88 (hue
    # 29; #503214's grid node (81, 48, 18) is at 60.0 degrees, 30.8 off); the lit copper
    # keeps 94 (hue 80) with a grey (test_copper_is_not_olive)
    brown = (0x50, 0x32, 0x14)
    assert set((quantize(patch(brown, 16, 16), XTERM256) + 16).ravel().tolist()) == {237}


def test_a_palette_colour_is_itself_where_its_node_draws_a_pair():
    # bytes 145..151 share node level 26, whose byte is 148: the node (148, 148, 148) of
    # the palette (150, 148, 148), grey 118, grey 178, at weight 0, takes the pair of
    # the greys (their mix at t = 1/2 is the node exactly, cost 0 against the distance
    # of (150, 148, 148)); a pixel of the node's colour is dithered half and half, a
    # pixel of the palette colour is that colour
    assert P._NODE_OF_BYTE[145:152].tolist() == [26] * 7 and P._NODE_VALUES[26] == 148
    for choice in ("numba", "plain"):
        pal = Palette.from_rgb(np.array([[150, 148, 148], [118] * 3, [178] * 3]), weight=0.0)
        with kernels.forced(choice):
            grey = quantize(patch((148, 148, 148), 8, 8), pal)
            assert sorted(np.unique(grey).tolist()) == [1, 2]
            assert grey.mean() == pytest.approx(1.5)
            assert (quantize(patch((150, 148, 148), 8, 8), pal) == 0).all()
            assert (quantize(patch((150, 148, 148), 8, 8), pal, dither=False) == 0).all()


def test_copper_is_not_olive():
    # #73481d: its nearest xterm colours are 94 (#875f00) and olive 58 (#5f5f00), both
    # 0.081 away. It is drawn as 94 with the grey 239 (#4e4e4e): no olive pixel and no
    # far dot (at weight 0.1 it was olive 58 with one pixel in four of magenta 125, 0.185
    # from copper: right on average, seen as olive and magenta); the mix halves 94's
    # error and keeps the hue and chroma
    colour = (0x73, 0x48, 0x1D)
    assert quantize(patch(colour, 1, 1), XTERM256, dither=False)[0, 0] != 58 - 16
    idx = quantize(patch(colour), XTERM256)
    used = np.unique(idx)
    assert 58 - 16 not in used and len(used) == 2
    assert max(delta_e(XTERM256.rgb[i], np.array(colour)) for i in used) < 0.09
    mean = XTERM256.rgb[idx].reshape(-1, 3).mean(axis=0)
    assert delta_e(mean, np.array(colour)) < 0.05
    assert delta_e(np.array([95, 95, 0]), np.array(colour)) > 0.08  # 58 alone
    assert delta_e(np.array([135, 95, 0]), np.array(colour)) > 0.08  # 94 alone
    lab, own = P.oklab_float(mean), P.oklab_float(np.array(colour))
    hue = np.degrees(np.arctan2(lab[2], lab[1]) - np.arctan2(own[2], own[1]))
    assert abs(hue) < 25  # copper 63 degrees, the mix 86; olive 58 alone is 110
    assert np.hypot(lab[1], lab[2]) == pytest.approx(np.hypot(own[1], own[2]), rel=0.1)


def best_mix(colour: tuple[int, int, int], radius: float) -> float:
    """The least OKLab distance to ``colour`` of a two-colour mix (in bytes, at the best
    ratio) of xterm colours each within ``radius`` of it."""
    c = np.array(colour, float)
    own = P.oklab_float(c)
    rgb = XTERM256.rgb.astype(float)
    near = np.flatnonzero(np.linalg.norm(P.oklab_float(rgb) - own, axis=1) < radius)
    best = np.inf
    for i in near:
        for j in near:
            if i != j:
                e = rgb[j] - rgb[i]
                t = np.clip(np.dot(c - rgb[i], e) / np.dot(e, e), 0, 1)
                best = min(best, float(np.linalg.norm(P.oklab_float(rgb[i] + t * e) - own)))
    return best


def test_copper_has_no_near_pair_that_mixes_within_0_02():
    # why the test above allows 0.05: of the xterm colours within 0.09 of #73481d the
    # best mix is 0.0456 away (94 and 239, the pair drawn); within 0.13 still 0.028
    # (olive 58 and 88); 0.02 takes a dot 0.137 away or more (58 with red 124, or with
    # magenta 125)
    copper = (0x73, 0x48, 0x1D)
    assert best_mix(copper, 0.09) == pytest.approx(0.0456, abs=5e-4)
    assert best_mix(copper, 0.13) > 0.02
    idx = quantize(patch(copper), XTERM256)
    mean = XTERM256.rgb[idx].reshape(-1, 3).mean(axis=0)
    assert delta_e(mean, np.array(copper)) < best_mix(copper, 0.09) + 0.001


def test_a_far_mix_is_measured_with_its_own_oklab():
    # #503214 (L 0.35): through the Jacobian at the colour, the grey 237 (#3a3a3a) with
    # a few dots of magenta 89 (#87005f) seemed best; their mix is 0.063 from it, further
    # than 237 alone (0.0615), in a magenta hue. Measured again: 237 with dark red 88
    # (#870000), 0.049 away, red-brown. (XTERM256's hue rule keeps both 89 and 88 out,
    # test_a_dither_keeps_to_the_hue: here it is off)
    colour = (0x50, 0x32, 0x14)
    assert delta_e(np.array([58, 58, 58]), np.array(colour)) == pytest.approx(0.0615, abs=5e-4)
    base = XTERM256
    any_hue = Palette.from_rgb(base.rgb, "", base.weight, base.light_weight, base.floor, base.lift)
    idx = quantize(patch(colour), any_hue)
    assert sorted(np.unique(idx) + 16) == [88, 237]
    mean = XTERM256.rgb[idx].reshape(-1, 3).mean(axis=0)
    assert delta_e(mean, np.array(colour)) == pytest.approx(0.049, abs=2e-3)
    lab = P.oklab_float(mean)
    assert lab[1] > 0 and lab[2] > 0  # warm


def test_a_lit_colour_is_not_dotted_where_its_nearest_is_close():
    # #905a25 (OKLab L 0.52, weight 0.6 there) is 94 (#875f00, 0.033 away) alone; at the
    # weight of the dark, 0.1, it was 94 with dots of 95 (#875f5f), pink-grey
    colour = (0x90, 0x5A, 0x25)
    assert np.unique(quantize(patch(colour), XTERM256)).tolist() == [94 - 16]
    flat = Palette.from_rgb(XTERM256.rgb, "flat", 0.1)
    assert np.unique(quantize(patch(colour), flat)).tolist() == [94 - 16, 95 - 16]


def test_sixteen_colours_dither_a_dark_colour_instead_of_black():
    colour = (60, 20, 20)
    idx = quantize(patch(colour), XTERM16)
    assert (idx != 0).any() and (idx == 0).any()
    mean = XTERM16.rgb[idx].reshape(-1, 3).mean(axis=0)
    assert delta_e(mean, np.array(colour)) < delta_e(np.zeros(3), np.array(colour))


def test_ratio_follows_the_bayer_thresholds():
    # a two-colour palette: black and (64, 0, 0); (16, 0, 0) is a quarter of the way,
    # so B exactly where (k + 1/2) / 64 < 1/4, i.e. k < 15.5: 16 of the 64 pixels
    pal = Palette.from_rgb(np.array([[0, 0, 0], [64, 0, 0]]))
    idx = quantize(patch((16, 0, 0), 8, 8), pal)
    assert (idx == (P.BAYER < 16)).all()
    shifted = quantize(patch((16, 0, 0), 8, 8), pal, origin=(3, 5))
    assert (shifted == np.roll(P.BAYER < 16, (-3, -5), axis=(0, 1))).all()


def test_still_region_does_not_change_when_the_light_moves_elsewhere():
    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (48, 64, 3)).astype(np.uint8)
    other = img.copy()
    other[:, 40:] = rng.integers(0, 256, (48, 24, 3))
    for pal in (XTERM256, XTERM16):
        a, b = quantize(img, pal), quantize(other, pal)
        assert (a[:, :40] == b[:, :40]).all()
        # a sub-image drawn with its screen origin gives the same indices
        assert (quantize(img[10:30, 7:33], pal, origin=(10, 7)) == a[10:30, 7:33]).all()


@pytest.mark.parametrize("n", [1, 2, 16, 240, 256, 5, 40])
def test_plain_twin_gives_the_same_indices(n):
    rng = np.random.default_rng(n)
    colours = rng.integers(0, 256, (n, 3)) if n not in (16, 240) else None
    base = (
        XTERM16
        if n == 16
        else XTERM256
        if n == 240
        else Palette.from_rgb(colours, light_weight=0.5)
    )
    if n in (5, 40):  # a floor at the lightest entry (one entry left) or mid-way; a hue rule
        top = float(np.sort(base.lab[:, 0])[-1 if n == 5 else n // 2])
        turn = 0.5 if n == 5 else 0.866
        base = Palette.from_rgb(colours, "", 0.2, 0.5, floor=top, lift=top * 0.8, hue_turn=turn)
    img = rng.integers(0, 256, (40, 56, 3)).astype(np.uint8)
    img[:8] = np.linspace(0, 255, 56).astype(np.uint8)[None, :, None]  # greys
    img[8:12] = np.resize(base.rgb, (4 * 56, 3)).reshape(4, 56, 3)  # its own colours
    got = {}
    for choice in ("numba", "plain"):
        pal = fresh(base)
        with kernels.forced(choice):
            got[choice] = [
                quantize(img, pal),
                quantize(img, pal, origin=(-3, 11)),
                quantize(img, pal, dither=False),
                quantize(img, pal, cell=(2, 3), origin=(-3, 4)),
                quantize(img, pal, cell=(2, 4), single=True),
            ]
    for a, b in zip(got["numba"], got["plain"], strict=True):
        assert (a == b).all()
    # and a cache filled by the other twin gives the same again
    pal = fresh(base)
    with kernels.forced("numba"):
        quantize(img, pal)
    with kernels.forced("plain"):
        assert (quantize(img, pal) == got["numba"][0]).all()


def test_a_frame_of_640x384_in_a_few_milliseconds():
    rng = np.random.default_rng(0)
    img = np.repeat(np.linspace(0, 255, 640)[None, :, None], 384, 0).repeat(3, 2)
    img = (img + rng.integers(0, 3, img.shape)).clip(0, 255).astype(np.uint8)
    pal = Palette.from_rgb(rng.integers(0, 256, (256, 3)))
    with kernels.forced("numba"):
        quantize(img[:2, :2], fresh(pal))  # compiled or loaded
        best = min(_timed(lambda: quantize(img, pal)) for _ in range(3))
    assert best < 0.05


def _timed(job) -> float:
    import time

    t0 = time.perf_counter()
    job()
    return time.perf_counter() - t0


def test_cells_dithered_as_wholes():
    # t = 1/4 in sextant cells: a cell of Bayer rank k draws floor(6/4 + 1 - (k + 1/2)/64)
    # pixels in B: 2 where k < 32, else 1; the first in the cell's order are sub-pixels
    # 1 and 4 (row by row: (0, 0) then (1, 1)); in a checkerboard of 2x2-cell blocks
    # the order is reversed: sub-pixels 6 and 3 ((2, 1) then (1, 0))
    pal = Palette.from_rgb(np.array([[0, 0, 0], [64, 0, 0]]))
    idx = quantize(patch((16, 0, 0), 3 * 8, 2 * 8), pal, cell=(2, 3))
    for r in range(8):
        for c in range(8):
            sub = idx[3 * r : 3 * r + 3, 2 * c : 2 * c + 2].ravel()
            two = P.BAYER[r, c] < 32
            if (r // 2 + c // 2) % 2 == 0:
                want = [1, 0, 0, 1, 0, 0] if two else [1, 0, 0, 0, 0, 0]
            else:
                want = [0, 0, 1, 0, 0, 1] if two else [0, 0, 0, 0, 0, 1]
            assert sub.tolist() == want, (r, c)
    assert idx.mean() == pytest.approx(0.25)
    # one colour per cell: B where 1/4 > (k + 1/2) / 64, i.e. k < 16
    idx = quantize(patch((16, 0, 0), 4 * 8, 2 * 8), pal, cell=(2, 4), single=True)
    cells = idx.reshape(8, 4, 8, 2)
    assert (cells == cells[:, :1, :, :1]).all()
    assert (cells[:, 0, :, 0] == (P.BAYER < 16)).all()


def test_cell_ranks_are_a_permutation_per_cell_block():
    for across, down in P.WITHIN:
        ranks, scale = P.cell_ranks(across, down)
        assert scale == 64 * across * down
        assert sorted(ranks.ravel().tolist()) == list(range(scale))


def test_the_lit_teapot_in_16_colours_has_no_green_or_cyan():
    # the trial's find: about a hundred green cells on the orange teapot in 16 colours
    frame = termshade.render(termshade.make_scene("teapot"), 160, 96, pixel_aspect=1.0)
    idx = quantize(to_rgb8(frame.color), XTERM16, cell=(1, 2))
    covered = idx[frame.mask]
    assert not np.isin(covered, [2, 6, 10, 14]).any()  # green, cyan and their bright twins
    assert np.isin(covered, [1, 3, 9, 11]).sum() > covered.size / 4  # reds and yellows
