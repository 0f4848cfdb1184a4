"""Colour reduction (256 / 16) and the colour decision."""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis.extra import numpy as hnp

try:
    import termshade  # noqa: F401
except ImportError:  # not installed: use the checkout
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from termshade.output.color import (
    TRUECOLOR,
    ColorChoice,
    decide_color,
    detect_depth,
    normalize_depth,
    rgb_to_16,
    rgb_to_256,
)


def palette_256() -> np.ndarray:
    """RGB of xterm colours 16..255, built from the xterm definition, shape (240, 3)."""
    levels = [0, 95, 135, 175, 215, 255]
    cube = [(levels[i // 36], levels[(i // 6) % 6], levels[i % 6]) for i in range(216)]
    greys = [(8 + 10 * k,) * 3 for k in range(24)]
    return np.array(cube + greys, np.int64)


XTERM16 = np.array(
    [
        (0, 0, 0),
        (205, 0, 0),
        (0, 205, 0),
        (205, 205, 0),
        (0, 0, 238),
        (205, 0, 205),
        (0, 205, 205),
        (229, 229, 229),
        (127, 127, 127),
        (255, 0, 0),
        (0, 255, 0),
        (255, 255, 0),
        (92, 92, 255),
        (255, 0, 255),
        (0, 255, 255),
        (255, 255, 255),
    ],
    np.int64,
)


# ------------------------------------------------------------------ 256 colours


@pytest.mark.parametrize(
    "rgb, index",
    [
        ((255, 0, 0), 196),
        ((0, 255, 0), 46),
        ((0, 0, 255), 21),
        ((255, 255, 255), 231),
        ((0, 0, 0), 16),
        ((128, 128, 128), 244),
        ((8, 8, 8), 232),
        ((238, 238, 238), 255),
        ((95, 95, 95), 59),
        ((140, 140, 140), 245),
        ((255, 135, 0), 208),
        ((3, 3, 3), 16),
        ((250, 250, 250), 231),
    ],
)
def test_rgb_to_256_known(rgb, index):
    assert int(rgb_to_256(np.array(rgb))) == index


@given(hnp.arrays(np.uint8, (64, 3)))
def test_rgb_to_256_is_nearest(rgb):
    pal = palette_256()
    got = rgb_to_256(rgb).astype(np.int64)
    assert ((16 <= got) & (got <= 255)).all()
    d = ((rgb[:, None, :].astype(np.int64) - pal[None]) ** 2).sum(-1)
    assert np.array_equal(d[np.arange(len(rgb)), got - 16], d.min(axis=1))


def test_rgb_to_256_all_greys_exhaustive():
    v = np.arange(256)
    rgb = np.stack([v, v, v], axis=-1)
    pal = palette_256()
    d = ((rgb[:, None, :] - pal[None]) ** 2).sum(-1)
    got = rgb_to_256(rgb).astype(np.int64)
    assert np.array_equal(d[v, got - 16], d.min(axis=1))


def test_rgb_to_256_shape_and_dtype():
    out = rgb_to_256(np.zeros((2, 3, 3), np.uint8))
    assert out.shape == (2, 3) and out.dtype == np.uint8


# ------------------------------------------------------------------- 16 colours


@pytest.mark.parametrize(
    "rgb, index",
    [
        ((255, 0, 0), 9),
        ((205, 0, 0), 1),
        ((255, 255, 255), 15),
        ((0, 0, 0), 0),
        ((128, 128, 128), 8),
        ((230, 230, 230), 7),
        ((0, 0, 255), 4),
        ((90, 90, 250), 12),
        ((60, 0, 0), 0),
    ],
)
def test_rgb_to_16_known(rgb, index):
    assert int(rgb_to_16(np.array(rgb))) == index


@given(hnp.arrays(np.uint8, (64, 3)))
def test_rgb_to_16_is_nearest_first(rgb):
    d = ((rgb[:, None, :].astype(np.int64) - XTERM16[None]) ** 2).sum(-1)
    assert np.array_equal(rgb_to_16(rgb), np.argmin(d, axis=1))


# ------------------------------------------------------------------- depth


@pytest.mark.parametrize(
    "arg, depth",
    [
        (16, 16),
        (256, 256),
        ("truecolor", TRUECOLOR),
        ("24bit", TRUECOLOR),
        (0, 0),
        (TRUECOLOR, TRUECOLOR),
        ("256", 256),
    ],
)
def test_normalize_depth(arg, depth):
    assert normalize_depth(arg) == depth


@pytest.mark.parametrize("arg", [8, "rgb", 24, None, 1.5])
def test_normalize_depth_bad(arg):
    with pytest.raises(ValueError):
        normalize_depth(arg)


@pytest.mark.parametrize(
    "env, depth",
    [
        ({}, 16),
        ({"TERM": "xterm"}, 16),
        ({"TERM": "xterm-256color"}, 256),
        ({"TERM": "screen.xterm-256color"}, 256),
        ({"COLORTERM": "truecolor"}, TRUECOLOR),
        ({"COLORTERM": "24bit", "TERM": "xterm"}, TRUECOLOR),
        ({"COLORTERM": "TrueColor", "TERM": "xterm-256color"}, TRUECOLOR),
        ({"COLORTERM": "yes", "TERM": "xterm-256color"}, 256),
    ],
)
def test_detect_depth(env, depth):
    assert detect_depth(env) == depth


# --------------------------------------------------------------- the decision

# Hand-written cases: (mode, depth, env, isatty) -> (escapes, depth)
CASES = [
    ("auto", None, {"TERM": "xterm-256color"}, True, (True, 256)),
    ("auto", None, {"TERM": "xterm-256color"}, False, (False, 0)),
    ("auto", None, {"TERM": "xterm", "COLORTERM": "truecolor"}, True, (True, TRUECOLOR)),
    ("auto", None, {"TERM": "xterm"}, True, (True, 16)),
    ("auto", None, {"TERM": "dumb"}, True, (False, 0)),
    ("auto", None, {"TERM": "dumb", "FORCE_COLOR": "1"}, True, (False, 0)),
    ("auto", None, {"TERM": "xterm", "NO_COLOR": "1"}, True, (True, 0)),
    ("auto", None, {"TERM": "xterm", "NO_COLOR": "1"}, False, (False, 0)),
    ("auto", None, {"TERM": "xterm", "NO_COLOR": ""}, True, (True, 16)),
    ("auto", None, {"TERM": "xterm", "NO_COLOR": "1", "FORCE_COLOR": "1"}, True, (True, 0)),
    ("auto", None, {"TERM": "xterm", "NO_COLOR": "1", "FORCE_COLOR": "1"}, False, (False, 0)),
    ("auto", None, {"TERM": "xterm-256color", "FORCE_COLOR": "1"}, False, (True, 256)),
    ("auto", None, {"TERM": "xterm", "FORCE_COLOR": "0"}, False, (False, 0)),
    ("auto", None, {"TERM": "xterm", "FORCE_COLOR": ""}, False, (False, 0)),
    ("auto", None, {"FORCE_COLOR": "3"}, False, (True, 16)),
    ("auto", 256, {"TERM": "xterm", "COLORTERM": "truecolor"}, True, (True, 256)),
    ("auto", "truecolor", {"TERM": "xterm"}, True, (True, TRUECOLOR)),
    ("auto", 16, {"TERM": "xterm"}, False, (False, 0)),
    ("always", None, {"TERM": "xterm"}, False, (True, 16)),
    ("always", None, {"TERM": "dumb"}, False, (True, 16)),
    ("always", None, {"TERM": "xterm", "NO_COLOR": "1"}, True, (True, 16)),
    ("always", None, {"COLORTERM": "24bit"}, False, (True, TRUECOLOR)),
    ("always", 256, {"TERM": "xterm"}, False, (True, 256)),
    ("never", None, {"TERM": "xterm-256color", "FORCE_COLOR": "1"}, True, (True, 0)),
    ("never", None, {"TERM": "xterm-256color"}, False, (False, 0)),
    ("never", "truecolor", {"TERM": "dumb"}, True, (False, 0)),
]


@pytest.mark.parametrize("mode, depth, env, isatty, expected", CASES)
def test_decide_color_cases(mode, depth, env, isatty, expected):
    assert decide_color(mode, depth, env, isatty) == ColorChoice(*expected)


def oracle(mode: str, env: dict[str, str], isatty: bool) -> tuple[bool, int]:
    """The documented precedence, restated as a table of rules (first match wins)."""
    term = env.get("TERM", "")
    colorterm = env.get("COLORTERM", "")
    dumb = term == "dumb"
    no_color = bool(env.get("NO_COLOR"))
    forced = env.get("FORCE_COLOR", "") not in ("", "0")
    depth = (
        TRUECOLOR if colorterm in ("truecolor", "24bit") else (256 if "256color" in term else 16)
    )
    rules = [
        (mode == "never", (isatty and not dumb, 0)),
        (mode == "always", (True, depth)),
        (dumb, (False, 0)),
        (no_color, (isatty, 0)),
        (forced, (True, depth)),
        (not isatty, (False, 0)),
        (True, (True, depth)),
    ]
    return next(result for cond, result in rules if cond)


def all_envs():
    options = {
        "NO_COLOR": [None, "", "1"],
        "FORCE_COLOR": [None, "", "0", "1"],
        "TERM": [None, "dumb", "xterm", "xterm-256color"],
        "COLORTERM": [None, "truecolor", "24bit"],
    }
    for values in itertools.product(*options.values()):
        yield {k: v for k, v in zip(options, values, strict=True) if v is not None}


ALL = [
    (mode, env, isatty)
    for mode in ("auto", "always", "never")
    for env in all_envs()
    for isatty in (False, True)
]


@pytest.mark.parametrize(
    "mode, env, isatty", ALL, ids=[f"{m}-{sorted(e.items())}-{t}" for m, e, t in ALL]
)
def test_decide_color_every_combination(mode, env, isatty):
    choice = decide_color(mode, None, env, isatty)
    assert (choice.escapes, choice.depth) == oracle(mode, env, isatty)
    assert choice.depth == 0 or choice.escapes  # colour implies escapes


def test_decide_color_does_not_read_os_environ(monkeypatch):
    monkeypatch.setenv("NO_COLOR", "1")
    monkeypatch.setenv("TERM", "dumb")
    monkeypatch.setenv("COLORTERM", "truecolor")
    assert decide_color("auto", None, {"TERM": "xterm-256color"}, True) == ColorChoice(True, 256)


def test_decide_color_bad_mode():
    with pytest.raises(ValueError):
        decide_color("sometimes", None, {}, True)


def test_color_choice_frozen():
    choice = ColorChoice(True, 256)
    with pytest.raises(AttributeError):
        choice.depth = 16
