"""Shading models side by side: ``termshade compare [MODEL] [--what ...] [-o compare.png]``.

Every panel is rendered by :func:`termshade.render` from the same scene
(same camera, same light at the same time) with one setting changed:

- ``shading`` (default): flat | Gouraud | Phong;
- ``specular``: Phong's r.v | Blinn's n.h, at the same exponent (Phong shading);
- ``terms``: ambient | diffuse | specular | their sum (the current shading).

A panel is exactly the image ``render`` gives for its scene (the tests cut
the panels out of the composite and compare). In the PNG the panels stand
side by side, :data:`GAP` pixels apart, under a :data:`LABEL_HEIGHT`-pixel
strip with each panel's label; :func:`panel_boxes` says where each is.

On the terminal the panels share the screen, in one band or two (two when that
draws the pictures larger: a wide model, the four ``terms``), each labelled on the
row above it (:func:`panel_layout`, :func:`compare_cells`); ``termshade compare``
there is the viewer in its compare mode (``ViewState.compare``), the light orbiting in
all panels at once. When standard output is not a terminal one frame is printed.

The built-in ``prism`` (the lecture's cylinder) gets a teaching default when
the user sets no light and no exponent (:func:`teaching_defaults`): one point
light at the camera's height, exponent 40, so that the flat facets show
Mach bands, the Gouraud highlight jumps from vertex to vertex as the light
orbits, and the Phong highlight moves smoothly.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from termshade.output.cells import Cells
from termshade.output.files import png_bytes
from termshade.output.present import Target, fitted_rows, render_for, rgba8, to_cells
from termshade.pipeline import Frame
from termshade.scene import Light, Scene, ShadingModel, SpecularModel

WHATS = ("shading", "specular", "terms")
EXPONENT = 40.0
GAP = 4
LABEL_HEIGHT = 16
GAP_COLOR = (48, 48, 48, 255)
LABEL_BG = (24, 24, 24, 255)
LABEL_FG = (230, 230, 230, 255)


def panel_scenes(scene: Scene, what: str = "shading") -> list[tuple[str, Scene]]:
    """(label, scene) of each panel: ``scene`` with one setting changed."""
    rs = replace(scene.settings, mode="shade")
    if what == "shading":
        shadings: list[tuple[str, ShadingModel]] = [
            ("flat", "flat"),
            ("Gouraud", "gouraud"),
            ("Phong", "phong"),
        ]
        return [
            (label, replace(scene, settings=replace(rs, shading=key))) for label, key in shadings
        ]
    if what == "specular":
        f = scene.material.exponent
        base = replace(rs, shading="phong", specular_on=True)
        models: list[tuple[str, SpecularModel]] = [("Phong r.v", "phong"), ("Blinn n.h", "blinn")]
        return [
            (f"{name}, f={f:g}", replace(scene, settings=replace(base, specular_model=model)))
            for name, model in models
        ]
    if what == "terms":
        spec = rs.specular_model if rs.specular_model != "none" else "phong"
        base = replace(rs, specular_model=spec)
        on: dict[str, Any] = dict(ambient_on=True, diffuse_on=True, specular_on=True)
        panels = [
            ("ambient", dict(on, diffuse_on=False, specular_on=False)),
            ("diffuse", dict(on, ambient_on=False, specular_on=False)),
            ("specular", dict(on, ambient_on=False, diffuse_on=False)),
            ("sum", on),
        ]
        return [(label, replace(scene, settings=replace(base, **flags))) for label, flags in panels]
    raise ValueError(f"unknown comparison {what!r}; expected one of {WHATS}")


def teaching_defaults(scene: Scene) -> Scene:
    """The prism's compare scene: a point light at eye height, orbiting, exponent 40.

    Applied by the CLI only to the built-in ``prism`` and only when no light,
    exponent or scene file was given.
    """
    light = Light(type="directional", direction=(0.0, 0.0, -1.0), orbit=True, orbit_period=8.0)
    material = replace(scene.material, exponent=EXPONENT, specular_coefficient=0.6)
    camera = replace(scene.camera, projection="orthographic")
    return replace(scene, lights=(light,), material=material, camera=camera)


def compare_frames(
    scene: Scene, what: str, width: int, height: int, *, time: float = 0.0
) -> list[tuple[str, Frame]]:
    """(label, frame) of each panel, each ``width`` x ``height`` pixels."""
    target = Target(kind="png", width=width, height=height)
    return [(label, render_for(s, target, time)) for label, s in panel_scenes(scene, what)]


def panel_boxes(
    n: int, width: int, height: int, gap: int = GAP, label_height: int = LABEL_HEIGHT
) -> list[tuple[int, int, int, int]]:
    """(x0, y0, x1, y1) of each panel's pixels in the composite (x1, y1 exclusive)."""
    return [
        (i * (width + gap), label_height, i * (width + gap) + width, label_height + height)
        for i in range(n)
    ]


