"""The default camera frames the model (termshade.framing): fill, centring, fixed cameras,
the viewer's orbit, zoom, reset and resize, and the rows ``termshade render`` prints."""

from __future__ import annotations

import fcntl
import os
import struct
import subprocess
import sys
import termios
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import termshade
from termshade import camera as cam
from termshade import framing
from termshade.errors import SceneError
from termshade.io import builtin_mesh
from termshade.pipeline import cached_render_mesh
from termshade.scene import Camera, ModelSpec, Scene
from termshade.transform import model_matrix

BUILTINS = ["cube", "prism", "sphere", "torus", "teapot", "triangle"]
SHARED = Path(__file__).resolve().parents[2] / "shared" / "models"
SHARED = SHARED if SHARED.is_dir() else Path("/work/shared/models")
SHARED_MODELS = ["stanford-bunny.obj", "suzanne.obj", "teapot.obj", "linux-mascot-tux.obj"]
SIZES = [(640, 480, 1.0), (480, 640, 1.0), (160, 96, 2.0), (80, 48, 2.0), (1000, 200, 1.0)]


def bounds(mask: np.ndarray) -> tuple[float, float, float, float]:
    """(width fill, height fill, x offset, y offset) of the mask's bounding box:
    its size over the image's and its centre's distance from the image centre, in pixels."""
    ys, xs = np.nonzero(mask)
    assert len(xs), "nothing drawn"
    h, w = mask.shape
    return (
        (xs.max() - xs.min() + 1) / w,
        (ys.max() - ys.min() + 1) / h,
        (xs.min() + xs.max() + 1) / 2 - w / 2,
        (ys.min() + ys.max() + 1) / 2 - h / 2,
    )


def assert_framed(mask: np.ndarray, what: str, slack: int = 0) -> None:
    """The bounding box fills 85-90 % on the binding side (less ``slack`` pixels: a
    sliver thinner than a pixel, such as the spout's tip, may fall between pixel
    centres), at most 90 % on the other, centred to 1.5 pixels."""
    fx, fy, ox, oy = bounds(mask)
    h, w = mask.shape
    lo = 0.85 - slack / (w if fx >= fy else h)
    assert lo <= max(fx, fy) <= 0.90, f"{what}: fills {fx:.3f} x {fy:.3f}"
    assert min(fx, fy) <= 0.90, f"{what}: fills {fx:.3f} x {fy:.3f}"
    assert abs(ox) <= 1.5 and abs(oy) <= 1.5, f"{what}: centre off by ({ox}, {oy}) px"


def shared_scene(name: str):
    path = SHARED / name
    if not path.is_file():
        pytest.skip(f"{path} not there")
    return termshade.make_scene(str(path))


@pytest.mark.parametrize("width, height, aspect", SIZES)
@pytest.mark.parametrize("name", BUILTINS)
def test_builtin_models_fill_the_frame(name, width, height, aspect):
    frame = termshade.render(termshade.make_scene(name), width, height, pixel_aspect=aspect)
    assert_framed(frame.mask, f"{name} {width}x{height} pixel aspect {aspect}")


@pytest.mark.parametrize("width, height, aspect", SIZES)
@pytest.mark.parametrize("name", SHARED_MODELS)
def test_shared_models_fill_the_frame(name, width, height, aspect):
    frame = termshade.render(shared_scene(name), width, height, pixel_aspect=aspect)
    assert_framed(frame.mask, f"{name} {width}x{height} pixel aspect {aspect}")


def ndc(scene: Scene, width: int, height: int, aspect: float) -> np.ndarray:
    """Every vertex of the model projected by the camera ``render`` uses, (N, 2)."""
    placed = framing.framed(scene, width, height, aspect)
    c = placed.camera
    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    mv = cam.look_at(c.position, c.target, c.up) @ model_matrix(scene.model, rm)
    proj = cam.projection(c, width, height, aspect)
    v = rm.positions @ mv[:3, :3].T + mv[:3, 3]
    w = -v[:, 2] if proj.perspective else 1.0
    return np.stack([proj.sx * v[:, 0] / w, proj.sy * v[:, 1] / w], axis=1)


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
@pytest.mark.parametrize("width, height, aspect", SIZES)
@pytest.mark.parametrize("name", ["teapot", "torus", "triangle", "prism"])
def test_projected_vertices_reach_the_fill_on_the_binding_side_centred(
    name, width, height, aspect, projection
):
    scene = termshade.make_scene(name, camera={"projection": projection})
    p = ndc(scene, width, height, aspect)
    hi, lo = p.max(axis=0), p.min(axis=0)
    assert max(hi.max(), -lo.min()) == pytest.approx(framing.FILL, abs=1e-9)
    assert hi == pytest.approx(-lo, abs=1e-9)  # centred on both axes


