"""Scene files (TOML, docs/spec/scene.md): read, validate, and build a :class:`Scene`.

Every key is optional. An unknown key, a wrong type or a value out of range
raises :class:`SceneError` naming the key, e.g.
``scene.toml: lights[0].color: expected 3 numbers``.
"""

from __future__ import annotations

import math
import os
import tomllib
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

from termshade.errors import SceneError
from termshade.scene import MODES, SHADINGS, SPECULARS, Light, Scene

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
        if not isinstance(value, list) or len(value) != 3 or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) for x in value):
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
    "model": {"source": _string, "normalize": _boolean, "scale": _number(0.0, lo_open=True),
              "rotate": _vec3(), "translate": _vec3(), "crease_angle": _number(0.0, 180.0),
              "sides": _integer(3, 4096)},
    "camera": {"projection": _choice("perspective", "orthographic"), "position": _vec3(),
               "target": _vec3(), "up": _vec3(), "fov": _number(0.0, 179.0, lo_open=True),
               "height": _number(0.0, lo_open=True), "near": _number(0.0, lo_open=True),
               "far": _number(0.0, lo_open=True)},
    "lights": {"type": _choice("point", "directional"), "position": _vec3(),
               "direction": _vec3(), "color": _COLOR, "orbit": _boolean,
               "orbit_period": _number(0.0, lo_open=True)},
    "material": {"color": _vec3(0.0, 1.0, scalar=True), "k": _number(0.0, 1.0, lo_open=True),
                 "specular": _number(0.0, 1.0), "exponent": _number(0.0, 1e6)},
    "render": {"mode": _choice(*MODES), "shading": _choice(*SHADINGS),
               "specular": _choice(*SPECULARS), "cull": _boolean, "background": _COLOR},
}


def _table(data: Any, name: str, schema: dict[str, Check]) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise SceneError(f"{name}: expected a table")
    out = {}
    for key, value in data.items():
        if key not in schema:
            known = ", ".join(schema)
            raise SceneError(f"{name}.{key}: unknown key (known: {known})")
        out[key] = schema[key](value, f"{name}.{key}")
    return out


def scene_from_dict(data: dict[str, Any], base: Scene = Scene()) -> Scene:
    """Validate a parsed scene table and apply it over ``base`` (mesh not loaded)."""
    top = {"ambient", *SCHEMA}
    for key in data:
        if key not in top:
            raise SceneError(f"{key}: unknown key (known: {', '.join(sorted(top))})")
    scene = base
    if "ambient" in data:
        scene = replace(scene, ambient=_COLOR(data["ambient"], "ambient"))
    image = _table(data.get("image", {}), "image", SCHEMA["image"])
    scene = replace(scene, width=image.get("width", scene.width),
                    height=image.get("height", scene.height))
    scene = replace(scene, model=replace(scene.model, **_table(data.get("model", {}), "model",
                                                               SCHEMA["model"])))
    camera = _table(data.get("camera", {}), "camera", SCHEMA["camera"])
    if "position" not in camera and scene.camera.position is None:
        # without a position the camera is framed: it chooses these itself
        for key in ("target", "height"):
            if key in camera:
                raise SceneError(f"camera.{key}: needs camera.position (without one the "
                                 "camera frames the model itself)")
    cam = replace(scene.camera, **camera)
    if cam.near >= cam.far:
        raise SceneError(f"camera.near: {cam.near} must be less than camera.far ({cam.far})")
    scene = replace(scene, camera=cam)
    if "lights" in data:
        lights = data["lights"]
        if not isinstance(lights, list) or not lights:
            raise SceneError("lights: expected one or more [[lights]] tables")
        scene = replace(scene, lights=tuple(
            Light(**_table(t, f"lights[{i}]", SCHEMA["lights"])) for i, t in enumerate(lights)))
    for i, light in enumerate(scene.lights):
        if light.type == "directional" and not any(light.direction):
            raise SceneError(f"lights[{i}].direction: must not be zero")
    scene = replace(scene, material=replace(scene.material, **_table(
        data.get("material", {}), "material", SCHEMA["material"])))
    scene = replace(scene, render=replace(scene.render, **_table(
        data.get("render", {}), "render", SCHEMA["render"])))
    return scene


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
    try:
        scene = scene_from_dict(data)
    except SceneError as exc:
        raise SceneError(exc.message, p) from None
    source = Path(scene.model.source)
    if not source.is_absolute() and (p.parent / source).is_file():
        # a mesh path in a scene file is relative to the scene file
        scene = replace(scene, model=replace(scene.model, source=str(p.parent / source)))
    return scene

