"""The plain-Python illumination equation gives the kernel's terms."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from termshade import lighting as kernel
from termshade.lighting import (
    LIGHT_DIRECTIONAL,
    LIGHT_POINT,
    SPEC_BLINN,
    SPEC_NONE,
    SPEC_PHONG,
    LightArrays,
)
from termshade.plain import lighting as plain


def arrays(
    kinds,
    vecs,
    colors,
    *,
    ambient=(0.0, 0.0, 0.0),
    eye=None,
    view=(0.0, 0.0, 1.0),
    diffuse=True,
    specular_model=SPEC_PHONG,
) -> LightArrays:
    return LightArrays(
        kind=np.array(kinds, np.int64),
        vec=np.array(vecs, np.float64).reshape(-1, 3),
        color=np.array(colors, np.float64).reshape(-1, 3),
        ambient=np.array(ambient, np.float64),
        perspective=eye is not None,
        eye=np.array(eye if eye is not None else (0.0, 0.0, 0.0), np.float64),
        view=np.array(view, np.float64),
        diffuse=diffuse,
        specular_model=specular_model,
    )


def test_the_lectures_worked_example_is_180():
    """docs/spec/shading.md §3: P1 = (0, 1, 1), P2 = (-1, -1, -1), P3 = (1, -1, -1),
    q = (0, 0, 1)."""
    p1, p2, p3 = np.array([0.0, 1, 1]), np.array([-1.0, -1, -1]), np.array([1.0, -1, -1])
    nprime = np.cross(p3 - p2, p1 - p2)
    assert nprime.tolist() == [0.0, -4.0, 4.0]
    n = nprime / math.sqrt(32.0)
    lights = arrays([LIGHT_DIRECTIONAL], [(0.0, 0.0, 1.0)], [(1.0, 1.0, 1.0)])
    t = plain.illuminate((p1 + p2 + p3) / 3, n, (1.0, 1.0, 1.0), 0.0, 10.0, lights)
    intensity = t.sum(axis=0)
    np.testing.assert_allclose(intensity, 4.0 / math.sqrt(32.0), rtol=0, atol=1e-15)
    assert t[0].tolist() == [0.0] * 3 and t[2].tolist() == [0.0] * 3
    assert [round(255 * min(max(i, 0.0), 1.0)) for i in intensity] == [180] * 3


def test_the_triangle_scene_of_explain():
    """The built-in triangle set up as explain does: the same 0.7071 at its centroid."""
    from termshade.api import make_scene
    from termshade.explain import _Ctx, lecture_scene
    from termshade.framing import framed

    ctx = _Ctx(framed(lecture_scene(make_scene("triangle")), 640, 480, 1.0), 0.0)
    tri = ctx.rm.triangles[0]
    p = ctx.rm.positions[tri].mean(axis=0)
    n = ctx.rm.face_normal[0]
    row = ctx.material_row(0)
    args = (p, n, ctx.rho[row], ctx.rho_s[row], ctx.f[row], ctx.lights)
    got = plain.illuminate(*args)
    assert np.array_equal(got, kernel.illuminate(*args))
    assert round(255 * float(got.sum(axis=0)[0])) == 180


def test_specular_by_hand():
    """Phong: q = n = v: r = n, S = 1; Blinn at 90 degrees between q and v: n.h = cos 45."""
    lights = arrays([LIGHT_DIRECTIONAL], [(0.0, 0.0, 1.0)], [(1.0, 0.5, 0.25)])
    t = plain.illuminate((0, 0, 0), (0, 0, 1), (0.5, 0.5, 0.5), 0.8, 7.0, lights)
    assert t[2].tolist() == [0.8, 0.4, 0.2] and t[1].tolist() == [0.5, 0.25, 0.125]
    s2 = math.sqrt(0.5)
    lights = arrays(
        [LIGHT_DIRECTIONAL],
        [(s2, 0.0, s2)],
        [(1.0, 1.0, 1.0)],
        view=(-s2, 0.0, s2),
        specular_model=SPEC_BLINN,
    )
    t = plain.illuminate((0, 0, 0), (0, 0, 1), (0.5, 0.5, 0.5), 1.0, 2.0, lights)
    np.testing.assert_allclose(t[2], 1.0, atol=1e-15)  # h = n
    # q at 45 degrees from n, v = n: Phong r = (-s2, 0, s2), r.v = s2, S = 1/2 (f = 2);
    # Blinn h at 22.5 degrees from n, S = cos^2(pi/8)
    for specular, want in ((SPEC_PHONG, 0.5), (SPEC_BLINN, math.cos(math.pi / 8) ** 2)):
        lights = arrays(
            [LIGHT_DIRECTIONAL],
            [(s2, 0.0, s2)],
            [(1.0, 1.0, 1.0)],
            view=(0.0, 0.0, 1.0),
            specular_model=specular,
        )
        t = plain.illuminate((0, 0, 0), (0, 0, 1), (0.5, 0.5, 0.5), 1.0, 2.0, lights)
        np.testing.assert_allclose(t[2], want, atol=1e-15)
        np.testing.assert_allclose(t[1], 0.5 * s2, atol=1e-15)


from termshade.jit import njit  # noqa: E402


@njit(cache=False)
def _kernel_power(x, f):
    return kernel.power(x, f)


def test_power_matches_the_compiled_kernel():
    for x in (0.0, 0.25, 0.9, 1.0, 1.5):
        for f in (
            0.0,
            1.0,
            2.0,
            7.0,
            100.0,
            4096.0,
            4097.0,
            2.5,
            0.5,
            -2.0,
            -0.5,
            math.inf,
            math.nan,
            1e30,
        ):
            want, got = _kernel_power(x, f), plain.power(x, f)
            assert got == want or (math.isnan(got) and math.isnan(want)), (x, f)


finite = st.floats(-5, 5, allow_nan=False, width=64)
vec3 = st.tuples(finite, finite, finite)
unit3 = st.one_of(
    st.just((0.0, 0.0, 0.0)),
    vec3.filter(lambda v: np.linalg.norm(v) > 1e-3).map(
        lambda v: tuple((np.array(v) / np.linalg.norm(v)).tolist())
    ),
)
light = st.tuples(
    st.sampled_from([LIGHT_POINT, LIGHT_DIRECTIONAL]),
    vec3,
    unit3,
    st.tuples(*[st.floats(0, 2)] * 3),
)


@settings(max_examples=500, deadline=None)
@given(
    p=vec3,
    n=unit3,
    rho=st.tuples(*[st.floats(0, 1)] * 3),
    rho_s=st.floats(0, 1),
    f=st.one_of(st.integers(0, 300).map(float), st.floats(0.1, 300)),
    lights=st.lists(light, max_size=3),
    eye=st.one_of(st.none(), vec3),
    view=unit3,
    ambient=st.tuples(*[st.floats(0, 1)] * 3),
    diffuse=st.booleans(),
    specular=st.sampled_from([SPEC_NONE, SPEC_PHONG, SPEC_BLINN]),
)
def test_random_points_match_the_kernel(
    p, n, rho, rho_s, f, lights, eye, view, ambient, diffuse, specular
):
    kinds = [k for k, _, _, _ in lights]
    vecs = [pos if k == LIGHT_POINT else q for k, pos, q, _ in lights]
    colors = [c for _, _, _, c in lights]
    a = arrays(
        kinds,
        vecs,
        colors,
        ambient=ambient,
        eye=eye,
        view=view,
        diffuse=diffuse,
        specular_model=specular,
    )
    want = kernel.illuminate(p, n, rho, rho_s, f, a)
    got = plain.illuminate(p, n, rho, rho_s, f, a)
    assert got.shape == (3, 3) and got.dtype == np.float64
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    assert np.array_equal(got, want)  # in fact bit for bit


def test_extreme_vectors_match_the_kernel():
    """Points at 1e200 and 1e-200 from a point light, the eye at the point, zero normals."""
    for p, n, pos in [
        ((1e200, 0, 0), (0, 0, 1), (0, 0, 1e200)),
        ((1e-200, 0, 0), (0, 0, 1), (0, 0, 1e-200)),
        ((0, 0, 0), (0, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (0, 0, 1), (0, 0, 1)),
    ]:
        for specular in (SPEC_PHONG, SPEC_BLINN):
            a = arrays([LIGHT_POINT], [pos], [(1, 1, 1)], eye=p, specular_model=specular)
            args = (p, n, (0.5, 0.5, 0.5), 0.5, 3.0, a)
            assert np.array_equal(plain.illuminate(*args), kernel.illuminate(*args), equal_nan=True)


def test_no_lights():
    a = arrays([], [], [], ambient=(0.5, 0.5, 0.5))
    args = ((0, 0, 0), (0, 0, 1), (0.2, 0.4, 0.6), 0.5, 3.0, a)
    got = plain.illuminate(*args)
    assert np.array_equal(got, kernel.illuminate(*args))
    assert got[0].tolist() == [0.1, 0.2, 0.3] and not got[1:].any()


def test_many_seeded_random_points_match_the_kernel_bit_for_bit():
    rng = np.random.default_rng(7)
    for i in range(3000):
        nl = int(rng.integers(0, 3))
        kinds = rng.choice([LIGHT_POINT, LIGHT_DIRECTIONAL], nl)
        vecs = rng.normal(size=(nl, 3)) * 4
        vecs[kinds == LIGHT_DIRECTIONAL] /= np.linalg.norm(
            vecs[kinds == LIGHT_DIRECTIONAL], axis=1, keepdims=True
        )
        n = rng.normal(size=3)
        a = arrays(
            kinds,
            vecs,
            rng.uniform(0, 2, (nl, 3)),
            ambient=rng.uniform(0, 1, 3),
            eye=rng.normal(size=3) * 5 if i % 2 else None,
            view=n / np.linalg.norm(n) * -1,
            diffuse=bool(i % 3),
            specular_model=(SPEC_NONE, SPEC_PHONG, SPEC_BLINN)[i % 3 if i % 5 else 1],
        )
        f = float(rng.integers(1, 200)) if i % 4 else float(rng.uniform(1, 200))
        args = (
            rng.normal(size=3),
            n / np.linalg.norm(n),
            rng.uniform(0, 1, 3),
            float(rng.uniform(0, 1)),
            f,
            a,
        )
        assert np.array_equal(plain.illuminate(*args), kernel.illuminate(*args)), i


def test_imports_only_numpy_and_modules_that_need_no_compiling():
    """No numba and no kernel module; termshade.lighting and termshade.output.cells
    reach numba only through termshade.jit's njit (to be made lazy)."""
    import ast
    import inspect

    tree = ast.parse(inspect.getsource(plain))
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert names - {"__future__"} == {"math", "numpy", "termshade.lighting"}
