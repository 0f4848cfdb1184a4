"""Line modes on dense meshes: which lines are drawn (termshade.lines)."""

from __future__ import annotations

import os
from dataclasses import replace

import numpy as np
import pytest

import termshade
from termshade import camera as cam
from termshade import lines
from termshade.framing import framed
from termshade.output.cells import SPACE
from termshade.pipeline import cached_render_mesh, placement, render, wire_edges
from termshade.viewer.frames import Display, picture_lines, status_text
from termshade.viewer.state import ViewState, scene_for

BUNNY = "/work/shared/models/stanford-bunny.obj"
#: The model about as large as an auto-framed camera shows it (this version's
#: default camera shows it 1.8x smaller; with an auto-framing default, use {}).
FRAMED: dict = {}  # the default camera frames the model


def _mode(scene, mode):
    return replace(scene, settings=replace(scene.settings, mode=mode))


def _cells_on(scene, mode, cols, rows, glyphs="half", time=0.0):
    cells, counts = picture_lines(
        scene, ViewState(mode=mode, glyphs=glyphs, light_time=time), cols, rows, Display()
    )
    return cells.chars != SPACE, counts


@pytest.mark.parametrize("name", ["cube", "prism", "triangle", "sphere", "torus"])
@pytest.mark.parametrize("cols,rows", [(80, 23), (160, 47)])
def test_small_meshes_draw_every_edge(name, cols, rows):
    scene = termshade.make_scene(name)
    for mode in ("wire", "cull"):
        frame = render(
            _mode(scene, mode),
            2 * cols,
            2 * rows,
            pixel_aspect=2.0,
            line_spacing=lines.terminal_spacing(2 * cols, cols),
        )
        plain = render(_mode(scene, mode), 2 * cols, 2 * rows, pixel_aspect=2.0, line_spacing=0.0)
        assert frame.lines is None
        assert np.array_equal(frame.mask, plain.mask)


def test_teapot_is_thinned_and_counted():
    scene = termshade.make_scene("teapot")
    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    frame = render(
        _mode(scene, "wire"),
        320,
        94,
        pixel_aspect=2.0,
        line_spacing=lines.terminal_spacing(320, 160),
    )
    drawn, total = frame.lines
    assert total == lines.topology(rm).n_edges
    assert 0 < drawn < total / 4
    # every position-welded polygon edge once; fewer than the per-index edges
    assert total <= int(np.unpackbits(wire_edges(rm, False)[:, None], axis=1).sum())


@pytest.mark.parametrize("mode", ["wire", "cull"])
def test_deterministic_and_light_independent(mode):
    scene = termshade.make_scene("teapot", model=FRAMED)
    a, ca = _cells_on(scene, mode, 160, 47, time=0.0)
    b, cb = _cells_on(scene, mode, 160, 47, time=3.7)  # the light has moved on
    assert ca == cb and ca is not None
    assert np.array_equal(a, b)


def _coverage(scene, mode, cols, rows):
    fill, _ = _cells_on(scene, "fill", cols, rows)
    on, counts = _cells_on(scene, mode, cols, rows)
    assert counts is not None
    return np.count_nonzero(on & fill) / np.count_nonzero(fill)


@pytest.mark.parametrize("source", ["teapot", BUNNY])
@pytest.mark.parametrize("mode", ["wire", "cull"])
@pytest.mark.parametrize("cols,rows,high", [(160, 47, 0.7), (80, 23, 0.8)])
def test_lines_do_not_fill_the_silhouette(source, mode, cols, rows, high):
    """Fraction of the fill mode's cells that show a line (measured 0.49-0.75; the
    teapot's own view, spout and lid in sight, 0.654 at 160x47 in wire)."""
    if source == BUNNY and not os.path.exists(BUNNY):
        pytest.skip("no shared bunny")
    scene = termshade.make_scene(source, model=FRAMED)
    frac = _coverage(scene, mode, cols, rows)
    assert 0.3 <= frac <= high, frac


def test_unthinned_teapot_is_solid():
    """The measure above is not trivially met: every edge covers ~every cell."""
    scene = termshade.make_scene("teapot", model=FRAMED)
    fill, _ = _cells_on(scene, "fill", 160, 47)
    frame = render(_mode(scene, "wire"), 320, 94, pixel_aspect=2.0, line_spacing=0.0)
    on = frame.mask.reshape(47, 2, 160, 2).any(axis=(1, 3))
    assert np.count_nonzero(on & fill) / np.count_nonzero(fill) > 0.9


@pytest.mark.parametrize("mode", ["wire", "cull"])
def test_outline_kept(mode):
    """The outline of what the triangles cover, culled or not: culling opens holes (the
    teapot's inside seen past the lid is back faces), which the line modes do not draw."""
    scene = termshade.make_scene("teapot", model=FRAMED)
    uncull = replace(scene, settings=replace(scene.settings, cull=False))
    fill = render(_mode(uncull, "fill"), 320, 94, pixel_aspect=2.0)
    frame = render(
        _mode(scene, mode), 320, 94, pixel_aspect=2.0, line_spacing=lines.terminal_spacing(320, 160)
    )
    edge = lines.outline(fill.mask)
    assert edge.sum() > 100
    assert frame.mask[edge].all()
    assert not (frame.mask & ~fill.mask).sum() > 0.02 * fill.mask.sum()


