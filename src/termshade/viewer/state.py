"""The viewer's state machine: pure functions of (state, key) and (state, dt).

Nothing here reads a clock or a terminal. :class:`ViewState` holds only
small values (no mesh), so two states compare equal exactly when they would
draw the same picture, and the main loop redraws only when the state changes
or something is animated.

Time: ``light_time`` is the animation time of the orbiting lights, in
seconds. It advances only through :func:`advance` and only while the light
orbits and the viewer is not paused, so pausing or stopping the light freezes
it; wall time never enters directly.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from termshade.classcache import dataclass
from termshade.scene import (
    Camera,
    Light,
    Mode,
    RenderSettings,
    Scene,
    ShadingModel,
    SpecularModel,
    vec3,
)
from termshade.transform import light_at

from .keys import Key, Mouse

ORBIT_STEP = 5.0
"""Degrees the camera turns per arrow key press."""
DRAG_DEG_PER_CELL = 2.0
"""Degrees the camera turns per cell of mouse drag (vertical: twice, as cells are tall)."""
ZOOM_STEP = 1.1
ZOOM_RANGE = (0.2, 5.0)
PITCH_LIMIT = 89.0
LIGHT_STEP = 10.0
"""Degrees the light moves per ``j``/``k`` press."""
GLYPH_ORDER = (
    "half",
    "quadrant",
    "sextant",
    "mosaic",
    "wedge",
    "octant",
    "ascii",
    "braille",
    "ramp",
)

HELP_LINES = (
    "termshade viewer keys",
    "",
    "w wire    c cull    f fill    s shade",
    "  (a dense mesh: a coarser lattice and the outline, status: drawn/edges)",
    "1 flat    2 Gouraud  3 Phong  b Phong/Blinn",
    "g glyphs: the next set the terminal shows (half, quadrant, sextant, ...)",
    "arrows, mouse drag  orbit the camera",
    "+ -  zoom           l  light orbit on/off",
    "j k  move the light   space  pause",
    "a d e  ambient, diffuse, specular term on/off",
    "v compare: shading, specular, terms, off   p explain the centre pixel",
    "o overlays (normals, light, depth, normal colours)",
    "r reset view, light and settings (keeps the glyphs)   h ? help   q Esc quit",
)


@dataclass(frozen=True)
class ViewState:
    """Everything the viewer can change.

    Attributes
    ----------
    mode, shading, specular_model : str
        As in :class:`~termshade.scene.RenderSettings`.
    glyphs : str
        Current glyph set, one of ``glyph_sets``.
    glyph_sets : tuple of str
        The sets ``g`` cycles through (only ``ascii`` and ``ramp`` without UTF-8).
    yaw, pitch : float
        Camera orbit, degrees, added to the scene's camera (about its target;
        a framed camera turns its viewing direction and stays framed).
    zoom : float
        Camera distance (perspective) or view height (orthographic) factor,
        relative to the framed view for a framed camera.
    light_time : float
        Animation time of orbiting lights, seconds.
    light_turn : float
        Degrees every light is turned about the y axis by hand (``j``/``k``).
    orbiting : bool
        The light's orbit runs (``l``).
    paused : bool
        Everything stands still (space).
    help : bool
        The key help is shown.
    quit : bool
        The viewer should end.
    drag : tuple of int, or None
        Cell where the current mouse drag was last seen.
    compare : str
        "" (one picture) or the panels of :func:`termshade.compare.panel_scenes`
        shown side by side: "shading", "specular" or "terms" (``v`` cycles).
    """

    mode: Mode = "shade"
    shading: ShadingModel = "phong"
    specular_model: SpecularModel = "phong"
    glyphs: str = "half"
    glyph_sets: tuple[str, ...] = GLYPH_ORDER
    yaw: float = 0.0
    pitch: float = 0.0
    zoom: float = 1.0
    light_time: float = 0.0
    light_turn: float = 0.0
    orbiting: bool = True
    paused: bool = False
    help: bool = False
    quit: bool = False
    drag: tuple[int, int] | None = None
    # issue 4 (teaching): the three terms, compare panels, explain panel, overlay
    ambient_on: bool = True
    diffuse_on: bool = True
    specular_on: bool = True
    compare: str = ""
    explain: bool = False
    show: str = ""


def initial_state(
    scene: Scene,
    glyphs: str,
    glyph_sets: tuple[str, ...],
    light_time: float = 0.0,
    compare: str = "",
) -> ViewState:
    """The state a viewer on ``scene`` starts in (``compare``: its panels, if any)."""
    rs = scene.settings
    return ViewState(
        mode=rs.mode,
        shading=rs.shading,
        specular_model=rs.specular_model,
        glyphs=glyphs,
        glyph_sets=glyph_sets,
        light_time=light_time,
        compare=compare,
    )


def reset(state: ViewState, start: ViewState) -> ViewState:
    """``r``: the start view and light, keeping the glyph set and help."""
    return replace(start, glyphs=state.glyphs, help=state.help)


_MODE_KEYS: dict[str, Mode] = {"w": "wire", "c": "cull", "f": "fill", "s": "shade"}
_SHADING_KEYS: dict[str, ShadingModel] = {"1": "flat", "2": "gouraud", "3": "phong"}
_TERM_KEYS = {"a": "ambient_on", "d": "diffuse_on", "e": "specular_on"}
SHOW_CYCLE = ("", "normals", "light", "depth", "normal-colors")
COMPARE_CYCLE = ("", "shading", "specular", "terms")


def _next_glyphs(state: ViewState) -> str:
    sets = state.glyph_sets
    i = sets.index(state.glyphs) if state.glyphs in sets else -1
    return sets[(i + 1) % len(sets)]


def _orbit(state: ViewState, dyaw: float, dpitch: float) -> ViewState:
    pitch = min(max(state.pitch + dpitch, -2 * PITCH_LIMIT), 2 * PITCH_LIMIT)
    return replace(state, yaw=(state.yaw + dyaw) % 360.0, pitch=pitch)


def _zoom(state: ViewState, factor: float) -> ViewState:
    lo, hi = ZOOM_RANGE
    return replace(state, zoom=min(max(state.zoom * factor, lo), hi))


def _mouse(state: ViewState, ev: Mouse) -> ViewState:
    if ev.kind == "press" and ev.button == 64:
        return _zoom(state, 1 / ZOOM_STEP)
    if ev.kind == "press" and ev.button == 65:
        return _zoom(state, ZOOM_STEP)
    if ev.kind == "release":
        return replace(state, drag=None)
    if ev.kind == "press" or state.drag is None:
        return replace(state, drag=(ev.x, ev.y))
    dx, dy = ev.x - state.drag[0], ev.y - state.drag[1]
    moved = _orbit(state, -dx * DRAG_DEG_PER_CELL, dy * 2 * DRAG_DEG_PER_CELL)
    return replace(moved, drag=(ev.x, ev.y))


def handle_key(state: ViewState, key: Key, start: ViewState | None = None) -> ViewState:
    """The state after ``key``.

    Parameters
    ----------
    state : ViewState
    key : str or Mouse
        See :mod:`termshade.viewer.keys`. Unknown keys change nothing.
    start : ViewState, optional
        What ``r`` resets to (default: a fresh state with this one's glyph
        sets, modes of the default scene).

    Returns
    -------
    ViewState
    """
    if isinstance(key, Mouse):
        return _mouse(state, key)
    if key in _MODE_KEYS:
        return replace(state, mode=_MODE_KEYS[key])
    if key in _SHADING_KEYS:
        return replace(state, shading=_SHADING_KEYS[key])
    if key == "b":
        return replace(
            state, specular_model="blinn" if state.specular_model == "phong" else "phong"
        )
    if key == "g":
        return replace(state, glyphs=_next_glyphs(state))
    arrows = {
        "LEFT": (ORBIT_STEP, 0.0),
        "RIGHT": (-ORBIT_STEP, 0.0),
        "UP": (0.0, ORBIT_STEP),
        "DOWN": (0.0, -ORBIT_STEP),
    }
    if key in arrows:
        return _orbit(state, *arrows[key])
    if key in ("+", "="):
        return _zoom(state, 1 / ZOOM_STEP)
    if key in ("-", "_"):
        return _zoom(state, ZOOM_STEP)
    if key == "l":
        return replace(state, orbiting=not state.orbiting)
    if key in ("j", "k"):
        step = -LIGHT_STEP if key == "j" else LIGHT_STEP
        return replace(state, light_turn=(state.light_turn + step) % 360.0)
    if key == " ":
        return replace(state, paused=not state.paused)
    if key == "r":
        base = start or ViewState(glyph_sets=state.glyph_sets)
        return reset(state, base)
    if key in ("h", "?"):
        return replace(state, help=not state.help)
    if key in _TERM_KEYS:
        flip: dict[str, Any] = {_TERM_KEYS[key]: not getattr(state, _TERM_KEYS[key])}
        return replace(state, **flip)
    if key == "v":
        i = COMPARE_CYCLE.index(state.compare) if state.compare in COMPARE_CYCLE else 0
        return replace(state, compare=COMPARE_CYCLE[(i + 1) % len(COMPARE_CYCLE)])
    if key == "p":
        return replace(state, explain=not state.explain)
    if key == "o":
        i = SHOW_CYCLE.index(state.show) if state.show in SHOW_CYCLE else 0
        return replace(state, show=SHOW_CYCLE[(i + 1) % len(SHOW_CYCLE)])
    if key in ("q", "ESC", "CTRL_C"):
        return replace(state, quit=True)
    return state


def animating(state: ViewState, scene: Scene) -> bool:
    """Whether frames change with time (an orbiting light that is not stopped)."""
    return (
        state.orbiting
        and not state.paused
        and any(light.orbit and light.orbit_period > 0 for light in scene.lights)
    )


def advance(state: ViewState, dt: float, scene: Scene) -> ViewState:
    """The state ``dt`` seconds later: the light's animation time moves on if it runs."""
    if dt <= 0 or not animating(state, scene):
        return state
    return replace(state, light_time=state.light_time + dt)