def test_orthographic_and_other_orientations_fill_the_frame():
    for model in (
        {"rotate": [0, 0, 0]},
        {"rotate": [70, 10, 0]},
        {"rotate": [0, 90, 30]},
        {"translate": [3, -2, 1]},
        {"scale": 7.0},
    ):
        for projection in ("perspective", "orthographic"):
            scene = termshade.make_scene("teapot", model=model, camera={"projection": projection})
            for w, h, a in SIZES:
                frame = termshade.render(scene, w, h, pixel_aspect=a)
                assert_framed(frame.mask, f"{model} {projection} {w}x{h}", slack=2)


@pytest.mark.parametrize("factor", [1e-30, 1e30])
def test_framing_does_not_depend_on_the_units(factor):
    """Not normalized: a model of any size is framed the same (within the handled range)."""
    mesh = builtin_mesh("teapot")
    ref = termshade.render(Scene(model=ModelSpec(normalize=False), mesh=mesh), 160, 96)
    big = replace(mesh, vertices=mesh.vertices * factor)
    with np.errstate(all="raise"):
        frame = termshade.render(Scene(model=ModelSpec(normalize=False), mesh=big), 160, 96)
    assert_framed(frame.mask, f"x {factor}")
    assert (frame.mask != ref.mask).sum() <= 4


def test_a_camera_with_a_position_is_kept_exactly(tmp_path):
    scene = termshade.make_scene("teapot", camera={"position": [0.0, 0.0, 3.5]})
    assert framing.framed(scene, 320, 240) is scene
    old = Camera(position=(0.0, 0.0, 3.5))
    assert scene.camera == old
    frame = termshade.render(scene, 320, 240)
    fx, _, _, _ = bounds(frame.mask)
    assert fx < 0.6  # the old picture: the teapot small in the middle
    path = tmp_path / "s.toml"
    path.write_text(
        '[model]\nsource = "sphere"\n[camera]\nposition = [0.5, 1.0, 4.0]\n'
        "target = [0.1, 0.0, 0.0]\nfov = 30\n"
    )
    loaded = termshade.load_scene(path)
    assert loaded.camera.position == (0.5, 1.0, 4.0)
    assert loaded.camera.target == (0.1, 0.0, 0.0)
    assert framing.framed(loaded, 64, 48).camera == loaded.camera
    same = termshade.render(replace(loaded, camera=replace(loaded.camera)), 64, 48)
    assert np.array_equal(termshade.render(loaded, 64, 48).color, same.color)