def test_rule_follows_the_projected_size():
    """The grid level follows pixels per unit: a model twice as large on screen
    gets cubes half as large in object space (two half-octave levels)."""
    scene = framed(termshade.make_scene("teapot"), 320, 94, 2.0)
    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    pl = placement(scene, rm)
    proj = cam.projection(scene.camera, 320, 94, 2.0)
    ppu = lines.pixels_per_unit(rm, pl.mv, proj, 320)
    level = lines.grid_level(rm, ppu, 20.0)
    assert level is not None and lines.grid_level(rm, 2 * ppu, 20.0) == level + 2
    assert lines.grid_level(rm, 1000 * ppu, 20.0) is None  # close up: every edge


def test_camera_orbit_keeps_the_lattice():
    scene = termshade.make_scene("teapot", model=FRAMED)
    rm = cached_render_mesh(scene.mesh, scene.model.crease_angle)
    levels = set()
    for yaw in (0.0, 40.0, 130.0):
        s = framed(scene_for(scene, ViewState(mode="wire", yaw=yaw)), 320, 94, 2.0)
        pl = placement(s, rm)
        proj = cam.projection(s.camera, 320, 94, 2.0)
        p = lines.plan(
            rm, pl.mv, proj, 320, pl.eye, pl.view, False, lines.terminal_spacing(320, 160)
        )
        levels.add(p.level)
    assert len(levels) == 1


def test_status_line_says_thinned():
    scene = termshade.make_scene("teapot")
    st = ViewState(mode="wire")
    assert status_text(scene, st, None, True, None, (1234, 9560)).startswith(
        "wire 1,234/9,560 edges"
    )
    assert status_text(scene, st, None, True).startswith("wire | light")  # no shading


def test_quadrant_glyphs_for_lines():
    scene = termshade.make_scene("cube")
    on, _ = _cells_on(scene, "wire", 80, 23)
    cells, _ = picture_lines(scene, ViewState(mode="wire"), 80, 23, Display())
    used = set(np.unique(cells.chars[on]).tolist())
    assert used <= set(range(0x2580, 0x25A0))
    assert used - {0x2580, 0x2584, 0x2588}  # quarter blocks, not only half blocks


def test_line_frame_reused_only_for_the_same_view():
    from termshade.pipeline import _LINE_FRAMES

    scene = _mode(termshade.make_scene("teapot", model=FRAMED), "cull")
    first = render(scene, 320, 94, pixel_aspect=2.0, line_spacing=20.0, time=0.0)
    again = render(scene, 320, 94, pixel_aspect=2.0, line_spacing=20.0, time=5.0)
    _LINE_FRAMES.clear()
    fresh = render(scene, 320, 94, pixel_aspect=2.0, line_spacing=20.0, time=5.0)
    assert np.array_equal(first.face, again.face) and np.array_equal(again.face, fresh.face)
    assert again.lines == fresh.lines
    turned = render(
        replace(scene, camera=replace(scene.camera, position=(3.0, 1.0, 2.0))),
        320,
        94,
        pixel_aspect=2.0,
        line_spacing=20.0,
    )
    assert not np.array_equal(turned.face, fresh.face)


def _two_faces(fold_degrees: float, materials=(0, 0)):
    """Occurrence arrays of two triangles sharing the edge (0, 1) along x, the second
    turned about it by ``fold_degrees`` (0: coplanar), as Topology holds them."""
    t = np.radians(180.0 - fold_degrees)
    p = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, np.cos(t), np.sin(t)]], float)
    tri = np.array([[0, 1, 2], [1, 0, 3]])
    cross = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    # occurrences: face 0 edges (0,1) (1,2) (2,0); face 1 edges (1,0) (0,3) (3,1)
    occ_edge = np.array([0, 1, 2, 0, 3, 4])
    occ_face = np.array([0, 0, 0, 1, 1, 1])
    uses = np.bincount(occ_edge)
    return occ_edge, occ_face, uses, cross, np.array(materials, np.int32)


@pytest.mark.parametrize(
    "fold, materials, feature",
    [
        (0.0, (0, 0), False),  # flat
        (lines.CREASE - 5, (0, 0), False),
        (lines.CREASE + 5, (0, 0), True),  # a crease
        (90.0, (0, 0), True),
        (0.0, (0, 1), True),  # flat, but where one material meets another
        (0.0, (-1, 0), True),
    ],
)
def test_feature_edges_are_creases_and_material_boundaries(fold, materials, feature):
    got = lines.feature_edges(*_two_faces(fold, materials))
    assert got.shape == ((2, 1) if feature else (2, 0))
    if feature:  # the shared edge's two occurrences, one of each face
        assert sorted(got[:, 0].tolist()) == [0, 3]


def test_a_face_of_zero_area_folds_nothing():
    occ_edge, occ_face, uses, cross, material = _two_faces(90.0)
    cross[1] = 0.0
    assert lines.feature_edges(occ_edge, occ_face, uses, cross, material).shape == (2, 0)


def test_a_thinned_wireframe_draws_the_edges_between_materials():
    scene = termshade.make_scene("tux")
    rm = cached_render_mesh(scene.mesh, 180.0)
    topo = lines.topology(rm)
    fa, fb = topo.occ_face[topo.feature]
    assert (rm.face_material[fa] != rm.face_material[fb]).sum() > 400  # eyes, beak, belly
    frame = termshade.render(
        replace(scene, settings=replace(scene.settings, mode="wire")), 320, 240
    )
    assert frame.lines is not None  # thinned
    drawn, _ = frame.lines
    assert drawn >= topo.feature.shape[1]
