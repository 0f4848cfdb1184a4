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
        ("[lights]\ncolor = 1", None),  # a table where an array of tables is expected
        ("[[lights]]\ncolor = [1, 2]", "lights[0].color: expected 3 numbers"),
        ("[[lights]]\ncolor = 'red'", "lights[0].color: expected 3 numbers"),
        (
            "[[lights]]\ntype = 'spot'",
            "lights[0].type: expected one of point, directional, got 'spot'",
        ),
        (
            "[[lights]]\ntype = 'directional'\ndirection = [0, 0, 0]",
            "lights[0].direction: must not be zero",
        ),
        ("[camera]\nfov = 'wide'", "camera.fov: expected a number"),
        ("[camera]\nfov = 0", "camera.fov: 0 is out of range (0.0, 179.0]"),
        ("[camera]\nnear = 5.0\nfar = 1.0", "camera.near: 5.0 must be less than camera.far (1.0)"),
        (
            "[camera]\nzoom = 2",
            "camera.zoom: unknown key (known: projection, position, target, up, fov, height, near, far)",
        ),
        (
            "colour = 1",
            "colour: unknown key (known: ambient, camera, image, lights, material, model, settings)",
        ),
        ("[material]\nk = 0", "material.k: 0 is out of range (0.0, 1.0]"),
        ("[material]\ncolor = [1.5, 0, 0]", "material.color: 1.5 is out of range [0.0, 1.0]"),
        (
            "[settings]\nmode = 'solid'",
            "settings.mode: expected one of wire, cull, fill, shade, got 'solid'",
        ),
        ("[settings]\ncull = 1", "settings.cull: expected true or false"),
        ("[image]\nwidth = 1.5", "image.width: expected an integer"),
        ("[model]\nscale = -1", "model.scale: -1 is out of range (0.0, inf]"),
        ("[model]\ncrease_angle = 200", "model.crease_angle: 200 is out of range [0.0, 180.0]"),
    ],
)
def test_bad_values_name_the_key(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    if message is None:
        assert str(err.value).startswith(f"{path}: lights")
    else:
        assert str(err.value) == f"{path}: {message}"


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
    bad.write_bytes(b"\xff\xfe\x00garbage")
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
            "'render' and 'settings' both given; use only 'settings'",
        ),
        (
            "[material]\nspecular = 0.1\nspecular_coefficient = 0.2\n",
            "'material.specular' and 'material.specular_coefficient' both given; "
            "use only 'material.specular_coefficient'",
        ),
        (
            '[render]\nspecular = "blinn"\nspecular_model = "phong"\n',
            "'render.specular' and 'render.specular_model' both given; "
            "use only 'settings.specular_model'",
        ),
    ],
)
def test_an_old_and_a_new_name_together_are_an_error(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert str(err.value) == f"{path}: {message}"


def test_an_old_key_with_a_bad_value_is_named_as_written(tmp_path):
    path = write(tmp_path, '[render]\nspecular = "gouraud"\n')
    with pytest.raises(SceneError) as err:
        read_scene_file(path)
    assert (
        str(err.value)
        == f"{path}: render.specular: expected one of phong, blinn, none, got 'gouraud'"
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
