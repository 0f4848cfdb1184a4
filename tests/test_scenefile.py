"""Scene files (docs/spec/scene.md): every key, its checks, and the error messages."""

from __future__ import annotations

import re
import textwrap
import tomllib
from pathlib import Path

import pytest

import termshade
from termshade.errors import SceneError
from termshade.scene import Scene
from termshade.scenefile import SCHEMA, read_scene_file, scene_from_dict

ROOT = Path(__file__).resolve().parents[1]  # the repository
SCENE_MD = ROOT / "docs" / "spec" / "scene.md"

FULL = """
ambient = [0.15, 0.15, 0.15]

[image]
width = 64
height = 48

[model]
source = "teapot"
normalize = true
scale = 1.0
rotate = [0.0, 30.0, 0.0]
translate = [0.0, 0.0, 0.0]
crease_angle = 180.0

[camera]
projection = "perspective"
position = [0.0, 0.0, 3.5]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 45.0
height = 2.5
near = 0.1
far = 100.0

[[lights]]
type = "point"
position = [3.0, 3.0, 4.0]
direction = [0.0, 0.0, -1.0]
color = [1.0, 1.0, 1.0]
orbit = true

[[lights]]
type = "directional"
direction = [1.0, 0.0, 0.0]
color = 0.5
orbit = false

[material]
color = [0.8, 0.5, 0.2]
k = 1.0
specular_coefficient = 0.5
exponent = 20.0

[settings]
mode = "shade"
shading = "phong"
specular_model = "phong"
cull = true
background = [0.0, 0.0, 0.0]
"""


