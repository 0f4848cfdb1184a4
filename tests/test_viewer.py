"""The viewer without a terminal: keys, state machine, status line, frames, pacing."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pyte
import pytest

import termshade
from termshade.errors import UsageError
from termshade.output.cells import Cells, cells_half
from termshade.output.color import TRUECOLOR
from termshade.output.glyphs import pixel_grid
from termshade.scene import Light
from termshade.viewer import (
    Display,
    FpsMeter,
    InputDecoder,
    Mouse,
    Screen,
    Viewer,
    ViewState,
    advance,
    compose,
    decode,
    glyph_choice,
    handle_key,
    initial_state,
    scene_for,
    settle,
    status_text,
    utf8_locale,
)
from termshade.viewer.frames import TOO_SMALL
from termshade.viewer.keys import ESC_TIMEOUT
from termshade.viewer.state import GLYPH_ORDER, ZOOM_RANGE, light_position


@pytest.fixture(scope="module")
def scene():
    return termshade.make_scene("sphere")


@pytest.fixture
def placed():
    """A scene with a camera of its own (not framed): it orbits about its target."""
    return termshade.make_scene("sphere", camera={"position": [0.0, 0.0, 3.5]})


@pytest.fixture
def state(scene):
    return initial_state(scene, "half", ("half", "ascii", "braille"))


# ------------------------------------------------------------------ keys


@pytest.mark.parametrize(
    "data, keys",
    [
        (b"wq", ["w", "q"]),
        (b"\x1b[A\x1b[B\x1b[C\x1b[D", ["UP", "DOWN", "RIGHT", "LEFT"]),
        (b"\x1bOA", ["UP"]),
        (b"\x03", ["CTRL_C"]),
        (b"\r", ["ENTER"]),
        (b"+- ?", ["+", "-", " ", "?"]),
        (b"\x1b[1;5Hx", ["x"]),  # unknown CSI sequences are dropped
        (
            b"\x1b[<0;10;5M\x1b[<32;12;6M\x1b[<0;12;6m",
            [Mouse("press", 0, 9, 4), Mouse("drag", 0, 11, 5), Mouse("release", 0, 11, 5)],
        ),
        (b"\x1bq", ["ESC", "q"]),
    ],
)
def test_decode(data, keys):
    assert decode(data) == (keys, b"")


def test_lone_escape_waits_for_the_rest_of_a_sequence():
    dec = InputDecoder()
    assert dec.feed(b"w\x1b") == ["w"]
    assert dec.pending == b"\x1b"
    assert dec.feed(b"[A") == ["UP"]  # it was the start of an arrow key
    assert dec.feed(b"\x1b[") == []
    assert dec.flush() == ["ESC", "["]  # nothing came: Esc, then the '['
    assert dec.feed(b"\x1b") == [] and dec.flush() == ["ESC"]
    assert dec.flush() == []


# ------------------------------------------------------------ state machine


@pytest.mark.parametrize(
    "key, field, value",
    [
        ("w", "mode", "wire"),
        ("c", "mode", "cull"),
        ("f", "mode", "fill"),
        ("1", "shading", "flat"),
        ("2", "shading", "gouraud"),
        ("l", "orbiting", False),
        (" ", "paused", True),
        ("h", "help", True),
        ("?", "help", True),
        ("q", "quit", True),
        ("ESC", "quit", True),
        ("CTRL_C", "quit", True),
        ("b", "specular_model", "blinn"),
    ],
)
def test_keys_set_state(state, key, field, value):
    assert getattr(handle_key(state, key), field) == value


def test_keys_toggle_back(state):
    for key, field in (("b", "specular_model"), ("l", "orbiting"), (" ", "paused"), ("h", "help")):
        assert getattr(handle_key(handle_key(state, key), key), field) == getattr(state, field)
    shaded = handle_key(handle_key(state, "w"), "s")
    assert shaded.mode == "shade"
    assert handle_key(handle_key(state, "1"), "3").shading == "phong"


def test_unknown_key_changes_nothing(state):
    assert handle_key(state, "x") == state
    assert handle_key(state, "ENTER") == state


def test_g_cycles_the_glyph_sets(state):
    seen = [state.glyphs]
    for _ in range(3):
        state = handle_key(state, "g")
        seen.append(state.glyphs)
    assert seen == ["half", "ascii", "braille", "half"]
    only = ViewState(glyphs="ascii", glyph_sets=("ascii",))
    assert handle_key(only, "g").glyphs == "ascii"


def test_arrows_orbit_the_camera(state, placed):
    left = handle_key(state, "LEFT")
    assert left.yaw == pytest.approx(5.0)
    assert handle_key(left, "RIGHT").yaw == pytest.approx(0.0)
    assert handle_key(state, "UP").pitch == pytest.approx(5.0)
    # the camera keeps its distance to the target and moves
    cam0 = np.array(scene_for(placed, state).camera.position)
    cam1 = np.array(scene_for(placed, left).camera.position)
    assert np.linalg.norm(cam1) == pytest.approx(np.linalg.norm(cam0))
    assert not np.allclose(cam0, cam1)


def test_yaw_of_90_degrees_puts_the_camera_on_the_side(state, placed):
    turned = replace(state, yaw=90.0)
    x, y, z = scene_for(placed, turned).camera.position
    dist = np.linalg.norm(placed.camera.position)
    assert (x, y, z) == pytest.approx((dist, 0.0, 0.0), abs=1e-9)


def test_pitch_stops_short_of_the_pole(state, placed):
    up = state
    for _ in range(100):
        up = handle_key(up, "UP")
    _, y, _ = scene_for(placed, up).camera.position
    dist = np.linalg.norm(placed.camera.position)
    assert y == pytest.approx(dist * math.sin(math.radians(89.0)))


def test_zoom_changes_the_distance_within_limits(state, placed):
    near = handle_key(state, "+")
    far = handle_key(state, "-")
    d = lambda s: np.linalg.norm(scene_for(placed, s).camera.position)  # noqa: E731
    assert d(near) < d(state) < d(far)
    for _ in range(100):
        near = handle_key(near, "+")
    assert near.zoom == pytest.approx(ZOOM_RANGE[0])


def test_mouse_drag_orbits(state):
    s = handle_key(state, Mouse("press", 0, 10, 10))
    assert s.drag == (10, 10)
    s = handle_key(s, Mouse("drag", 0, 13, 11))
    assert s.yaw == pytest.approx(-6.0 % 360) and s.pitch == pytest.approx(4.0)
    assert s.drag == (13, 11)
    s = handle_key(s, Mouse("release", 0, 13, 11))
    assert s.drag is None
    assert handle_key(state, Mouse("press", 64, 1, 1)).zoom < 1.0  # wheel up: closer


def test_j_and_k_move_the_light_by_hand(state, scene):
    p0 = light_position(scene, state)
    p1 = light_position(scene, handle_key(state, "k"))
    assert p0 != pytest.approx(p1)
    assert light_position(scene, handle_key(handle_key(state, "k"), "j")) == pytest.approx(p0)
    # the lights handed to the renderer are turned the same way
    lit = scene_for(scene, handle_key(state, "k")).lights[0]
    assert lit.position == pytest.approx(p1)


def test_reset_returns_to_the_start_but_keeps_the_glyphs(state):
    moved = state
    for key in ("w", "1", "b", "LEFT", "+", "l", "k", " ", "g"):
        moved = handle_key(moved, key)
    moved = advance(replace(moved, paused=False, orbiting=True), 2.0, termshade.make_scene("cube"))
    back = handle_key(moved, "r", start=state)
    assert back == replace(state, glyphs=moved.glyphs)


def test_light_time_advances_only_while_the_light_orbits(state, scene):
    assert advance(state, 0.5, scene).light_time == pytest.approx(0.5)
    assert advance(handle_key(state, "l"), 0.5, scene).light_time == 0.0
    assert advance(handle_key(state, " "), 0.5, scene).light_time == 0.0
    fixed = replace(scene, lights=(Light(orbit=False),))
    assert advance(state, 0.5, fixed).light_time == 0.0


def test_utf8_locale_and_glyph_choice(monkeypatch):
    for name in (
        "TMUX",
        "STY",
        "KITTY_WINDOW_ID",
        "VTE_VERSION",
        "WEZTERM_PANE",
        "TERM_PROGRAM",
        "GHOSTTY_RESOURCES_DIR",
        "TERMINAL_NAME",
        "TERMSHADE_GLYPHS",
    ):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("TERM", "xterm-256color")
    assert utf8_locale({"LANG": "en_US.UTF-8"})
    assert utf8_locale({"LC_ALL": "C.utf8", "LANG": "C"})
    assert not utf8_locale({"LANG": "C"})
    assert not utf8_locale({"LC_ALL": "C", "LANG": "en_US.UTF-8"})
    assert not utf8_locale({})
    assert not utf8_locale({"LANG": "C", "LC_CTYPE": "C.UTF-8"})  # Python's coercion
    assert utf8_locale({"LANG": "de_DE.UTF-8", "LC_CTYPE": "C.UTF-8"})
    assert not utf8_locale({"LANG": "en_US.UTF-8", "LC_CTYPE": "POSIX"})
    assert glyph_choice(None, TRUECOLOR, True) == (
        "half",
        ("half", "quadrant", "ascii", "braille", "ramp"),
    )
    assert glyph_choice("sextant", TRUECOLOR, True) == (
        "sextant",
        ("half", "quadrant", "sextant", "ascii", "braille", "ramp"),
    )
    monkeypatch.setenv("TERM", "foot")  # sextants, not known to draw wedges
    no_wedges = tuple(g for g in GLYPH_ORDER if g != "wedge")
    assert glyph_choice(None, TRUECOLOR, True) == ("sextant", no_wedges)
    monkeypatch.setenv("TERM", "xterm-kitty")  # wedges in the cycle, not the default
    assert glyph_choice(None, TRUECOLOR, True) == ("sextant", GLYPH_ORDER)
    monkeypatch.setenv("TERM", "foot")
    assert glyph_choice(None, 0, True)[0] == "ramp"
    assert glyph_choice(None, TRUECOLOR, False) == ("ascii", ("ascii", "ramp"))
    assert glyph_choice(None, 0, False) == ("ramp", ("ramp",))
    with pytest.raises(UsageError, match="UTF-8"):
        glyph_choice("half", TRUECOLOR, False)
    monkeypatch.setenv("TERMSHADE_GLYPHS", "wedge")
    with pytest.raises(UsageError, match="TERMSHADE_GLYPHS=wedge needs a UTF-8"):
        glyph_choice(None, TRUECOLOR, False)


# ------------------------------------------------------------- status line


def test_fps_is_measured_from_timestamps():
    meter = FpsMeter(window=1.0)
    assert meter.fps() is None
    meter.record(10.0)
    assert meter.fps() is None
    for i in range(1, 31):
        meter.record(10.0 + i / 30)
    assert meter.fps() == pytest.approx(30.0)
    # older frames leave the window: the rate follows the recent frames
    t = 11.0
    for _ in range(120):
        t += 1 / 60
        meter.record(t)
    assert meter.fps() == pytest.approx(60.0)


def test_status_line_names_everything(state, scene):
    meter = FpsMeter()
    for i in range(59):
        meter.record(i / 58.7)
    text = status_text(scene, state, meter.fps(), animated=True)
    tris = len(scene.mesh.faces)
    x, y, z = light_position(scene, state)
    for part in (
        "shade phong",
        "spec phong",
        f"light ({x:.1f}, {y:.1f}, {z:.1f})",
        f"{tris} tris",
        "58.7 fps",
        "half",
    ):
        assert part in text
    assert "paused" in status_text(scene, handle_key(state, " "), 60.0, animated=False)
    assert "still" in status_text(scene, handle_key(state, "l"), None, animated=False)
    assert "stopped" in status_text(scene, handle_key(state, "l"), None, animated=False)
    assert "-- fps" in status_text(scene, state, None, animated=True)
    assert "terms" not in status_text(scene, state, 60.0, animated=True)
    no_ambient = handle_key(state, "a")
    assert "| terms diffuse+specular |" in status_text(scene, no_ambient, 60.0, animated=True)
    dark = handle_key(handle_key(no_ambient, "d"), "e")
    assert "| terms none |" in status_text(scene, dark, 60.0, animated=True)
    assert "| show normals |" in status_text(scene, handle_key(state, "o"), 60.0, animated=True)


def test_status_line_keeps_mode_rate_and_help_when_narrow(state, scene):
    full = status_text(scene, state, 58.7, animated=True)
    assert len(full) > 60
    for width in (80, 60, 40):
        text = status_text(scene, state, 58.7, animated=True, width=width)
        assert text.startswith("shade phong | ") and "58.7 fps" in text
        assert text.endswith("| h: keys") and (len(text) <= width or width < 40)
    assert status_text(scene, state, 58.7, animated=True, width=len(full)) == full
    one_less = status_text(scene, state, 58.7, animated=True, width=len(full) - 1)
    assert "| glyphs half |" not in one_less and "tris" in one_less  # the glyph set goes first


# ----------------------------------------------------------------- frames


def test_compose_lays_out_picture_and_status_line(state, scene):
    display = Display(depth=TRUECOLOR)
    cells = compose(scene, state, 60, 20, display, fps=60.0)
    assert cells.shape == (20, 60)
    text = cells.text()
    assert text[-1].startswith("shade phong")
    assert not cells.has_fg[-1].any()  # status in default colours
    picture = cells.has_fg[:-1]
    assert picture.sum() > 100
    # the picture is the render of the view at (w, h, aspect) of pixel_grid
    w, h, aspect = pixel_grid("half", 60, 19)
    frame = termshade.render(scene_for(scene, state), w, h, time=0.0, pixel_aspect=aspect)
    expected = cells_half(frame.color, frame.mask)
    assert np.array_equal(cells.chars[:-1], expected.chars)
    assert np.array_equal(cells.fg[:-1], expected.fg)


def test_sphere_is_round_on_screen(state, scene):
    cells = compose(scene, state, 120, 40, Display(), fps=None)
    covered = cells.has_fg[:-1]
    rows = np.flatnonzero(covered.any(axis=1))
    cols = np.flatnonzero(covered.any(axis=0))
    height_px = 2 * (rows[-1] - rows[0] + 1)  # half blocks: 2 pixels per cell
    width_px = cols[-1] - cols[0] + 1  # a pixel is 1 x 1 on screen
    assert width_px / height_px == pytest.approx(1.0, abs=0.1)


@pytest.mark.parametrize("key", ["w", "c", "f", "1", "2", "b", "g", "LEFT", "+", "k"])
def test_keys_change_the_picture(state, scene, key):
    display = Display(depth=TRUECOLOR)
    before = compose(scene, state, 60, 20, display)
    after = compose(scene, handle_key(state, key), 60, 20, display)
    changed = ((before.chars != after.chars) | (before.fg != after.fg).any(axis=2))[:-1]
    assert changed.any()


def test_light_moves_the_shading(state, scene):
    display = Display(depth=TRUECOLOR)
    a = compose(scene, state, 60, 20, display)
    b = compose(scene, advance(state, 2.0, scene), 60, 20, display)
    assert np.array_equal(a.chars[:-1], b.chars[:-1])  # same silhouette
    assert (a.fg[:-1] != b.fg[:-1]).any()  # other colours


def test_help_overlay(state, scene):
    cells = compose(scene, handle_key(state, "h"), 80, 24, Display())
    assert any("q Esc quit" in row for row in cells.text())


@pytest.mark.parametrize("cols, rows", [(10, 20), (80, 3), (1, 1), (0, 0)])
def test_too_small_terminal_gets_a_message(state, scene, cols, rows):
    cells = compose(scene, state, cols, rows, Display())
    assert cells.shape == (rows, cols)
    if rows and cols:
        assert cells.text()[0] == TOO_SMALL[:cols].ljust(cols)


# ------------------------------------------------- screen, diff, tolerance

NAMES = ["black", "red", "green", "brown", "blue", "magenta", "cyan", "white"]


def replay(chunks: list[bytes], rows: int, cols: int) -> pyte.Screen:
    screen = pyte.Screen(cols, rows)
    stream = pyte.ByteStream(screen)
    for chunk in chunks:
        stream.feed(chunk)
    return screen


def screen_rgb(screen: pyte.Screen, rows: int, cols: int):
    """(chars, fg, bg, has_fg, has_bg) as pyte shows them (truecolor)."""
    chars = np.zeros((rows, cols), np.uint32)
    fg = np.zeros((rows, cols, 3), np.int32)
    bg = np.zeros((rows, cols, 3), np.int32)
    has_fg = np.zeros((rows, cols), bool)
    has_bg = np.zeros((rows, cols), bool)
    for r in range(rows):
        for c in range(cols):
            ch = screen.buffer[r][c]
            chars[r, c] = ord(ch.data)
            for arr, has, value in ((fg, has_fg, ch.fg), (bg, has_bg, ch.bg)):
                if value != "default":
                    has[r, c] = True
                    arr[r, c] = [int(value[i : i + 2], 16) for i in (0, 2, 4)]
    return chars, fg, bg, has_fg, has_bg


def light_sequence(scene, state, n: int, cols=40, rows=12, dt=1 / 60):
    out = []
    for _ in range(n):
        out.append(
            compose(scene, state, cols, rows, Display(depth=TRUECOLOR), fps=None, animated=False)
        )
        state = advance(state, dt, scene)
    return out


def check_screen(screen, cells: Cells, tolerance: int) -> None:
    rows, cols = cells.shape
    chars, fg, bg, has_fg, has_bg = screen_rgb(screen, rows, cols)
    assert np.array_equal(chars, cells.chars)
    assert np.array_equal(has_fg, cells.has_fg) and np.array_equal(has_bg, cells.has_bg)
    dfg = np.abs(fg - cells.fg)[cells.has_fg]
    dbg = np.abs(bg - cells.bg)[cells.has_bg]
    assert dfg.max(initial=0) <= tolerance and dbg.max(initial=0) <= tolerance


@pytest.mark.parametrize("tolerance", [0, 1, 2])
def test_screen_diffs_replay_to_the_frames(state, scene, tolerance):
    frames = light_sequence(scene, state, 8, dt=0.05)
    screen = Screen(TRUECOLOR, tolerance)
    chunks = []
    for cells in frames:
        chunks.append(screen.frame(cells))
        check_screen(replay(chunks, *cells.shape), cells, tolerance)
    assert all(c.startswith(b"\x1b[?2026h") and c.endswith(b"\x1b[?2026l") for c in chunks)


def test_tolerance_saves_bytes_and_zero_is_exact(state, scene):
    frames = light_sequence(scene, state, 6, cols=80, rows=24)
    sizes = {}
    for tol in (0, 1):
        screen = Screen(TRUECOLOR, tol)
        sizes[tol] = [len(screen.frame(c)) for c in frames][1:]
    assert sum(sizes[1]) < 0.9 * sum(sizes[0])
    assert settle(frames[0], frames[1], 0) is frames[1]


def test_tolerance_error_never_accumulates():
    # a colour creeping up by one level per frame: the screen never lags by more than 1
    rows, cols = 1, 4
    screen = Screen(TRUECOLOR, 1)
    chunks = []
    for level in range(100, 130):
        color = np.full((2, cols, 3), level / 255, np.float32)
        cells = cells_half(color, np.ones((2, cols), bool))
        chunks.append(screen.frame(cells))
        check_screen(replay(chunks, rows, cols), cells, 1)
    assert sum(1 for c in chunks if c) < 20  # not every frame was re-sent


def test_unchanged_frame_sends_nothing(state, scene):
    cells = compose(scene, state, 40, 12, Display())
    screen = Screen(TRUECOLOR, 1)
    assert screen.frame(cells)
    assert screen.frame(cells) == b""
    screen.invalidate()
    assert screen.frame(cells).count(b"H") >= 12  # every row positioned again


# ----------------------------------------------------------- pacing


def make_viewer(scene, state, fps=60.0):
    return Viewer(scene, state, Display(depth=TRUECOLOR), fps=fps)


def test_frames_are_paced_and_the_light_follows_the_clock(state, scene):
    v = make_viewer(scene, state)
    size = (40, 12)
    t, drawn = 0.0, []
    while t < 1.0:
        if v.needs_frame(size) and t >= v.next_due:
            v.frame(size, t)
            drawn.append(t)
        t += max(v.timeout(size, t), 1e-6)
    assert len(drawn) == pytest.approx(60, abs=1)
    assert np.diff(drawn) == pytest.approx(1 / 60, abs=1e-6)
    assert v.state.light_time == pytest.approx(drawn[-1])


def test_nothing_moves_no_frames(state, scene):
    v = make_viewer(scene, handle_key(state, " "))
    size = (40, 12)
    assert v.needs_frame(size)
    v.frame(size, 0.0)
    assert not v.needs_frame(size)
    assert v.timeout(size, 0.1) >= 0.25  # sleeps, no busy loop
    assert v.needs_frame((41, 12))  # a resize redraws
    v.keys(["w"])
    assert v.needs_frame(size)


def test_esc_is_taken_after_a_quiet_time(state, scene):
    v = make_viewer(scene, state)
    v.feed(b"\x1b", 1.0)
    assert not v.state.quit
    assert v.timeout((40, 12), 1.0) <= ESC_TIMEOUT
    v.feed(b"", 1.0 + ESC_TIMEOUT / 2)
    assert not v.state.quit
    v.feed(b"", 1.0 + ESC_TIMEOUT)
    assert v.state.quit


def test_a_late_frame_does_not_cause_a_burst(state, scene):
    v = make_viewer(scene, state)
    size = (40, 12)
    v.frame(size, 0.0)
    v.frame(size, 0.030)  # due at 1/60, drawn 13 ms late
    assert v.next_due == pytest.approx(0.030 + 1 / 60)


def test_stall_does_not_make_the_light_jump(state, scene):
    v = make_viewer(scene, state)
    v.frame((40, 12), 0.0)
    v.frame((40, 12), 10.0)
    assert v.state.light_time <= 0.25


def test_explain_panel_wraps_and_keeps_the_result_at_the_end():
    from termshade.viewer.frames import panel_lines

    text = "\n".join([f"line {i} " + "x" * 50 for i in range(30)] + ["", "result = (1, 2, 3)"])
    lines = panel_lines(text, 40, 20)
    assert len(lines) <= 20 and all(len(x) <= 40 for x in lines)
    assert lines[0].startswith("line 0 ") and lines[1].startswith("  ")  # continuation
    assert lines[-1] == "result = (1, 2, 3)"
    gap = [x for x in lines if x.startswith("... (")]
    assert len(gap) == 1 and gap[0].endswith(" lines left out)")
    # whole lines only: nothing after the gap starts as a continuation
    after = lines[lines.index(gap[0]) + 1]
    assert after.startswith(("line ", "result"))
    assert panel_lines("a\n\nb", 40, 20) == ["a", "b"]
    assert panel_lines("abc " * 40, -1, 5)  # a silly width still ends


@pytest.mark.parametrize("show", ["", "normal-colors"])
def test_explain_panel_explains_the_frame_on_screen(state, scene, raster_calls, show):
    """p: the panel's numbers are those of the picture's own frame, rendered once; with
    an overlay on (o), of the frame as shaded, before the overlay."""
    from termshade.explain import explain_frame_pixel
    from termshade.viewer.frames import panel_lines, picture_frame

    st = replace(state, explain=True, show=show)
    cells = compose(scene, st, 120, 40, Display())
    assert raster_calls == ["rasterize"]  # was three: picture, panel x 2
    pic_cols = 120 - 60
    _, _, frame = picture_frame(scene, st, pic_cols, 39, Display())
    plain = termshade.render(
        scene_for(scene, st),
        frame.width,
        frame.height,
        time=st.light_time,
        pixel_aspect=frame.pixel_aspect,
    )
    assert np.array_equal(frame.color, plain.color)
    text, _, _ = explain_frame_pixel(frame, frame.width // 2, frame.height // 2)
    lines = text.splitlines()
    # half blocks: a cell shows 1x2 of the frame's pixels; the text says which one
    x, y = frame.width // 2, frame.height // 2
    where = f"in cell ({x}, {y // 2}) of 1x2 pixels, the pixel (0, {y % 2}) of it"
    assert frame.width == pic_cols and frame.height == 2 * 39
    panel = ["".join(chr(c) for c in cells.chars[r, pic_cols + 2 :]).rstrip() for r in range(39)]
    want = panel_lines("\n".join([*lines[:2], where, *lines[2:]]), 60 - 2, 39)
    assert panel[: len(want)] == [w.rstrip() for w in want]
    mark = [(r, c) for r in range(39) for c in range(pic_cols) if cells.chars[r, c] == ord("+")]
    assert mark == [(y // 2, x)]


def test_explain_panel_says_which_pixel_of_a_sextant_cell():
    from termshade.viewer.frames import explain_text

    frame = termshade.render(termshade.make_scene("teapot"), 2 * 30, 3 * 10, pixel_aspect=2 / 3)
    text, cell = explain_text(frame, 30, 10)
    # the centre pixel (30, 15) is in cell (15, 5) (column 30 // 2, row 15 // 3), its
    # pixel (0, 0): column 30 - 2 * 15, row 15 - 3 * 5
    assert cell == (5, 15)
    assert text.splitlines()[1].startswith("pixel (30, 15) of a 60x30 image")
    assert text.splitlines()[2] == "in cell (15, 5) of 2x3 pixels, the pixel (0, 0) of it"
    one, _ = explain_text(frame, 60, 30)  # a pixel per cell: nothing to say
    assert "in cell" not in one


def test_v_cycles_the_comparisons_and_the_status_line_says_which():
    from termshade.viewer.state import ViewState, handle_key

    s = ViewState()
    seen = []
    for _ in range(4):
        s = handle_key(s, "v")
        seen.append(s.compare)
    assert seen == ["shading", "specular", "terms", ""]
    scene = termshade.make_scene("cube")
    line = status_text(scene, ViewState(compare="terms"), 30.0, True)
    assert line.startswith("compare terms | spec phong |")
    # the specular panels show each specular model: no one model named (a trial)
    line = status_text(scene, ViewState(compare="specular"), 30.0, True)
    assert line.startswith("compare specular | light") and "spec " not in line
    line = status_text(scene, ViewState(compare="shading", specular_model="blinn"), 30.0, True)
    assert line.startswith("compare shading | spec blinn |")


def test_compare_mode_shows_the_labelled_panels():
    scene = termshade.make_scene("cube")
    state = initial_state(scene, "ascii", ("ascii",), compare="specular")
    cells = compose(scene, state, 100, 20, Display(depth=0))
    top = cells.text()[0]
    assert "Phong r.v" in top and "Blinn n.h" in top


def test_status_line_shows_only_what_applies_and_the_zoom(state, scene):
    for key, mode in (("w", "wire"), ("c", "cull"), ("f", "fill")):
        text = status_text(scene, handle_key(state, key), 60.0, animated=True)
        assert text.startswith(f"{mode} | light") and "spec" not in text and "phong" not in text
    assert "zoom" not in status_text(scene, state, 60.0, animated=True)
    zoomed = handle_key(state, "+")
    assert f"| zoom {1 / zoomed.zoom:.2g}x |" in status_text(scene, zoomed, 60.0, animated=True)
    assert 1 / zoomed.zoom > 1  # + magnifies
    assert "| glyphs half |" in status_text(scene, state, 60.0, animated=True)