def composite(
    panels: list[tuple[str, Frame]], gap: int = GAP, label_height: int = LABEL_HEIGHT
) -> np.ndarray:
    """The panels side by side with their labels, (H, W, 4) uint8 RGBA.

    Each panel's RGB is :func:`termshade.output.present.rgba8` of its frame,
    unchanged: ``round(255 * clamp(I))``, the background colour where no face is,
    alpha = coverage, as every PNG termshade writes; the labels and gaps are opaque.
    """
    from PIL import Image, ImageDraw

    w, h = panels[0][1].width, panels[0][1].height
    boxes = panel_boxes(len(panels), w, h, gap, label_height)
    total_w = boxes[-1][2]
    out = np.empty((label_height + h, total_w, 4), np.uint8)
    out[:] = GAP_COLOR
    out[:label_height] = LABEL_BG
    strip = Image.fromarray(np.ascontiguousarray(out[:label_height]), "RGBA")
    draw = ImageDraw.Draw(strip)
    for (label, _), (x0, _, x1, _) in zip(panels, boxes, strict=True):
        tw = draw.textlength(label)
        draw.text(
            (x0 + max((x1 - x0 - tw) / 2, 0), max((label_height - 11) // 2, 0)),
            label,
            fill=LABEL_FG,
        )
    out[:label_height] = np.asarray(strip)
    for (_, frame), (x0, y0, x1, y1) in zip(panels, boxes, strict=True):
        out[y0:y1, x0:x1] = rgba8(frame.color, frame.mask)
    return out


def compare_png(scene: Scene, what: str, width: int, height: int, *, time: float = 0.0) -> bytes:
    """The composite as PNG bytes; ``width`` x ``height`` is the size of one panel."""
    return png_bytes(composite(compare_frames(scene, what, width, height, time=time)))


# --- terminal -----------------------------------------------------------------------


def _put(cells: Cells, row: int, col: int, text: str, width: int) -> None:
    text = text[: max(width, 0)]
    for k, ch in enumerate(text):
        cells.chars[row, col + k] = ord(ch)
        cells.has_fg[row, col + k] = False
        cells.has_bg[row, col + k] = False


def panel_grid(n: int, cols: int, rows: int, bands: int = 1) -> tuple[int, int]:
    """(columns, rows) of each of ``n`` panels on a screen of ``cols`` x ``rows``
    cells at most, in ``bands`` bands of ``ceil(n / bands)`` panels: a row for the
    labels above each band, one blank column between panels."""
    across = -(-n // bands)
    return max((cols - (across - 1)) // across, 1), max(rows // bands - 1, 1)


class PanelLayout(NamedTuple):
    """Where the panels go on the screen: each ``cols`` x ``rows`` cells, ``across``
    to a band, one blank column between them; band ``b``'s labels on row ``top + b *
    (rows + 1)``, its pictures on the rows below."""

    cols: int
    rows: int
    across: int
    top: int
    bands: int

    def place(self, i: int) -> tuple[int, int]:
        """(label row, first column) of panel ``i``."""
        band, k = divmod(i, self.across)
        return self.top + band * (self.rows + 1), k * (self.cols + 1)

    @property
    def height(self) -> int:
        """Rows of the labels and pictures together."""
        return self.bands * (self.rows + 1)


def panel_layout(scene: Scene, what: str, target: Target) -> PanelLayout:
    """The panels on ``target``'s cells (:class:`PanelLayout`): in one band, or in two
    when that draws the framed pictures larger; as many rows as the framed picture needs
    (:func:`~termshade.output.present.fitted_rows`, at most :func:`panel_grid`'s), the
    block centred in the screen's height (from its top row when it fills the screen)."""
    scenes = panel_scenes(scene, what)
    n = len(scenes)
    best: tuple[float, int, int, int] | None = None
    for bands in (1, 2) if n > 1 else (1,):
        pcols, prow = panel_grid(n, target.cols, target.rows, bands)
        size, need = _picture_fit(scenes[0][1], replace(target, cols=pcols, rows=prow, shows=()))
        if best is None or size > best[0] * 1.05:  # two bands only when clearly larger
            best = (size, bands, pcols, need)
    _, bands, pcols, need = best  # type: ignore[misc]
    top = max((target.rows - bands * (need + 1)) // 2, 0)
    return PanelLayout(pcols, need, -(-n // bands), top, bands)


def _picture_fit(scene: Scene, panel: Target) -> tuple[float, int]:
    """How large the framed picture of ``scene`` comes out on ``panel`` (its cells), and
    the rows of ``panel`` it needs: its width in columns when the width binds, less by
    the height's share when the height binds (the rows it would need at that width,
    :func:`fitted_rows`, which also gives the rows when they fit)."""
    unbound = fitted_rows(scene, replace(panel, rows=8 * panel.rows)).rows
    return panel.cols * min(1.0, panel.rows / max(unbound, 1)), min(unbound, panel.rows)


def compare_labels(scene: Scene, what: str, target: Target) -> Cells:
    """A blank screen of ``target.cols`` x ``target.rows`` cells with each panel's
    label, centred above it (:func:`panel_layout`)."""
    return _labels(panel_scenes(scene, what), panel_layout(scene, what, target), target)


def _labels(scenes: list[tuple[str, Scene]], layout: PanelLayout, target: Target) -> Cells:
    """:func:`compare_labels` of the panels ``scenes`` laid out by ``layout``."""
    cols, pcols = target.cols, layout.cols
    out = Cells.blank(target.rows, cols)
    for i, (label, _) in enumerate(scenes):
        row, x0 = layout.place(i)
        if x0 >= cols or row >= target.rows:
            break
        _put(out, row, x0 + max((pcols - len(label)) // 2, 0), label, min(x0 + pcols, cols) - x0)
    return out


def compare_cells(scene: Scene, what: str, target: Target, *, time: float = 0.0) -> Cells:
    """The panels on a screen of ``target.cols`` x ``target.rows`` cells, laid out by
    :func:`panel_layout`, one blank column between them, each drawn as ``target`` says."""
    scenes = panel_scenes(scene, what)
    cols = target.cols
    layout = panel_layout(scene, what, target)
    pcols, prow = layout.cols, layout.rows
    panel = replace(target, cols=pcols, rows=prow, shows=())
    out = _labels(scenes, layout, target)
    for i, (_, s) in enumerate(scenes):
        row, x0 = layout.place(i)
        if x0 >= cols or row + 1 >= target.rows:
            break
        c = to_cells(render_for(s, panel, time), panel, s.settings.mode)
        x1, y1 = min(x0 + pcols, cols), min(row + 1 + prow, target.rows)
        for name in ("chars", "fg", "bg", "has_fg", "has_bg"):
            part = getattr(c, name)[: y1 - row - 1, : x1 - x0]
            getattr(out, name)[row + 1 : y1, x0:x1] = part
    return out


def compare_image(scene: Scene, what: str, target: Target, *, time: float = 0.0) -> np.ndarray:
    """The panels of :func:`compare_cells` in real pixels: an RGBA image of
    ``target.width`` x ``target.height`` pixels over ``target.cols`` x
    ``target.rows`` cells, each panel over its cells (the labels' row and the
    gaps transparent; :func:`compare_labels` gives the labels as text).

    Returns
    -------
    ndarray, shape (target.height, target.width, 4), uint8
    """
    scenes = panel_scenes(scene, what)
    cols, rows = target.cols, target.rows
    layout = panel_layout(scene, what, target)
    pcols, prow = layout.cols, layout.rows
    cw, ch = target.width // cols, target.height // rows
    panel = replace(target, width=pcols * cw, height=prow * ch, cols=pcols, rows=prow, shows=())
    out = np.zeros((target.height, target.width, 4), np.uint8)
    for i, (_, s) in enumerate(scenes):
        row, col = layout.place(i)
        x0, y0 = col * cw, (row + 1) * ch
        if x0 >= target.width or y0 >= target.height:
            break
        frame = render_for(s, panel, time)
        x1, y1 = min(x0 + frame.width, target.width), min(y0 + frame.height, target.height)
        out[y0:y1, x0:x1] = rgba8(frame.color, frame.mask)[: y1 - y0, : x1 - x0]
    return out
