"""Arrays kept between runs (termshade.io.tables), and a palette's colour pairs kept
through them (Palette.pairs / add_pairs / kept_pairs)."""

from __future__ import annotations

import numpy as np
import pytest

from termshade.io import tables
from termshade.output.palette import XTERM256, Palette, quantize


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setenv("TERMSHADE_TABLE_CACHE", "1")
    return tmp_path


def fresh() -> Palette:
    return Palette.from_rgb(
        XTERM256.rgb,
        XTERM256.name,
        XTERM256.weight,
        XTERM256.light_weight,
        XTERM256.floor,
        XTERM256.lift,
        XTERM256.hue_turn,
    )


def copper() -> np.ndarray:
    y, x = np.mgrid[0:24, 0:32]
    return np.stack([115 + x, 72 + y, 29 + (x + y) // 2], axis=-1).astype(np.uint8)


def test_a_table_round_trips(cache):
    table = np.arange(12, dtype=np.int32).reshape(3, 4)
    assert tables.save("some-table", table)
    assert np.array_equal(tables.load("some-table"), table)
    assert tables.load("another") is None
    (path,) = cache.glob("termshade/tables/*/some-table.npy")
    path.write_bytes(b"\x93NUMPY broken")
    assert tables.load("some-table") is None


def test_names_sizes_and_unwritable_folders(cache, monkeypatch):
    with pytest.raises(ValueError):
        tables.save("../outside", np.zeros(1))
    assert not tables.save("big", np.zeros(tables.TABLE_MAX // 8 + 1))
    (cache / "file").write_text("not a folder")
    monkeypatch.setenv("XDG_CACHE_HOME", str(cache / "file"))
    assert not tables.save("t", np.zeros(1)) and tables.load("t") is None


def test_pairs_kept_by_one_run_start_the_next(cache):
    image = copper()
    first = fresh()
    with tables.kept_pairs(first):
        want = quantize(image, first)
    computed = int(np.count_nonzero(first.pairs()))
    assert computed > 0
    second = fresh()
    with tables.kept_pairs(second):
        assert np.count_nonzero(second.pairs()) == computed  # loaded, none computed
        got = quantize(image, second)
    assert np.array_equal(got, want)


def test_pairs_of_another_palette_or_damaged_are_refused(cache):
    palette = fresh()
    with pytest.raises(ValueError):
        palette.add_pairs(np.zeros(10, np.int32))
    bad = np.zeros_like(palette.pairs())
    bad[5] = 1 + (250 << 16 | 1 << 8 | 2)  # colour 250 of a 240-colour palette
    with pytest.raises(ValueError):
        palette.add_pairs(bad)
    tables.save(palette.pairs_key, bad)
    with tables.kept_pairs(palette):  # ignored, not an error
        assert np.count_nonzero(palette.pairs()) == 0
    good = np.zeros_like(bad)
    good[5] = 1 + (3 << 16 | 1 << 8 | 2)
    assert palette.add_pairs(good) == 1 and palette.add_pairs(good) == 0


def test_the_key_names_the_colours_and_the_weights():
    a, b = fresh(), Palette.from_rgb(XTERM256.rgb, XTERM256.name, 0.5)
    c = Palette.from_rgb(XTERM256.rgb[::-1].copy(), XTERM256.name, XTERM256.weight)
    d = Palette.from_rgb(XTERM256.rgb, XTERM256.name, XTERM256.weight)  # one weight, 0.1
    w = XTERM256.weight, XTERM256.light_weight
    e = Palette.from_rgb(XTERM256.rgb, XTERM256.name, *w, floor=0.2)  # another floor
    f = Palette.from_rgb(XTERM256.rgb, XTERM256.name, *w, floor=XTERM256.floor, lift=0.1)
    g = Palette.from_rgb(
        XTERM256.rgb, XTERM256.name, *w, floor=XTERM256.floor, lift=XTERM256.lift, hue_turn=0.5
    )  # only the hue rule differs from a
    keys = {a.pairs_key, b.pairs_key, c.pairs_key, d.pairs_key, e.pairs_key, f.pairs_key}
    assert len(keys | {g.pairs_key}) == 7
    assert a.pairs_key == fresh().pairs_key == XTERM256.pairs_key


def test_switched_off_nothing_is_kept(cache, monkeypatch):
    monkeypatch.setenv("TERMSHADE_TABLE_CACHE", "0")
    palette = fresh()
    with tables.kept_pairs(palette):
        quantize(copper(), palette)
    assert not list(cache.glob("termshade/tables/*/*.npy"))


def test_the_command_keeps_the_pairs_and_draws_the_same(cache):
    import os
    import subprocess
    import sys

    env = {**os.environ, "TERMSHADE_TABLE_CACHE": "1", "TERMSHADE_KERNELS": "plain"}
    run = [sys.executable, "-m", "termshade", "render", "teapot", "--cols", "60", "--rows", "20"]
    run += ["--color-depth", "256", "-o", "-", "--format", "ans"]
    first = subprocess.run(run, env=env, capture_output=True, check=True).stdout
    (kept,) = cache.glob("termshade/tables/*/pairs-xterm256-*.npy")
    second = subprocess.run(run, env=env, capture_output=True, check=True).stdout
    env["TERMSHADE_TABLE_CACHE"] = "0"
    computed = subprocess.run(run, env=env, capture_output=True, check=True).stdout
    assert first == second == computed and b"38;5;" in first
    assert np.count_nonzero(np.load(kept)) > 0
