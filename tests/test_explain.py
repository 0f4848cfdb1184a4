"""explain: the lecture's worked example, and the printed value of a pixel = the render."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import termshade
from termshade import cli
from termshade.explain import explain_face, explain_frame_pixel, explain_pixel, lecture_scene, num


def run_cli(capsys, *args):
    status = cli.main(list(args))
    out = capsys.readouterr()
    return status, out.out, out.err


def test_explain_triangle_reproduces_the_lecture(capsys):
    status, out, err = run_cli(capsys, "explain", "triangle")
    assert status == 0, err
    assert "P1 = (0, 1, 1)" in out and "P2 = (-1, -1, -1)" in out and "P3 = (1, -1, -1)" in out
    assert "n' = (P3 - P2) x (P1 - P2) = (2, 0, 0) x (1, 2, 2) = (0, -4, 4)" in out
    assert "|n'| = 5.6569 = sqrt(32)" in out
    assert "q = -d = (0, 0, 1)" in out
    assert "cos(theta) = q . n = 0.7071 = cos 45 deg" in out
    assert "(180, 180, 180)" in out  # docs/spec/shading.md §3: stored as 180 in an 8-bit image
    assert "front-facing: drawn" in out


ROOT = Path(__file__).resolve().parents[1]  # the repository


@pytest.mark.parametrize("projection", ["perspective", "orthographic"])
def test_the_cited_spec_sections_are_in_the_repository(capsys, tmp_path, projection):
    scene = tmp_path / "scene.toml"
    scene.write_text(f'[model]\nsource = "cube"\n[camera]\nprojection = "{projection}"\n')
    status, out, err = run_cli(capsys, "explain", "--scene", str(scene), "--face", "0")
    assert status == 0, err
    cited = re.findall(r"\((docs/spec/[a-z]+\.md) section (\d+)\)", out)
    assert "back-face test (docs/spec/shading.md section 5)" in out and out.isascii()
    for path, section in cited:
        text = (ROOT / path).read_text()
        assert re.search(rf"^## {section}\. ", text, re.M), (path, section)


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_explain_triangle_face_and_every_shading_model_give_0_7071(capsys, shading):
    status, out, _ = run_cli(
        capsys, "explain", "triangle", "--shading", shading, "--size", "64x48", "--pixel", "30,20"
    )
    assert status == 0
    assert "cos(theta) = q . n = 0.7071" in out
    sums = re.findall(r"^I \(unclamped\) = \((.*)\)$", out, re.M)
    assert sums and all(abs(float(x) - 0.7071) < 1e-4 for x in sums[0].split(","))


@pytest.mark.parametrize(
    "shading, says",
    [
        ("flat", "(flat shading: the whole face in this colour):"),
        ("phong", ": the colour flat shading would give the whole face; phong shading "),
        ("gouraud", ": the colour flat shading would give the whole face; gouraud shading "),
    ],
)
def test_a_face_says_what_its_centroid_value_is_under_each_shading(capsys, shading, says):
    status, out, _ = run_cli(capsys, "explain", "triangle", "--shading", shading, "--face", "0")
    assert status == 0 and f"{shading} shading" in out.splitlines()[0]
    (line,) = [ln for ln in out.splitlines() if ln.startswith("evaluated once at the face")]
    assert says in line


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
@pytest.mark.parametrize("model", ["teapot", "prism"])
def test_explained_pixel_equals_the_rendered_pixel(shading, model):
    scene = termshade.make_scene(
        model,
        settings={"shading": shading, "specular_model": "blinn" if model == "prism" else "phong"},
    )
    w, h = 64, 48
    frame = termshade.render(scene, w, h, time=0.7)
    ys, xs = np.nonzero(frame.mask)
    rng = np.random.default_rng(4)
    picks = rng.choice(len(xs), size=8, replace=False)
    for i in picks:
        x, y = int(xs[i]), int(ys[i])
        text, value, face = explain_pixel(scene, x, y, w, h, time=0.7)
        assert face == frame.face[y, x]
        assert np.abs(value - frame.color[y, x]).max() < 1e-6, (x, y, value, frame.color[y, x])
        assert "rendered pixel" in text


def test_explained_background_pixel():
    scene = termshade.make_scene("teapot")
    text, value, face = explain_pixel(scene, 0, 0, 32, 24)
    assert face == -1 and "background" in text
    assert np.array_equal(value, np.asarray(scene.settings.background))


def test_back_face_is_reported_culled():
    scene = lecture_scene(termshade.make_scene("cube"))
    texts = [explain_face(scene, f)[0] for f in range(12)]
    culled = sum("back-facing: culled" in t for t in texts)
    drawn = sum("front-facing: drawn" in t for t in texts)
    assert culled + drawn == 12 and culled >= 6 and drawn >= 2


def test_explain_face_out_of_range_is_a_usage_error(capsys):
    status, _, err = run_cli(capsys, "explain", "triangle", "--face", "3")
    assert status == 2 and "face 3" in err


def test_a_pixel_of_a_rendered_frame_reads_its_visibility_buffer(raster_calls):
    """explain_frame_pixel rasterises nothing; explain_pixel renders once (it rasterised
    twice before); both print the same."""
    scene = termshade.make_scene("teapot", settings={"shading": "phong"})
    frame = termshade.render(scene, 64, 48, time=0.7, pixel_aspect=2.0)
    ys, xs = np.nonzero(frame.mask)
    x, y = int(xs[len(xs) // 2]), int(ys[len(ys) // 2])
    del raster_calls[:]
    text, value, face = explain_frame_pixel(frame, x, y)
    assert raster_calls == []
    assert face == frame.face[y, x] and np.abs(value - frame.color[y, x]).max() < 1e-6
    b = frame.bary[y, x].astype(np.float64)
    assert f"b1, b2, b3 = ({', '.join(num(v) for v in b)})" in text
    again = explain_pixel(scene, x, y, 64, 48, time=0.7, pixel_aspect=2.0)
    assert raster_calls == ["rasterize"]
    assert again[0] == text and again[2] == face


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_the_lecture_example_from_a_frame(shading):
    """docs/spec/shading.md section 3: cos(theta) = 4 / sqrt(32) = 0.7071 -> 8 bits 180."""
    scene = lecture_scene(termshade.make_scene("triangle", settings={"shading": shading}))
    frame = termshade.render(scene, 64, 48)
    text, value, face = explain_frame_pixel(frame, 30, 20)
    assert face == 0 and "cos(theta) = q . n = 0.7071 = cos 45 deg" in text
    assert np.allclose(value, 4 / np.sqrt(32), atol=1e-6)
    assert "8 bit: round(255 I) = (180, 180, 180)" in text


def test_explain_frame_pixel_refuses_pixels_outside_and_frames_without_setup():
    frame = termshade.render(termshade.make_scene("cube"), 16, 12)
    with pytest.raises(IndexError):
        explain_frame_pixel(frame, 16, 0)
    with pytest.raises(ValueError, match="no setup"):
        explain_frame_pixel(replace(frame, setup=None), 8, 6)


def test_a_background_pixel_is_a_blank_as_render_draws_it():
    from termshade.explain import explain_pixel

    scene = termshade.make_scene("teapot")
    text, _, face = explain_pixel(scene, 0, 0, 64, 48)
    assert face == -1 and "a blank" in text and "character '.'" not in text
    covered, _, face = explain_pixel(scene, 32, 24, 64, 48)
    assert face >= 0 and "-> character '" in covered


def test_the_palette_line_names_the_colours_terminals_draw():
    from termshade.explain import palette_line

    # palette colours are themselves: black is cube colour 16 and xterm colour 0; #875f00
    # is cube levels (2, 1, 0) = 16 + 36 * 2 + 6 * 1 = 94
    assert palette_line(np.array([0, 0, 0], np.uint8)) == (
        "drawn in 256 colours as 16 (64/64); in 16 colours as 0 (64/64)"
        " (an 8x8 patch, ordered dither)"
    )
    assert palette_line(np.array([135, 95, 0], np.uint8)).startswith(
        "drawn in 256 colours as 94 (64/64);"
    )
    # in 16 colours a light grey lies between 7 and 8: a dither of both, shares adding to 64
    sixteen = palette_line(np.array([183, 183, 183], np.uint8)).split("; in 16 colours as ")[1]
    shares = {int(c): int(n) for c, n in re.findall(r"(\d+) \((\d+)/64\)", sixteen)}
    assert set(shares) == {7, 8} and sum(shares.values()) == 64
