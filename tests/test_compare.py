"""compare: every panel is exactly the image render gives with that one setting."""

from __future__ import annotations

import io
from dataclasses import replace

import numpy as np
import pytest
from PIL import Image

import termshade
from termshade import cli, compare
from termshade.output.present import render_for, to_cells
from termshade.output.present import rgba8 as to_rgba8


@pytest.mark.parametrize(
    "what, labels",
    [
        ("shading", ["flat", "Gouraud", "Phong"]),
        ("specular", ["Phong r.v, f=20", "Blinn n.h, f=20"]),
        ("terms", ["ambient", "diffuse", "specular", "sum"]),
    ],
)
def test_panels_cut_from_the_composite_are_separate_renders(what, labels):
    scene = termshade.make_scene("teapot")
    w, h, t = 48, 36, 1.3
    png = compare.compare_png(scene, what, w, h, time=t)
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGBA"))
    boxes = compare.panel_boxes(len(labels), w, h)
    assert img.shape == (compare.LABEL_HEIGHT + h, boxes[-1][2], 4)
    shading = {"flat": "flat", "Gouraud": "gouraud", "Phong": "phong"}
    for label, (x0, y0, x1, y1) in zip(labels, boxes, strict=True):
        rs = scene.settings
        if what == "shading":
            rs = replace(rs, shading=shading[label])
        elif what == "specular":
            rs = replace(rs, specular_model="phong" if label.startswith("Phong") else "blinn")
        elif label != "sum":
            rs = replace(
                rs,
                ambient_on=label == "ambient",
                diffuse_on=label == "diffuse",
                specular_on=label == "specular",
            )
        alone = termshade.render(replace(scene, settings=rs), w, h, time=t)
        assert np.array_equal(img[y0:y1, x0:x1, :3], to_rgba8(alone.color, alone.mask)[..., :3])
    assert [label for label, _ in compare.panel_scenes(scene, what)] == labels
    strip = img[: compare.LABEL_HEIGHT, :, :3]
    assert (strip > 150).any()  # the labels are drawn


def test_terms_add_up_to_the_sum_panel():
    scene = termshade.make_scene("sphere")
    panels = dict(compare.compare_frames(scene, "terms", 40, 30, time=2.0))
    total = panels["ambient"].color + panels["diffuse"].color + panels["specular"].color
    assert np.allclose(
        total[panels["sum"].mask], panels["sum"].color[panels["sum"].mask], atol=1e-5
    )
    assert panels["specular"].color.max() > 0.1 and panels["ambient"].color.max() > 0


def test_prism_default_gouraud_highlight_jumps_and_phong_moves_smoothly():
    """The teaching default: over a quarter orbit the Phong highlight stays about as bright
    while Gouraud's comes and goes (bright only while it sits on a vertex)."""
    scene = compare.teaching_defaults(termshade.make_scene("prism"))
    peaks = {"gouraud": [], "phong": []}
    for t in np.linspace(0.0, 1.4, 15):
        for label, frame in compare.compare_frames(scene, "shading", 80, 60, time=t):
            key = label.lower()
            if key in peaks:
                g = frame.color[30, :, 1]  # green channel along the middle row
                peaks[key].append(float(g.max()))
    g, p = np.array(peaks["gouraud"]), np.array(peaks["phong"])
    assert p.min() > 0.85 * p.max()  # Phong: the highlight is always there
    assert g.min() < 0.75 * g.max()  # Gouraud: it fades between vertices ...
    assert g.max() > 0.95 * p.max()  # ... and is full when on a vertex
    flat = dict(compare.compare_frames(scene, "shading", 80, 60))["flat"]
    row = flat.color[30][flat.mask[30]]
    assert len(np.unique(row.round(6), axis=0)) >= 3  # facets of constant colour (bands)