def _orbited(offset: np.ndarray, state: ViewState) -> np.ndarray:
    """``offset`` (eye minus target) turned by the state's yaw about the y axis
    and its pitch in elevation (kept within +-PITCH_LIMIT), same length."""
    dist = float(np.linalg.norm(offset)) or 1.0
    elev = math.degrees(math.asin(max(-1.0, min(1.0, offset[1] / dist))))
    azim = math.degrees(math.atan2(offset[0], offset[2]))
    elev = min(max(elev + state.pitch, -PITCH_LIMIT), PITCH_LIMIT)
    azim = math.radians(azim + state.yaw)
    e = math.radians(elev)
    return dist * np.array(
        [math.cos(e) * math.sin(azim), math.sin(e), math.cos(e) * math.cos(azim)]
    )


def _camera(cam: Camera, state: ViewState) -> Camera:
    """The scene's camera orbited and zoomed as ``state`` says.

    A framed camera (no position, the default) keeps being framed for every
    image: it looks along the orbited direction, its size set by the start
    direction (``fit``), and the zoom scales the framed distance or view
    height. A camera with a position orbits about its target.
    """
    if cam.position is None:
        start = cam.fit if cam.fit is not None else cam.direction
        direction = -_orbited(-np.asarray(cam.direction, np.float64), state)
        return replace(
            cam,
            direction=vec3(direction),
            up=(0.0, 1.0, 0.0),
            zoom=cam.zoom * state.zoom,
            fit=vec3(start),
        )
    target = np.asarray(cam.target, np.float64)
    offset = _orbited(np.asarray(cam.position, np.float64) - target, state)
    d = state.zoom if cam.projection == "perspective" else 1.0
    pos = target + d * offset
    height = cam.height * (state.zoom if cam.projection == "orthographic" else 1.0)
    return replace(cam, position=vec3(pos), up=(0.0, 1.0, 0.0), height=height)


def _turned(light: Light, degrees: float) -> Light:
    if not degrees:
        return light
    turn = replace(light, orbit=True, orbit_period=360.0)
    pos, direction = light_at(turn, degrees)
    return replace(light, position=vec3(pos), direction=vec3(direction))


def scene_for(scene: Scene, state: ViewState) -> Scene:
    """``scene`` as the viewer shows it in ``state`` (render with ``time=state.light_time``)."""
    rs: RenderSettings = replace(
        scene.settings,
        mode=state.mode,
        shading=state.shading,
        specular_model=state.specular_model,
        ambient_on=state.ambient_on,
        diffuse_on=state.diffuse_on,
        specular_on=state.specular_on,
    )
    lights = tuple(_turned(light, state.light_turn) for light in scene.lights)
    return replace(scene, settings=rs, camera=_camera(scene.camera, state), lights=lights)


def light_position(scene: Scene, state: ViewState) -> tuple[float, float, float] | None:
    """World position (point light) or direction (directional) of the first light."""
    if not scene.lights:
        return None
    light = _turned(scene.lights[0], state.light_turn)
    pos, direction = light_at(light, state.light_time)
    vec = pos if light.type == "point" else direction
    return (float(vec[0]), float(vec[1]), float(vec[2]))
