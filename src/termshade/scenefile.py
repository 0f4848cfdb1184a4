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
import warnings
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from termshade.classcache import dataclass
from termshade.errors import SceneError, bound_text
from termshade.scene import MODES, SHADINGS, SPECULAR_MODELS, Light, Scene

if TYPE_CHECKING:
    from pathlib import Path

Check = Callable[[Any, str], Any]


@dataclass(frozen=True)
class Bounds:
    """The range of a numeric key: ``lo <= v <= hi`` (``lo < v`` with ``lo_open``), finite.

    Every numeric check in :data:`SCHEMA` has one (``check.bounds``), so the range can be
    listed, documented and tested from the table itself.
    """

    integer: bool
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False

    def __contains__(self, v: float) -> bool:
        return math.isfinite(v) and (v > self.lo if self.lo_open else v >= self.lo) and v <= self.hi

    def text(self) -> str:
        """The range as the errors say it: ``[0, 180]``, ``(0, 179]``, ``[-1e300, 1e300]``."""
        return f"{'(' if self.lo_open else '['}{bound_text(self.lo)}, {bound_text(self.hi)}]"


def _out_of_range(value: Any, key: str, bounds: Bounds) -> SceneError:
    if isinstance(value, float) and not math.isfinite(value):
        return _error(key, f"{value} is not a finite number")
    return _error(key, f"{value} is out of range ({bounds.text()})")


def _error(key: str, what: str) -> SceneError:
    """``SceneError("KEY: what")`` that knows its key (its line is found from it)."""
    err = SceneError(f"{key}: {what}")
    err.key = key
    return err


class _Number:
    """A number in :attr:`bounds` (float)."""

    def __init__(self, bounds: Bounds) -> None:
        self.bounds = bounds

    def __call__(self, value: Any, key: str) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise _error(key, "expected an integer" if self.bounds.integer else "expected a number")
        if self.bounds.integer and not isinstance(value, int):
            raise _error(key, "expected an integer")
        if float(value) not in self.bounds:
            raise _out_of_range(value, key, self.bounds)
        return value if self.bounds.integer else float(value)


class _Vec3(_Number):
    """Three numbers in :attr:`bounds`; with ``scalar``, one number stands for all three."""

    def __init__(self, bounds: Bounds, scalar: bool) -> None:
        super().__init__(bounds)
        self.scalar = scalar

    def __call__(self, value: Any, key: str) -> tuple[float, float, float]:
        one = super().__call__
        if self.scalar and isinstance(value, (int, float)) and not isinstance(value, bool):
            v = one(value, key)
            return (v, v, v)
        if (
            not isinstance(value, list)
            or len(value) != 3
            or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in value)
        ):
            raise _error(key, "expected 3 numbers")
        return (one(value[0], key), one(value[1], key), one(value[2], key))


def _number(lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False) -> Check:
    return _Number(Bounds(False, lo, hi, lo_open))


def _integer(lo: int, hi: int) -> Check:
    return _Number(Bounds(True, lo, hi))


def _vec3(lo: float = -math.inf, hi: float = math.inf, *, scalar: bool = False) -> Check:
    return _Vec3(Bounds(False, lo, hi), scalar)


def _boolean(value: Any, key: str) -> bool:
    if not isinstance(value, bool):
        raise _error(key, "expected true or false")
    return value


def _string(value: Any, key: str) -> str:
    if not isinstance(value, str) or not value:
        raise _error(key, "expected a non-empty string")
    return value


class _Choice:
    """One of :attr:`options`."""

    def __init__(self, *options: str) -> None:
        self.options = options

    def __call__(self, value: Any, key: str) -> str:
        if value not in self.options:
            raise _error(key, f"expected one of {', '.join(self.options)}, got {value!r}")
        return value


_choice = _Choice

#: Largest magnitude of a coordinate, an angle or a direction's component (the pipeline
#: is tested up to here: differences and norms of such numbers stay finite).
MAX_COORD = 1e300
#: Largest colour channel of a light, the ambient light and the background: the products
#: of the illumination equation stay finite in the float32 frame (3.4e38).
MAX_INTENSITY = 1e30