def write(tmp_path, text, name="scene.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_the_documented_example_loads_and_renders(tmp_path):
    scene = termshade.load_scene(write(tmp_path, FULL))
    assert (scene.width, scene.height) == (64, 48)
    assert len(scene.lights) == 2 and scene.lights[1].color == (0.5, 0.5, 0.5)
    assert scene.mesh is not None and scene.mesh.n_triangles == 6320
    frame = termshade.render(scene)
    assert frame.color.shape == (48, 64, 3) and frame.mask.any()


def test_empty_file_gives_the_defaults(tmp_path):
    scene = read_scene_file(write(tmp_path, ""))
    assert scene.model.source == "teapot" and scene.settings.shading == "phong"
    assert scene.ambient == (0.15, 0.15, 0.15) and scene.material.exponent == 20.0


def test_the_spec_s_example_and_examples_scene_toml_are_the_default_scene():
    block = SCENE_MD.read_text().split("```toml\n")[1].split("```")[0]
    assert scene_from_dict(tomllib.loads(block)) == Scene()
    assert read_scene_file(ROOT / "examples" / "scene.toml") == Scene()


def key_table(text: str, column: int) -> dict[str, str]:
    """``{key: default}`` of a Markdown table whose rows start with a `key` cell."""
    rows = re.findall(r"^\| `([a-z_]{2,}[a-z_\[\].]*)` \|(.*)$", text, re.M)
    return {key.replace("[i]", ""): cells.split("|")[column - 1].strip() for key, cells in rows}


@pytest.mark.parametrize("document, column", [(SCENE_MD, 2), (ROOT / "README.md", 1)])
def test_the_key_tables_list_every_key_with_its_default(document, column):
    listed = key_table(document.read_text(), column)
    assert set(listed) == {"ambient", "lights"} | {
        f"{t}.{k}" for t, keys in SCHEMA.items() for k in keys
    }
    text = SCENE_MD.read_text()
    example = tomllib.loads(text.split("```toml\n")[1].split("```")[0])  # = the defaults
    for key, default in listed.items():
        table, _, name = key.partition(".")
        # absent: a key whose absence means something (the framed camera), and the keys
        # read only with camera.position
        if default == "unset" or key in ("camera.target", "camera.height"):
            assert name not in example[table], key
        elif name:
            value = example[table][0] if table == "lights" else example[table]
            assert tomllib.loads(f"x = {default.strip('`')}")["x"] == value[name], key


def test_examples_tux_toml_renders(tmp_path):
    scene = termshade.load_scene(ROOT / "examples" / "tux.toml")
    assert scene.mesh.name == "tux" and len(scene.mesh.materials) == 3
    frame = termshade.render(scene, 64, 48)
    assert frame.mask.any()


@pytest.mark.parametrize(
    "text, message",
    [
        ("[lights]\ncolor = 1", "1: lights: expected one or more [[lights]] tables"),
        ("[[lights]]\ncolor = [1, 2]", "2: lights[0].color: expected 3 numbers"),
        ("[[lights]]\ncolor = 'red'", "2: lights[0].color: expected 3 numbers"),
        (
            "[[lights]]\ntype = 'spot'",
            "2: lights[0].type: expected one of point, directional, got 'spot'",
        ),
        (
            "[[lights]]\n[[lights]]\ntype = 'directional'\ndirection = [0, 0, 0]",
            "4: lights[1].direction: must not be zero",
        ),
        ("[camera]\nfov = 'wide'", "2: camera.fov: expected a number"),
        ("[camera]\nfov = 0", "2: camera.fov: 0 is out of range ((0, 179])"),
        (
            "[camera]\nfar = 1.0\nnear = 5.0",
            "3: camera.near: 5.0 must be less than camera.far (1.0)",
        ),
        (
            "[camera]\nzoom = 2",
            "2: camera.zoom: unknown key (known: projection, position, target, up, fov, height, "
            "near, far)",
        ),
        (
            "colour = 1",
            "1: colour: unknown key (known: ambient, camera, image, lights, material, model, "
            "settings)",
        ),
        ("[material]\nk = 0", "2: material.k: 0 is out of range ((0, 1])"),
        ("[material]\ncolor = [1.5, 0, 0]", "2: material.color: 1.5 is out of range ([0, 1])"),
        (
            "[settings]\nmode = 'solid'",
            "2: settings.mode: expected one of wire, cull, fill, shade, got 'solid'",
        ),
        ("[settings]\ncull = 1", "2: settings.cull: expected true or false"),
        ("[image]\nwidth = 1.5", "2: image.width: expected an integer"),
        ("[model]\nscale = -1", "2: model.scale: -1 is out of range ((0, 1e300])"),
        ("[model]\ncrease_angle = 200", "2: model.crease_angle: 200 is out of range ([0, 180])"),
        ("[model]\nrotate = [0, inf, 0]", "2: model.rotate: inf is not a finite number"),
        (
            "[camera]\nposition = [0, 0, 1]\ntarget = [0, 0, 1]",
            "3: camera.target: equals camera.position",
        ),
        (
            "[camera]\nup = [0, 0, 1]\nposition = [0, 0, 3]",
            "2: camera.up: parallel to the viewing direction",
        ),
    ],
)
def test_bad_values_name_the_key_and_its_line(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert str(err.value) == f"{path}:{message}"


def test_toml_syntax_error_gives_the_line(tmp_path):
    path = write(tmp_path, "[camera]\nfov = 45\nnear = = 1\n")
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert err.value.line == 3
    assert str(err.value).startswith(f"{path}:3: invalid TOML: ")


def test_missing_and_binary_scene_files(tmp_path):
    with pytest.raises(SceneError, match="no such file"):
        read_scene_file(tmp_path / "nope.toml")
    bad = tmp_path / "bin.toml"
    bad.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    with pytest.raises(SceneError, match="not a text file"):
        read_scene_file(bad)


def test_mesh_path_is_relative_to_the_scene_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "tri.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    path = write(tmp_path / "sub", '[model]\nsource = "tri.obj"\n')
    scene = termshade.load_scene(path)
    assert scene.mesh.n_triangles == 1


def test_scalar_colour_means_all_three_channels():
    scene = scene_from_dict({"material": {"color": 0.25}, "ambient": 0.5})
    assert scene.material.color == (0.25, 0.25, 0.25)
    assert scene.ambient == (0.5, 0.5, 0.5)


OLD_KEYS = """
[material]
color = 0.5
specular = 0.25

[render]
mode = "fill"
specular = "blinn"
"""

NEW_KEYS = """
[material]
color = 0.5
specular_coefficient = 0.25

[settings]
mode = "fill"
specular_model = "blinn"
"""


def test_old_keys_give_the_same_scene_and_a_warning_line_each(tmp_path):
    old = read_scene_file(write(tmp_path, OLD_KEYS, "old.toml"))
    new = read_scene_file(write(tmp_path, NEW_KEYS, "new.toml"))
    assert old == new != Scene()
    assert old.settings.specular_model == "blinn" and old.material.specular_coefficient == 0.25
    path = tmp_path / "old.toml"
    assert old.warnings == (
        f"{path}:4: 'material.specular' is deprecated; use 'material.specular_coefficient'",
        f"{path}:6: 'render' is deprecated; use 'settings'",
        f"{path}:8: 'render.specular' is deprecated; use 'settings.specular_model'",
    )
    assert new.warnings == ()


@pytest.mark.parametrize(
    "text, line",
    [
        ('render.specular = "blinn"\n', 1),
        ('ambient = 0.1\nrender = { mode = "fill", specular = "blinn" }\n', 2),
        ('[model]\nscale = 1.0\n[render]\n# specular = "phong"\nspecular="blinn"\n', 5),
    ],
)
def test_the_warning_finds_the_line_of_a_dotted_or_inline_key(tmp_path, text, line):
    path = write(tmp_path, text)
    scene = read_scene_file(path)
    assert scene.settings.specular_model == "blinn"
    assert (
        f"{path}:{line}: 'render.specular' is deprecated; use 'settings.specular_model'"
        in scene.warnings
    )


@pytest.mark.parametrize(
    "text, message",
    [
        (
            '[render]\nmode = "fill"\n[settings]\nshading = "flat"\n',
            "1: 'render' and 'settings' both given; use only 'settings'",
        ),
        (
            "[material]\nspecular = 0.1\nspecular_coefficient = 0.2\n",
            "2: 'material.specular' and 'material.specular_coefficient' both given; "
            "use only 'material.specular_coefficient'",
        ),
        (
            '[render]\nspecular = "blinn"\nspecular_model = "phong"\n',
            "2: 'render.specular' and 'render.specular_model' both given; "
            "use only 'settings.specular_model'",
        ),
    ],
)
def test_an_old_and_a_new_name_together_are_an_error(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert str(err.value) == f"{path}:{message}"


def test_an_old_key_with_a_bad_value_is_named_as_written(tmp_path):
    path = write(tmp_path, '[render]\nspecular = "gouraud"\n')
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert (
        str(err.value)
        == f"{path}:2: render.specular: expected one of phong, blinn, none, got 'gouraud'"
    )
    path = write(tmp_path, "[settings]\nspecular = 'blinn'\n")  # never a key of [settings]
    with pytest.raises(SceneError, match=r"settings\.specular: unknown key"):
        read_scene_file(path)


def test_the_api_warns_of_old_keys(tmp_path):
    with pytest.warns(DeprecationWarning, match="'render' is deprecated; use 'settings'") as got:
        old = termshade.make_scene("cube", render={"shading": "flat"})
    assert got[0].filename == __file__  # points at the caller
    assert old == termshade.make_scene("cube", settings={"shading": "flat"})
    path = write(tmp_path, OLD_KEYS)
    with pytest.warns(DeprecationWarning) as got:
        scene = termshade.load_scene(path)
    assert [str(w.message) for w in got] == list(scene.warnings) and len(got) == 3
    assert got[0].filename == __file__
    with pytest.warns(DeprecationWarning, match="'material.specular' is deprecated"):
        assert (
            scene_from_dict({"material": {"specular": 0.25}}).material
            == scene_from_dict({"material": {"specular_coefficient": 0.25}}).material
        )


# ------------------------------------------------------- every numeric key has a range


def scene_keys():
    """(table, key, check) of every key, from the code's own tables."""
    from termshade.scenefile import TOP_LEVEL

    for key, check in TOP_LEVEL.items():
        yield "", key, check
    for table, keys in SCHEMA.items():
        for key, check in keys.items():
            yield table, key, check


def _toml_number(v: float, integer: bool) -> str:
    if v != v:
        return "nan"
    if v in (float("inf"), float("-inf")):
        return "inf" if v > 0 else "-inf"
    return str(int(v)) if integer else repr(float(v))


def outside(bounds) -> list[float]:
    """Values just outside a key's bounds, and the non-finite ones."""
    import math

    values = [math.inf, -math.inf, math.nan]
    if math.isfinite(bounds.lo):
        step = 1 if bounds.integer else max(abs(bounds.lo), 1.0) * 1e-9
        values.append(bounds.lo if bounds.lo_open else bounds.lo - step)
    if math.isfinite(bounds.hi):
        values.append(bounds.hi + (1 if bounds.integer else max(abs(bounds.hi), 1.0) * 1e-9))
    return values


def test_every_numeric_key_has_a_range_checked_with_file_and_line(tmp_path):
    """Each numeric key of the table, written on line 3 of a file, with a value outside
    its range: a one-line error naming the file, line 3, the key and the range. A key
    added without a range (a check without ``bounds``) fails here."""
    from termshade.scenefile import Bounds, _boolean, _Choice, _string

    numeric = 0
    for table, key, check in scene_keys():
        bounds = getattr(check, "bounds", None)
        if bounds is None:
            assert check in (_boolean, _string) or isinstance(check, _Choice), (table, key)
            continue
        assert isinstance(bounds, Bounds)
        numeric += 1
        dotted = f"{table}.{key}" if table else key
        shown = f"{'lights[0]' if table == 'lights' else table}.{key}" if table else key
        header = {"": "# top level", "lights": "[[lights]]"}.get(table, f"[{table}]")
        for value in outside(bounds):
            number = _toml_number(value, bounds.integer)
            written = f"[1, {number}, 1]" if getattr(check, "scalar", None) is False else number
            path = write(tmp_path, f"# a scene\n{header}\n{key} = {written}\n")
            with pytest.raises(SceneError) as err:
                read_scene_file(path)
            message = str(err.value)
            assert message.startswith(f"{path}:3: {shown}: "), (dotted, number, message)
            assert "\n" not in message
            if value == value and abs(value) != float("inf"):
                assert f"is out of range ({bounds.text()})" in message, message
            elif bounds.integer:  # TOML's inf and nan are floats
                assert message.endswith(": expected an integer"), message
            else:
                assert "is not a finite number" in message, message
    assert numeric == 24  # ambient, image 2, model 5, camera 7, lights 4, material 4, background


def test_every_numeric_key_s_range_is_in_the_spec_table():
    """The range column of docs/spec/scene.md names each bound of the code's table."""
    import math

    from termshade.errors import bound_text as _shown

    ranges = key_table(SCENE_MD.read_text(), 3)
    for table, key, check in scene_keys():
        bounds = getattr(check, "bounds", None)
        if bounds is None:
            continue
        cell = ranges[f"{table}.{key}" if table else key]
        for b in (bounds.lo, bounds.hi):
            if math.isfinite(b):
                assert _shown(b) in cell or f"{b:g}" in cell, (key, b, cell)
        assert ("> 0" in cell) == bounds.lo_open, (key, cell)


def test_the_cli_prints_a_scene_range_error_as_file_line_key(tmp_path):
    import subprocess
    import sys

    path = write(tmp_path, "[model]\nsource = 'cube'\n\n[[lights]]\n[[lights]]\ncolor = -1\n")
    termshade_bin = Path(sys.executable).with_name("termshade")
    done = subprocess.run(
        [str(termshade_bin), "render", "--scene", str(path), "-o", str(tmp_path / "x.png")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert done.returncode == 2 and not (tmp_path / "x.png").exists()
    assert done.stderr == (
        f"termshade: error: {path}:6: lights[1].color: -1 is out of range ([0, 1e30])\n"
    )


@pytest.mark.parametrize(
    "name, shading, exponent",
    [("utf16le_bom.toml", "flat", 40.0), ("mixed_cr.toml", "gouraud", 40.0)],
)
def test_utf16_and_cr_alone_scene_files(name, shading, exponent):
    data = ROOT / "tests" / "data" / name
    scene = read_scene_file(data)
    assert scene.settings.shading == shading and scene.material.exponent == exponent
    if name.startswith("utf16"):
        assert scene.model.source == str(data.parent / "utf16le_bom.obj")  # beside it
        assert len(termshade.load_scene(data).mesh.materials) == 2


@pytest.mark.parametrize(
    "data, line, message",
    [
        (b"\xff\xfe" + "[camera]\r\nfov = 500\r\n".encode("utf-16-le"), 2, "camera.fov: 500"),
        (b"\xef\xbb\xbf[camera]\rfov = 500\r", 2, "camera.fov: 500"),
        (b"# \xe9t\xe9\n[camera]\n", 1, "not UTF-8 text (TOML files are UTF-8)"),
        (b"[camera]\rfov = = 1\n", 2, "invalid TOML"),
    ],
)
def test_scene_file_encodings_and_line_ends_in_errors(tmp_path, data, line, message):
    path = tmp_path / "s.toml"
    path.write_bytes(data)
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert str(err.value).startswith(f"{path}:{line}: {message}"), str(err.value)


def test_rotate_unset_is_the_models_own_view():
    from types import SimpleNamespace

    import numpy as np

    from termshade.scene import DEFAULT_ROTATE, ModelSpec, model_rotate
    from termshade.transform import model_matrix, rotation_xyz

    assert Scene().model.rotate is None
    assert model_rotate(Scene().model) == (20.0, -15.0, 0.0)  # the teapot, spout in sight
    assert model_rotate(ModelSpec(source="cube")) == DEFAULT_ROTATE == (0.0, 30.0, 0.0)
    assert model_rotate(ModelSpec(source="./teapot")) == DEFAULT_ROTATE  # a file of that name
    # a scene file's rotate is used as it is, for the teapot too
    told = scene_from_dict({"model": {"rotate": [0, 30, 0]}})
    assert model_rotate(told.model) == (0.0, 30.0, 0.0)
    unit = SimpleNamespace(center=np.zeros(3), radius=1.0, unit=1.0)  # what M reads of a mesh
    m = model_matrix(Scene().model, unit)
    assert np.allclose(m[:3, :3], rotation_xyz((20.0, -15.0, 0.0)))
