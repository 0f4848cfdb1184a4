"""Each term of the illumination equation (docs/spec/shading.md §2) on hand-computed vectors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from termshade.lighting import (
    LIGHT_DIRECTIONAL,
    LIGHT_POINT,
    SPEC_BLINN,
    SPEC_NONE,
    SPEC_PHONG,
    LightArrays,
    illuminate,
)

S2 = math.sqrt(0.5)


def lights(
    q_or_pos,
    *,
    kind=LIGHT_DIRECTIONAL,
    color=(1.0, 1.0, 1.0),
    ambient=(0.0, 0.0, 0.0),
    view=(0.0, 0.0, 1.0),
    eye=None,
    specular_model=SPEC_PHONG,
    diffuse=True,
) -> LightArrays:
    """One light; the viewer is orthographic along ``view`` unless ``eye`` is given."""
    return LightArrays(
        kind=np.array([kind]),
        vec=np.array([q_or_pos], float),
        color=np.array([color], float),
        ambient=np.array(ambient, float),
        perspective=eye is not None,
        eye=np.array(eye if eye is not None else (0.0, 0.0, 0.0), float),
        view=np.array(view, float),
        diffuse=diffuse,
        specular_model=specular_model,
    )


N = (0.0, 0.0, 1.0)
P = (0.0, 0.0, 0.0)


def test_ambient_only():
    a = lights((0.0, 0.0, -1.0), ambient=(0.2, 0.3, 0.4))  # light from behind: no diffuse
    t = illuminate(P, N, (0.5, 0.5, 1.0), 0.9, 10.0, a)
    np.testing.assert_allclose(t[0], [0.1, 0.15, 0.4])
    np.testing.assert_allclose(t[1:], 0.0)


@pytest.mark.parametrize(
    "degrees, expected", [(0, 1.0), (45, S2), (60, 0.5), (90, 0.0), (120, 0.0)]
)
def test_lambert_diffuse_at_known_angles(degrees, expected):
    th = math.radians(degrees)
    q = (math.sin(th), 0.0, math.cos(th))
    t = illuminate(P, N, (0.8, 0.8, 0.8), 0.0, 1.0, lights(q, specular_model=SPEC_NONE))
    np.testing.assert_allclose(t[1], 0.8 * expected, atol=1e-12)


def test_phong_highlight_on_mirror_direction():
    # q at 45 degrees on one side, v at 45 degrees on the other: r = v, S = 1
    t = illuminate(P, N, (0.0, 0.0, 0.0), 0.5, 30.0, lights((S2, 0.0, S2), view=(-S2, 0.0, S2)))
    np.testing.assert_allclose(t[2], 0.5)


def test_phong_highlight_off_mirror():
    # q at 45 degrees, v along n: r.v = cos 45, (r.v)^2 = 0.5
    t = illuminate(P, N, (0.0, 0.0, 0.0), 0.5, 2.0, lights((S2, 0.0, S2)))
    np.testing.assert_allclose(t[2], 0.25)


def test_blinn_highlight_uses_halfway_vector():
    # h between q (45 degrees) and v (0 degrees) is at 22.5 degrees: n.h = cos 22.5
    t = illuminate(
        P, N, (0.0, 0.0, 0.0), 0.5, 2.0, lights((S2, 0.0, S2), specular_model=SPEC_BLINN)
    )
    np.testing.assert_allclose(t[2], 0.5 * math.cos(math.radians(22.5)) ** 2)
    assert t[2, 0] == pytest.approx(0.4267766952966369)


def test_blinn_with_q_plus_v_zero_has_no_highlight():
    t = illuminate(
        P,
        N,
        (0.0, 0.0, 0.0),
        1.0,
        1.0,
        lights((0.0, 0.0, 1.0), view=(0.0, 0.0, -1.0), specular_model=SPEC_BLINN),
    )
    np.testing.assert_array_equal(t[2], 0.0)


def test_coloured_light_times_coloured_material():
    t = illuminate(
        P,
        N,
        (0.5, 1.0, 1.0),
        0.4,
        1.0,
        lights((0.0, 0.0, 1.0), color=(1.0, 0.5, 0.0), ambient=(0.1, 0.1, 0.1)),
    )
    np.testing.assert_allclose(t[0], [0.05, 0.1, 0.1])  # I_a * k c
    np.testing.assert_allclose(t[1], [0.5, 0.5, 0.0])  # I_Q * k c * q.n
    np.testing.assert_allclose(t[2], [0.4, 0.2, 0.0])  # highlight takes the light's colour
    assert t.sum(axis=0) == pytest.approx([0.95, 0.8, 0.1])


def test_specular_gate_where_light_is_behind_the_surface():
    q = np.array([1.0, 0.0, -0.1]) / math.sqrt(1.01)  # q.n < 0
    r = 2 * q.dot(N) * np.array(N) - q  # r.v > 0 for this v
    view = (-1.0, 0.0, 0.0)
    assert r.dot(view) > 0.9
    t = illuminate(P, N, (1.0, 1.0, 1.0), 1.0, 1.0, lights(q, view=view))
    np.testing.assert_array_equal(t[1:], 0.0)
    t = illuminate(P, N, (1.0, 1.0, 1.0), 1.0, 1.0, lights(q, view=view, specular_model=SPEC_BLINN))
    np.testing.assert_array_equal(t[1:], 0.0)


def test_point_light_and_perspective_viewer():
    # light at (0, 3, 4): q = (0, 0.6, 0.8); eye at (0, -3, 4): r = v exactly
    t = illuminate(
        P,
        N,
        (1.0, 1.0, 1.0),
        1.0,
        50.0,
        lights((0.0, 3.0, 4.0), kind=LIGHT_POINT, eye=(0.0, -3.0, 4.0)),
    )
    np.testing.assert_allclose(t[1], 0.8)
    np.testing.assert_allclose(t[2], 1.0)


def test_exponent_zero_gives_full_highlight_where_lit():
    t = illuminate(P, N, (0.0, 0.0, 0.0), 0.5, 0.0, lights((S2, 0.0, S2), view=(S2, 0.0, -S2)))
    np.testing.assert_allclose(t[2], 0.5)  # max(r.v, 0)^0 = 1 even where r.v <= 0


def test_light_at_the_surface_point_adds_nothing():
    t = illuminate(P, N, (1.0, 1.0, 1.0), 1.0, 1.0, lights(P, kind=LIGHT_POINT))
    assert np.isfinite(t).all()
    np.testing.assert_array_equal(t[1:], 0.0)


def test_zero_normal_gets_ambient_only():
    t = illuminate(
        P,
        (0.0, 0.0, 0.0),
        (1.0, 1.0, 1.0),
        1.0,
        1.0,
        lights((0.0, 0.0, 1.0), ambient=(0.2, 0.2, 0.2)),
    )
    np.testing.assert_allclose(t.sum(axis=0), 0.2)


def test_two_lights_add_diffuse_and_count_ambient_once():
    two = LightArrays(
        kind=np.array([LIGHT_DIRECTIONAL, LIGHT_DIRECTIONAL]),
        vec=np.array([[0.0, 0.0, 1.0], [0.0, 0.6, 0.8]]),
        color=np.ones((2, 3)),
        ambient=np.full(3, 0.1),
        perspective=False,
        eye=np.zeros(3),
        view=np.array([0.0, 0.0, 1.0]),
        diffuse=True,
        specular_model=SPEC_NONE,
    )
    t = illuminate(P, N, (0.5, 0.5, 0.5), 0.0, 1.0, two)
    np.testing.assert_allclose(t[0], 0.05)
    np.testing.assert_allclose(t[1], 0.5 * (1.0 + 0.8))