_VECTOR = _vec3(-MAX_COORD, MAX_COORD)
_COLOR = _vec3(0.0, MAX_INTENSITY, scalar=True)

#: The keys outside any table.
TOP_LEVEL: dict[str, Check] = {"ambient": _COLOR}

SCHEMA: dict[str, dict[str, Check]] = {
    "image": {"width": _integer(0, 16384), "height": _integer(0, 16384)},
    "model": {
        "source": _string,
        "normalize": _boolean,
        "scale": _number(0.0, MAX_COORD, lo_open=True),
        "rotate": _VECTOR,
        "translate": _VECTOR,
        "crease_angle": _number(0.0, 180.0),
        "sides": _integer(3, 4096),
    },
    "camera": {
        "projection": _choice("perspective", "orthographic"),
        "position": _VECTOR,
        "target": _VECTOR,
        "up": _VECTOR,
        "fov": _number(0.0, 179.0, lo_open=True),
        "height": _number(0.0, MAX_COORD, lo_open=True),
        "near": _number(0.0, MAX_COORD, lo_open=True),
        "far": _number(0.0, MAX_COORD, lo_open=True),
    },
    "lights": {
        "type": _choice("point", "directional"),
        "position": _VECTOR,
        "direction": _VECTOR,
        "color": _COLOR,
        "orbit": _boolean,
        "orbit_period": _number(0.0, MAX_COORD, lo_open=True),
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
    err = SceneError(f"'{old}' and '{new}' both given; use only '{use or new}'")
    err.key = old
    return err


def _table(
    data: Any, name: str, schema: dict[str, Check], renamed: list[Renamed] | None = None
) -> dict[str, Any]:
    """Check the table ``name``; old keys (:data:`RENAMED_KEYS`) are appended to ``renamed``."""
    if not isinstance(data, dict):
        raise _error(name, "expected a table")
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
            raise _error(f"{name}.{key}", f"unknown key (known: {known})")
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
    top = {*TOP_LEVEL, *SCHEMA}
    for key in data:
        if key not in top and key not in RENAMED_TABLES:
            raise _error(key, f"unknown key (known: {', '.join(sorted(top))})")
    settings = "settings"
    for old, new in RENAMED_TABLES.items():
        if old in data:
            if new in data:
                raise _both(old, new)
            renamed.append((old, new))
            settings = old
    scene = base
    if "ambient" in data:
        scene = replace(scene, ambient=TOP_LEVEL["ambient"](data["ambient"], "ambient"))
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
                raise _error(
                    f"camera.{key}",
                    "needs camera.position (without one the camera frames the model itself)",
                )
    cam = replace(scene.camera, **camera)
    if cam.position is not None:  # the camera's own rules, named by key (and so by line)
        from termshade.camera import look_at

        try:
            look_at(cam.position, cam.target, cam.up)
        except SceneError as exc:
            key, _, what = exc.message.partition(": ")
            raise _error(key, what) from None
    if cam.near >= cam.far:
        raise _error("camera.near", f"{cam.near} must be less than camera.far ({cam.far})")
    scene = replace(scene, camera=cam)
    if "lights" in data:
        lights = data["lights"]
        if not isinstance(lights, list) or not lights:
            raise _error("lights", "expected one or more [[lights]] tables")
        scene = replace(
            scene,
            lights=tuple(
                Light(**_table(t, f"lights[{i}]", SCHEMA["lights"])) for i, t in enumerate(lights)
            ),
        )
    for i, light in enumerate(scene.lights):
        if light.type == "directional" and not any(light.direction):
            raise _error(f"lights[{i}].direction", "must not be zero")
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
    key (``render.specular =``) or in an inline table (``render = {specular = ...}``);
    ``lights[1].color`` is the key under the second ``[[lights]]`` header (in an inline
    array of tables, the line of ``lights =``). Lines end in LF (CR LF, a CR alone
    made LF by :func:`scene_text`), as TOML counts them.
    """
    table, _, key = dotted.partition(".")
    item = re.fullmatch(r"(\w+)\[(\d+)\]", table)
    if item:
        table, index = item.group(1), int(item.group(2))
    t, k = re.escape(table), re.escape(key)
    current = None  # the table the lines are in; None: the top level
    seen = -1  # [[table]] headers of ``table`` so far
    for number, line in enumerate(text.split("\n"), 1):
        s = line.strip()
        header = re.match(r"\[(\[?)\s*([^\]\s]+)\s*\]", s)
        if header:
            current = header.group(2)
            if current == table and header.group(1):
                seen += 1
            if current == table and (item is None or seen == index):
                if not key:
                    return number
            elif item is not None and current == table:
                current = None if seen < index else f"{table}[{seen}]"
        elif current is None and re.match(rf"{t}\s*[.=]", s):
            if not key or item is not None:
                return number
            if re.match(rf"{t}\s*(\.\s*{k}\s*=|=.*[{{,]\s*{k}\s*=)", s):
                return number
        elif key and current == table and re.match(rf"{k}\s*=", s):
            return number
    return None


#: Largest scene file, bytes.
SCENE_LIMIT = 1 << 24


def _scene_bytes(p: Path) -> bytes:
    """The bytes of the scene file ``p``: a regular file or a named pipe (read as a
    stream); a device is refused, as is a file of more than :data:`SCENE_LIMIT` bytes."""
    from termshade.io.stream import read_pipe, refuse_device, stat_kind

    kind = stat_kind(p)
    if kind == "a named pipe":
        return read_pipe(p, SCENE_LIMIT, error=SceneError)
    if kind is not None:
        raise refuse_device(p, kind, SceneError)
    try:
        with open(p, "rb") as f:
            raw = f.read(SCENE_LIMIT + 1)
    except FileNotFoundError:
        raise SceneError("no such file", p) from None
    except IsADirectoryError:
        raise SceneError("is a directory, not a scene file", p) from None
    except OSError as exc:
        raise SceneError(exc.strerror or "cannot read", p) from None
    if len(raw) > SCENE_LIMIT:
        raise SceneError(f"a scene file may have at most {SCENE_LIMIT:,} bytes", p)
    return raw


def scene_text(raw: bytes, p: Path) -> str:
    """A scene file's text as TOML reads it: UTF-8 (a byte order mark skipped), or UTF-16
    or UTF-32 with a byte order mark; a CR alone ends a line, as in mesh files (TOML
    itself takes LF and CR LF); NUL or other control bytes are "not a text file"."""
    from termshade.io.text import BOM, binary_offset, line_feeds, line_of, to_utf8

    data = line_feeds(to_utf8(raw).removeprefix(BOM))
    at = binary_offset(data)
    if at >= 0:
        raise SceneError("not a text file", p, line_of(data, at))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(
            "not UTF-8 text (TOML files are UTF-8)", p, line_of(data, exc.start)
        ) from None


def line_in_file(path: str | os.PathLike[str], dotted: str) -> int | None:
    """:func:`key_line` of ``dotted`` in the scene file ``path`` as :func:`read_scene_file`
    reads it; None also when the file cannot be read again (for an error found later,
    such as a ``model.source`` that names no file)."""
    from pathlib import Path  # a scene file only: a start without one needs no pathlib

    p = Path(path)
    try:
        return key_line(scene_text(_scene_bytes(p), p), dotted)
    except SceneError:
        return None


def read_scene_file(path: str | os.PathLike[str]) -> Scene:
    """Parse and validate a TOML scene file (the mesh is not loaded yet).

    Errors name the file: ``scene.toml: camera.fov: expected a number``, and
    TOML syntax errors give the line.
    """
    from pathlib import Path  # a scene file only: a start without one needs no pathlib

    p = Path(path)
    text = scene_text(_scene_bytes(p), p)
    import tomllib  # here: a start without a scene file does not import it

    try:
        data = tomllib.loads(text)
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
        line = key_line(text, exc.key) if exc.key else None
        raise SceneError(exc.message, p, line) from None
    if renamed:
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