def test_a_camera_table_without_a_position_is_framed(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('[model]\nsource = "torus"\n[camera]\nfov = 30\nprojection = "orthographic"\n')
    scene = termshade.load_scene(path)
    assert scene.camera.position is None
    assert_framed(termshade.render(scene, 200, 100).mask, "scene file without a position")
    for key, value in (("target", "[0, 1, 0]"), ("height", "3.0")):
        path.write_text(f"[camera]\n{key} = {value}\n")
        with pytest.raises(SceneError, match=f"camera.{key}: needs camera.position"):
            termshade.load_scene(path)


def test_default_camera_api_and_the_default_image():
    scene = termshade.make_scene("teapot")
    assert scene.camera.position is None and framing.is_framed(scene.camera)
    frame = termshade.render(scene)
    assert frame.mask.shape == (480, 640)
    assert_framed(frame.mask, "the default 640x480 PNG")
    assert frame.mask.mean() > 0.3  # was 9 % with the old fixed camera


def test_overlays_and_explain_use_the_framed_camera():
    from termshade.explain import explain_pixel
    from termshade.overlays import project

    scene = termshade.make_scene("sphere")
    w, h = 120, 90
    frame = termshade.render(scene, w, h)
    text, value, face = explain_pixel(scene, w // 2, h // 2, w, h)
    assert face == frame.face[h // 2, w // 2] >= 0
    assert np.allclose(value, frame.color[h // 2, w // 2], atol=1e-5)
    xy, _ = project(scene, np.zeros((1, 3)), w, h)  # the sphere's centre: the image centre
    assert xy[0] == pytest.approx((w / 2, h / 2), abs=1e-6)


# ------------------------------------------------------------------ viewer


def viewer_mask(scene, state, cols: int, rows: int) -> np.ndarray:
    """Cells the picture covers (ascii glyphs, fill mode: lit cells are not blank)."""
    from termshade.viewer.frames import Display, compose

    cells = compose(
        scene,
        replace(state, mode="fill"),
        cols,
        rows,
        Display(depth=0, cell_aspect=2.0, tolerance=0),
    )
    return cells.chars[:-1] != ord(" ")  # the last row is the status line


def viewer_state(scene):
    from termshade.viewer.state import initial_state

    return initial_state(scene, "ascii", ("ascii",))


def test_viewer_frames_the_model_and_again_after_a_resize():
    from termshade.viewer import Display, Viewer

    scene = termshade.make_scene("teapot")
    viewer = Viewer(
        scene,
        replace(viewer_state(scene), mode="fill"),
        Display(depth=0, cell_aspect=2.0, tolerance=0),
    )
    for size in [(120, 40), (60, 40), (200, 30), (40, 41)]:
        viewer.invalidate()
        viewer.frame(size, 0.0)
        shown = viewer.screen.shown.chars[:-1] != ord(" ")
        fx, fy, ox, oy = bounds(shown)
        cols, rows = size
        # whole cells: the bounds may be a cell short of 85 % on a narrow side
        assert 0.85 - 1.0 / min(cols, rows - 1) <= max(fx, fy) <= 0.90, (size, fx, fy)
        assert abs(ox) <= 1.0 and abs(oy) <= 1.0


def test_viewer_orbit_keeps_the_size_zoom_is_relative_and_r_resets():
    from termshade.viewer.state import handle_key

    scene = termshade.make_scene("teapot")
    start = viewer_state(scene)
    cols, rows = 120, 49  # 120 x 48 cells of aspect 2: the width binds (the teapot is wide)
    fx0 = bounds(viewer_mask(scene, start, cols, rows))[0]
    assert 0.85 <= fx0 <= 0.90
    state, widths = start, []
    for _ in range(72):  # a full turn in 5-degree steps
        state = handle_key(state, "LEFT")
        fx, fy, _, _ = bounds(viewer_mask(scene, state, cols, rows))
        assert max(fx, fy) <= 0.95 + 2.0 / cols  # never out of the frame
        widths.append(fx)
    steps = np.abs(np.diff([fx0] + widths))
    assert steps.max() < 0.06  # no jump in size from one step to the next
    assert widths[-1] == pytest.approx(fx0, abs=1.0 / cols)
    # the body (not the spout) keeps its size: seen from the front it is narrower than fx0
    front = bounds(viewer_mask(scene, replace(start, yaw=90.0), cols, rows))[0]
    assert front < fx0 - 0.1
    zoomed = handle_key(start, "+")
    assert bounds(viewer_mask(scene, zoomed, cols, rows))[0] > fx0 + 0.03
    away = handle_key(start, "-")
    assert bounds(viewer_mask(scene, away, cols, rows))[0] < fx0 - 0.03
    back = handle_key(handle_key(away, "UP"), "r", start)
    assert np.array_equal(
        viewer_mask(scene, back, cols, rows), viewer_mask(scene, start, cols, rows)
    )


def test_viewer_orbit_backs_off_before_the_model_leaves_the_frame():
    from termshade.viewer.state import scene_for

    # a long thin box seen end-on at the start: turned 90 degrees it would overflow
    scene = termshade.make_scene("cube", model={"scale": 1.0, "rotate": [0, 0, 0]})
    rod = replace(scene.mesh, vertices=scene.mesh.vertices * np.array([0.1, 0.1, 1.0]))
    scene = replace(scene, mesh=rod)
    start = viewer_state(scene)
    end_on = termshade.render(scene_for(scene, start), 160, 100)
    assert_framed(end_on.mask, "end-on")
    side = termshade.render(scene_for(scene, replace(start, yaw=90.0)), 160, 100)
    fx, fy, _, _ = bounds(side.mask)
    assert 0.9 <= max(fx, fy) <= 0.96


def test_explicit_camera_in_the_viewer_orbits_about_its_target():
    from termshade.viewer.state import scene_for

    scene = termshade.make_scene("sphere", camera={"position": [0.0, 0.0, 3.5]})
    moved = scene_for(scene, replace(viewer_state(scene), yaw=90.0)).camera
    assert moved.position == pytest.approx((3.5, 0.0, 0.0))
    assert moved.target == (0.0, 0.0, 0.0)


# ------------------------------------------------------------------ compare, record


def test_compare_panels_and_record_frames_are_framed(tmp_path):
    from termshade.compare import compare_cells, compare_frames
    from termshade.output.present import Target
    from termshade.record import frames_at

    scene = termshade.make_scene("teapot")
    for _, frame in compare_frames(scene, "shading", 200, 150):
        assert_framed(frame.mask, "compare panel")
    cells = compare_cells(
        scene, "terms", Target(kind="lines", glyphs="ascii", depth=0, cols=160, rows=30)
    )
    assert (cells.chars[1:] != ord(" ")).any()
    for frame in frames_at(scene, [0.0, 1.0], Target(kind="png", width=120, height=90)):
        assert_framed(frame.mask, "record frame")


# ------------------------------------------------------------------ termshade render

BASE_ENV = {
    k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "FORCE_COLOR", "COLORTERM", "TERM")
}
BASE_ENV["LANG"] = "C.UTF-8"


def printed_rows(text: str) -> list[str]:
    lines = text.split("\n")
    assert lines[-1] == ""
    return lines[:-1]


def test_render_prints_only_the_rows_the_picture_needs():
    r = subprocess.run(
        [sys.executable, "-m", "termshade", "render", "torus", "--cols", "60", "--color", "never"],
        capture_output=True,
        text=True,
        env=BASE_ENV,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    lines = printed_rows(r.stdout)
    assert 8 <= len(lines) < 24  # not the 24 rows of a pipe
    drawn = [i for i, line in enumerate(lines) if line.strip()]
    assert drawn[-1] - drawn[0] + 1 >= 0.8 * len(lines)  # the margins only
    widest = max(len(line.rstrip()) - (len(line) - len(line.lstrip())) for line in lines)
    assert 0.85 * 60 - 1 <= widest <= 0.9 * 60
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "termshade",
            "render",
            "torus",
            "--cols",
            "60",
            "--rows",
            "20",
            "--color",
            "never",
        ],
        capture_output=True,
        text=True,
        env=BASE_ENV,
        timeout=120,
    )
    assert len(printed_rows(r.stdout)) == 20  # --rows: exactly those


def pty_render(model: str, cols: int, rows: int) -> bytes:
    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    try:
        proc = subprocess.Popen(
            [sys.executable, "-m", "termshade", "render", model],
            stdout=slave,
            stderr=subprocess.PIPE,
            env={**BASE_ENV, "COLORTERM": "truecolor", "TERM": "xterm-256color"},
        )
        os.close(slave)
        slave = -1
        data = b""
        while True:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            data += chunk
        _, err = proc.communicate(timeout=120)  # (closes the pipe)
        assert proc.returncode == 0, err
    finally:
        os.close(master)
        if slave >= 0:
            os.close(slave)
    return data.replace(b"\r\n", b"\n")


@pytest.mark.terminal
def test_render_on_a_terminal_prints_the_needed_rows_at_its_width():
    import pyte

    data = pty_render("torus", 70, 30)
    n = data.count(b"\n")
    assert 8 <= n < 29  # fewer than the terminal's rows - 1
    screen = pyte.Screen(70, 30)
    pyte.ByteStream(screen).feed(data.replace(b"\n", b"\r\n"))
    covered = np.array([[screen.buffer[y][x].data != " " for x in range(70)] for y in range(n)])
    fx, fy, _, _ = bounds(covered)
    assert 0.85 <= fx <= 0.9  # framed to the width
    assert fy <= 0.95
    tall = pty_render("sphere", 70, 20)  # a round model: capped by the height
    assert tall.count(b"\n") == 19


def test_fitted_height():
    scene = termshade.make_scene("torus")
    h = framing.fitted_height(scene, 200, 400, 1.0, step=2)
    assert h % 2 == 0 and h < 400
    frame = termshade.render(scene, 200, h)
    fx, fy, _, _ = bounds(frame.mask)
    assert 0.85 <= fx <= 0.9 and 0.8 <= fy <= 0.9
    assert framing.fitted_height(scene, 200, 40, 1.0, step=2) == 40  # capped
    fixed = termshade.make_scene("torus", camera={"position": [0, 0, 3.5]})
    assert framing.fitted_height(fixed, 200, 400, 1.0, step=2) == 400


def fresh(name: str = "cube") -> Scene:
    """A scene of a built-in whose mesh (hence render mesh) is new: no framing made yet."""
    return replace(Scene(), model=ModelSpec(source=name), mesh=builtin_mesh(name))


def test_notes_give_back_the_same_cameras_and_rows():
    scene = fresh()
    rm = cached_render_mesh(scene.mesh, 180.0)
    want = framing.framed(scene, 64, 48).camera
    rows = framing.fitted_height(scene, 64, 100, 2.0, step=2)
    notes = framing.new_notes(rm)
    assert notes is not None and len(notes) == 2
    assert {k.split(":")[0] for k in notes} == {"framed", "fitted"}
    assert framing.new_notes(rm) is None  # nothing new since
    again = fresh()
    framing.take_notes(cached_render_mesh(again.mesh, 180.0), notes)
    assert framing.framed(again, 64, 48).camera == want
    assert framing.fitted_height(again, 64, 100, 2.0, step=2) == rows
    # a note stands for exactly its key: another size is framed, and differs
    assert framing.framed(again, 48, 64).camera != want


@pytest.mark.parametrize(
    "bad", [[1.0] * 11, [1.0] * 11 + [1], ["x"] * 12, [1.0] * 13, {"a": 1}, None]
)
def test_a_note_that_is_not_a_camera_is_not_used(bad):
    scene = fresh()
    rm = cached_render_mesh(scene.mesh, 180.0)
    want = framing.framed(scene, 64, 48).camera
    notes = framing.new_notes(rm)
    assert notes is not None
    (key,) = [k for k in notes if k.startswith("framed:")]
    again = fresh()
    framing.take_notes(cached_render_mesh(again.mesh, 180.0), {key: bad, 7: [1.0] * 12})
    assert framing.framed(again, 64, 48).camera == want
    framing.take_notes(cached_render_mesh(again.mesh, 180.0), "not notes")


def test_a_camera_kept_with_an_integer_up_is_not_noted():
    # a model too small to frame keeps the fixed camera, and its up as given
    scene = fresh()
    scene = replace(
        scene,
        model=replace(scene.model, normalize=False, scale=1e-120),
        camera=replace(scene.camera, up=(0, 1, 0)),
    )
    rm = cached_render_mesh(scene.mesh, 180.0)
    assert framing.framed(scene, 64, 48).camera.up == (0, 1, 0)
    assert framing.new_notes(rm) is None


def test_notes_are_kept_up_to_their_most():
    scene = fresh()
    rm = cached_render_mesh(scene.mesh, 180.0)
    for w in range(10, 10 + framing.NOTES_MAX + 5):
        framing.framed(scene, w, 48)
    notes = framing.new_notes(rm)
    assert notes is not None and len(notes) == framing.NOTES_MAX
    assert any(", 78, 48, 1.0)" in k for k in notes)  # the newest kept, the oldest not
    assert not any(", 10, 48, 1.0)" in k for k in notes)
