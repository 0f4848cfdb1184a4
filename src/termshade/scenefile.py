"""Scene files (TOML, docs/spec/scene.md): read, validate, and build a :class:`Scene`.

Every key is optional. An unknown key, a wrong type or a value out of range
raises :class:`SceneError` naming the key, e.g.
``scene.toml: lights[0].color: expected 3 numbers``.

Keys of older files (:data:`RENAMED_TABLES`, :data:`RENAMED_KEYS`) are still
read: each one gives a warning ``FILE:LINE: 'render' is deprecated; use
'settings'`` in :attr:`Scene.warnings`; an old and a new name of the same key
in one file is an error.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
import warnings
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from termshade.errors import SceneError
from termshade.scene import MODES, SHADINGS, SPECULAR_MODELS, Light, Scene

Check = Callable[[Any, str], Any]


def _number(lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False) -> Check:
    def check(value: Any, key: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise SceneError(f"{key}: expected a number")
        v = float(value)
        if not math.isfinite(v) or v < lo or v > hi or (lo_open and v == lo):
            bound = f"({lo}, {hi}]" if lo_open else f"[{lo}, {hi}]"
            raise SceneError(f"{key}: {value} is out of range {bound}")
        return v

    return check


def _integer(lo: int, hi: int) -> Check:
    def check(value: Any, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise SceneError(f"{key}: expected an integer")
        if not lo <= value <= hi:
            raise SceneError(f"{key}: {value} is out of range [{lo}, {hi}]")
        return value

    return check


def _vec3(lo: float = -math.inf, hi: float = math.inf, *, scalar: bool = False) -> Check:
    one = _number(lo, hi)

    def check(value: Any, key: str) -> tuple[float, float, float]:
        if scalar and isinstance(value, (int, float)) and not isinstance(value, bool):
            v = one(value, key)
            return (v, v, v)
        if (
            not isinstance(value, list)
            or len(value) != 3
            or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in value)
        ):
            raise SceneError(f"{key}: expected 3 numbers")
        return tuple(one(x, key) for x in value)

    return check


def _boolean(value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise SceneError(f"{key}: expected true or false")
    return value


def _string(value: Any, key: str) -> str:
    if not isinstance(value, str) or not value:
        raise SceneError(f"{key}: expected a non-empty string")
    return value


def _choice(*options: str) -> Check:
    def check(value: Any, key: str) -> str:
        if value not in options:
            raise SceneError(f"{key}: expected one of {', '.join(options)}, got {value!r}")
        return value

    return check


_COLOR = _vec3(0.0, math.inf, scalar=True)

SCHEMA: dict[str, dict[str, Check]] = {
    "image": {"width": _integer(0, 16384), "height": _integer(0, 16384)},
    "model": {
        "source": _string,
        "normalize": _boolean,
        "scale": _number(0.0, lo_open=True),
        "rotate": _vec3(),
        "translate": _vec3(),
        "crease_angle": _number(0.0, 180.0),
        "sides": _integer(3, 4096),
    },
    "camera": {
        "projection": _choice("perspective", "orthographic"),
        "position": _vec3(),
        "target": _vec3(),
        "up": _vec3(),
        "fov": _number(0.0, 179.0, lo_open=True),
        "height": _number(0.0, lo_open=True),
        "near": _number(0.0, lo_open=True),
        "far": _number(0.0, lo_open=True),
    },
    "lights": {
        "type": _choice("point", "directional"),
        "position": _vec3(),
        "direction": _vec3(),
        "color": _COLOR,
        "orbit": _boolean,
        "orbit_period": _number(0.0, lo_open=True),
    },
    "material": {
        "color": _vec3(0.0, 1.0, scalar=True),
        "k": _number(0.0, 1.0, lo_open=True),
        "specular_coefficient": _number(0.0, 1.0),
        "exponent": _number(0.0, 1e6),
    },
    "settings": {
        "mode": _choice(*MODES),
        "shading": _choice(*SHADINGS),
        "specular_model": _choice(*SPECULAR_MODELS),
        "cull": _boolean,
        "background": _COLOR,
    },
}

#: Old table names still read: old -> new.
RENAMED_TABLES = {"render": "settings"}
#: Old keys still read, by the table name they were written in: old -> new key.
RENAMED_KEYS = {
    "material": {"specular": "specular_coefficient"},
    "render": {"specular": "specular_model"},
}

#: An old name and its new one, as dotted keys: ("render.specular", "settings.specular_model").
Renamed = tuple[str, str]


def _both(old: str, new: str, use: str | None = None) -> SceneError:
    return SceneError(f"'{old}' and '{new}' both given; use only '{use or new}'")


def _table(
    data: Any, name: str, schema: dict[str, Check], renamed: list[Renamed] | None = None
) -> dict[str, Any]:
    """Check the table ``name``; old keys (:data:`RENAMED_KEYS`) are appended to ``renamed``."""
    if not isinstance(data, dict):
        raise SceneError(f"{name}: expected a table")
    old_keys = RENAMED_KEYS.get(name, {}) if renamed is not None else {}
    out = {}
    for key, value in data.items():
        new = old_keys.get(key)
        if new is not None and renamed is not None:
            new_name = f"{RENAMED_TABLES.get(name, name)}.{new}"
            if new in data:
                raise _both(f"{name}.{key}", f"{name}.{new}", new_name)
            renamed.append((f"{name}.{key}", new_name))
            out[new] = schema[new](value, f"{name}.{key}")
            continue
        if key not in schema:
            known = ", ".join(schema)
            raise SceneError(f"{name}.{key}: unknown key (known: {known})")
        out[key] = schema[key](value, f"{name}.{key}")
    return out


def scene_from_dict(
    data: dict[str, Any], base: Scene = Scene(), *, renamed: list[Renamed] | None = None
) -> Scene:
    """Validate a parsed scene table and apply it over ``base`` (mesh not loaded).

    Old names (:data:`RENAMED_TABLES`, :data:`RENAMED_KEYS`) are read as their
    new ones; each is appended to ``renamed`` as (old, new), or, without a
    ``renamed`` list, is a DeprecationWarning. An old name and its new one
    both given raise :class:`SceneError`.
    """
    if renamed is None:
        found: list[Renamed] = []
        scene = scene_from_dict(data, base, renamed=found)
        for old, new in found:
            warnings.warn(
                f"scene key '{old}' is deprecated; use '{new}'", DeprecationWarning, stacklevel=2
            )
        return scene
    top = {"ambient", *SCHEMA}
    for key in data:
        if key not in top and key not in RENAMED_TABLES:
            raise SceneError(f"{key}: unknown key (known: {', '.join(sorted(top))})")
    settings = "settings"
    for old, new in RENAMED_TABLES.items():
        if old in data:
            if new in data:
                raise _both(old, new)
            renamed.append((old, new))
            settings = old
    scene = base
    if "ambient" in data:
        scene = replace(scene, ambient=_COLOR(data["ambient"], "ambient"))
    image = _table(data.get("image", {}), "image", SCHEMA["image"])
    scene = replace(
        scene, width=image.get("width", scene.width), height=image.get("height", scene.height)
    )
    scene = replace(
        scene, model=replace(scene.model, **_table(data.get("model", {}), "model", SCHEMA["model"]))
    )
    camera = _table(data.get("camera", {}), "camera", SCHEMA["camera"])
    if "position" not in camera and scene.camera.position is None:
        # without a position the camera is framed: it chooses these itself
        for key in ("target", "height"):
            if key in camera:
                raise SceneError(
                    f"camera.{key}: needs camera.position (without one the "
                    "camera frames the model itself)"
                )
    cam = replace(scene.camera, **camera)
    if cam.near >= cam.far:
        raise SceneError(f"camera.near: {cam.near} must be less than camera.far ({cam.far})")
    scene = replace(scene, camera=cam)
    if "lights" in data:
        lights = data["lights"]
        if not isinstance(lights, list) or not lights:
            raise SceneError("lights: expected one or more [[lights]] tables")
        scene = replace(
            scene,
            lights=tuple(
                Light(**_table(t, f"lights[{i}]", SCHEMA["lights"])) for i, t in enumerate(lights)
            ),
        )
    for i, light in enumerate(scene.lights):
        if light.type == "directional" and not any(light.direction):
            raise SceneError(f"lights[{i}].direction: must not be zero")
    scene = replace(
        scene,
        material=replace(
            scene.material,
            **_table(data.get("material", {}), "material", SCHEMA["material"], renamed),
        ),
    )
    scene = replace(
        scene,
        settings=replace(
            scene.settings, **_table(data.get(settings, {}), settings, SCHEMA["settings"], renamed)
        ),
    )
    return scene


def key_line(text: str, dotted: str) -> int | None:
    """The 1-based line of ``text`` (TOML) where ``dotted`` is written, or None.

    ``dotted`` is a table (``render``) or a key in one (``render.specular``),
    written as a ``[table]`` header and ``key =`` line under it, as a dotted
    key (``render.specular =``) or in an inline table (``render = {specular = ...}``).
    """
    table, _, key = dotted.partition(".")
    t, k = re.escape(table), re.escape(key)
    current = None  # the table the lines are in; None: the top level
    for number, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        header = re.match(r"\[\[?\s*([^\]\s]+)\s*\]", s)
        if header:
            current = header.group(1)
            if not key and current == table:
                return number
        elif not key:
            if current is None and re.match(rf"{t}\s*[.=]", s):
                return number
        elif (
            current == table
            and re.match(rf"{k}\s*=", s)
            or current is None
            and re.match(rf"{t}\s*(\.\s*{k}\s*=|=.*[{{,]\s*{k}\s*=)", s)
        ):
            return number
    return None


def read_scene_file(path: str | os.PathLike[str]) -> Scene:
    """Parse and validate a TOML scene file (the mesh is not loaded yet).

    Errors name the file: ``scene.toml: camera.fov: expected a number``, and
    TOML syntax errors give the line.
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise SceneError("no such file", p) from None
    except IsADirectoryError:
        raise SceneError("is a directory, not a scene file", p) from None
    except OSError as exc:
        raise SceneError(exc.strerror or "cannot read", p) from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise SceneError("not a text file", p) from None
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        line = None
        if "(at line " in msg:
            line = int(msg.split("(at line ")[1].split(",")[0])
            msg = msg.split(" (at line ")[0]
        raise SceneError(f"invalid TOML: {msg[:1].lower() + msg[1:]}", p, line) from None
    renamed: list[Renamed] = []
    try:
        scene = scene_from_dict(data, renamed=renamed)
    except SceneError as exc:
        raise SceneError(exc.message, p) from None
    if renamed:
        text = raw.decode("utf-8")
        found = sorted(((key_line(text, old) or 0), old, new) for old, new in renamed)
        scene = replace(
            scene,
            warnings=tuple(
                SceneError(
                    f"'{old}' is deprecated; use '{new}'", p, line or None
                ).location_message()
                for line, old, new in found
            ),
        )
    source = Path(scene.model.source)
    if not source.is_absolute() and (p.parent / source).is_file():
        # a mesh path in a scene file is relative to the scene file
        scene = replace(scene, model=replace(scene.model, source=str(p.parent / source)))
    return scene