def test_compare_cli_png_and_text(tmp_path, capsys):
    out = tmp_path / "c.png"
    assert cli.main(["compare", "prism", "-o", str(out), "--size", "60x40"]) == 0
    with Image.open(out) as img:
        assert img.size == (3 * 60 + 2 * compare.GAP, 40 + compare.LABEL_HEIGHT)
    capsys.readouterr()
    assert (
        cli.main(
            [
                "compare",
                "cube",
                "--what",
                "terms",
                "--cols",
                "83",
                "--rows",
                "12",
                "--color",
                "never",
            ]
        )
        == 0
    )
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 12 and all(len(x) <= 83 for x in lines)
    (top,) = [i for i, line in enumerate(lines) if "ambient" in line]
    for label in ("ambient", "diffuse", "specular", "sum"):
        assert label in lines[top]
    # the labels sit right above the panels, the block centred in the rows asked for
    drawn = [i for i, line in enumerate(lines) if line.strip()]
    assert drawn[0] == top and drawn[1] <= top + 2  # at most the picture's margin between
    below = len(lines) - 1 - drawn[-1]
    assert abs(top - below) <= 1 + 1  # one row of rounding, one of the picture's margin
    # without --rows: only the labels' row and the rows the panels need
    assert cli.main(["compare", "cube", "--what", "terms", "--cols", "83", "--color", "never"]) == 0
    fitted = capsys.readouterr().out.splitlines()
    assert "ambient" in fitted[0] and 3 <= len(fitted) < 24  # not the 24 rows of a pipe
    assert fitted[-1].strip() or fitted[-2].strip()  # no run of blank rows at the end


@pytest.mark.parametrize("shading", ["flat", "gouraud", "phong"])
def test_readme_shows_each_shading_model_made_by_termshade(shading):
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    name = f"docs/shading_{shading}.png"
    assert f"({name})" in readme and "docs/make_pictures.py" in readme
    assert "termshade compare" in readme and "termshade explain" in readme
    img = np.asarray(Image.open(root / name).convert("RGB")).astype(int)
    scene = termshade.make_scene("teapot", settings={"shading": shading})
    frame = termshade.render(scene, img.shape[1], img.shape[0])
    now = to_rgba8(frame.color, frame.mask)[..., :3].astype(int)
    assert (np.abs(img - now) <= 2).mean() > 0.99  # the picture is this render


def test_viewer_keys_compare_explain_terms_overlays():
    from termshade.viewer.frames import Display, compose
    from termshade.viewer.state import ViewState, handle_key, scene_for

    scene = termshade.make_scene("prism")
    st = ViewState(glyphs="ascii")
    off = handle_key(handle_key(handle_key(st, "a"), "d"), "e")
    rs = scene_for(scene, off).settings
    assert not (rs.ambient_on or rs.diffuse_on or rs.specular_on)
    assert scene_for(scene, handle_key(off, "d")).settings.diffuse_on
    display = Display(depth=0, cell_aspect=2.0, ramp=".,:-=+*#%@", tolerance=0)
    cmp_cells = compose(scene, handle_key(st, "v"), 90, 20, display)
    assert all(label in cmp_cells.text()[0] for label in ("flat", "Gouraud", "Phong"))
    panel = "\n".join(compose(scene, handle_key(st, "p"), 200, 60, display).text())
    assert "n' = (P3 - P2) x (P1 - P2)" in panel and "cos(theta)" in panel
    small = "\n".join(compose(scene, handle_key(st, "p"), 80, 24, display).text())
    assert "n' = (P3 - P2)" in small and "I (unclamped)" in small  # start and result
    assert "lines left out)" in small
    plain = compose(scene, st, 60, 20, display).text()
    st_o = handle_key(st, "o")
    assert st_o.show == "normals" and compose(scene, st_o, 60, 20, display).text() != plain


def test_a_wide_model_gets_two_bands_of_larger_panels():
    from termshade.compare import _picture_fit, panel_grid, panel_layout
    from termshade.output.present import Target

    target = Target(kind="lines", glyphs="half", depth=0, cols=160, rows=48)
    wide, tall = termshade.make_scene("teapot"), termshade.make_scene("prism")
    layout = panel_layout(wide, "shading", target)
    assert (layout.bands, layout.across) == (2, 2)
    one, two = (
        _picture_fit(wide, replace(target, cols=c, rows=r))[0]
        for c, r in (panel_grid(3, 160, 48, 1), panel_grid(3, 160, 48, 2))
    )
    assert two > 1.3 * one  # the teapot 3 across: 52 columns, its height to spare
    assert layout.height <= 48 and layout.place(2) == (layout.rows + 1, 0)
    # the lecture's prism is tall: three across, one band
    assert panel_layout(tall, "shading", target).bands == 1
    # every panel is the render of its scene at the panel's size, where the layout puts it
    cells = compare.compare_cells(wide, "shading", target)
    panel = replace(target, cols=layout.cols, rows=layout.rows)
    for i, (label, s) in enumerate(compare.panel_scenes(wide, "shading")):
        row, col = layout.place(i)
        alone = to_cells(render_for(s, panel, 0.0), panel, s.settings.mode)
        got = cells.chars[row + 1 : row + 1 + layout.rows, col : col + layout.cols]
        assert (got == alone.chars).all(), label
        assert label in "".join(map(chr, cells.chars[row]))
