"""render's pixel outputs, decoded and compared with its PNG of the same scene."""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
import zlib

import numpy as np
import pytest
from PIL import Image

from sixel_decode import decode as decode_sixel
from termshade import cli
from termshade.output import iterm, kitty

ARGS = ("render", "teapot", "--size", "96x64", "--time", "2")


def png(tmp_path) -> np.ndarray:
    assert cli.main([*ARGS, "-o", str(tmp_path / "x.png")]) == 0
    return np.asarray(Image.open(tmp_path / "x.png"))


def test_kitty_file_is_the_png_pixel_for_pixel(tmp_path):
    assert cli.main([*ARGS, "-o", str(tmp_path / "x.kitty")]) == 0
    ((keys, raw),) = kitty.decode((tmp_path / "x.kitty").read_bytes())
    assert (keys["a"], keys["s"], keys["v"], keys["f"], keys["o"]) == ("T", "96", "64", "32", "z")
    assert "c" not in keys  # a file: at its own size
    got = np.frombuffer(zlib.decompress(raw), np.uint8).reshape(64, 96, 4)
    assert np.array_equal(got, png(tmp_path))


def test_iterm_file_holds_the_png(tmp_path):
    assert cli.main([*ARGS, "-o", str(tmp_path / "x.iterm")]) == 0
    ((args, data),) = iterm.decode((tmp_path / "x.iterm").read_bytes())
    assert (args["width"], args["height"]) == ("96px", "64px")
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(data))), png(tmp_path))


def test_sixel_file_within_the_palettes_quantisation(tmp_path):
    assert cli.main([*ARGS, "-o", str(tmp_path / "x.six")]) == 0
    got, registers = decode_sixel((tmp_path / "x.six").read_bytes())
    want = png(tmp_path)
    covered = want[..., 3] > 0
    assert np.array_equal(got[..., 3] > 0, covered)
    rmse = np.sqrt(((got[..., :3].astype(float) - want[..., :3]) ** 2)[covered].mean())
    assert rmse < 4.0, rmse  # 256 registers cut from the frame: about 1-2 levels
    assert len(registers) <= 256


@pytest.mark.skipif(shutil.which("sixel2png") is None, reason="libsixel-bin is not installed")
def test_libsixel_reads_the_sixel_file_as_the_test_decoder_does(tmp_path):
    assert cli.main([*ARGS, "-o", str(tmp_path / "x.six")]) == 0
    subprocess.run(
        ["sixel2png", "-i", str(tmp_path / "x.six"), "-o", str(tmp_path / "l.png")], check=True
    )
    ours, _ = decode_sixel((tmp_path / "x.six").read_bytes())
    theirs = np.asarray(Image.open(tmp_path / "l.png").convert("RGB")).astype(int)
    drawn = ours[..., 3] > 0
    assert theirs.shape[:2] == ours.shape[:2]
    assert np.abs(theirs[drawn] - ours[drawn][:, :3]).max() <= 2  # percent rounding


def test_format_names_a_protocol_for_standard_output(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "termshade", *ARGS, "--format", "kitty", "-o", "-"],
        capture_output=True,
        check=True,
        env={**os.environ, "TERMSHADE_KERNELS": "plain"},
    ).stdout
    ((keys, _),) = kitty.decode(out)
    assert keys["s"] == "96"


def test_a_bad_termshade_pixels_is_one_line(tmp_path):
    r = subprocess.run(
        [sys.executable, "-m", "termshade", "render", "cube", "--cols", "20"],
        capture_output=True,
        text=True,
        env={**os.environ, "TERMSHADE_PIXELS": "gif", "TERMSHADE_KERNELS": "plain"},
        stdin=subprocess.DEVNULL,
    )
    # not a terminal: nothing is asked and the variable is still checked
    assert r.returncode == 2
    assert r.stderr == (
        "termshade: error: TERMSHADE_PIXELS=gif: expected one of auto, kitty, sixel, iterm, off\n"
    )
